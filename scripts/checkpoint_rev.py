#!/usr/bin/python3
"""The REV of a Gauss point as a coupled run's checkpoint holds it, written as a REV file
that `femxdem rev deform`, `rev info` or `dem biaxial` read.

    /usr/bin/python3 scripts/checkpoint_rev.py CHECKPOINT --template REV.h5 --points 194,107 \
        [--set K] [--out rev_gp{g}.h5]

CHECKPOINT is a step folder (DIR/checkpoint/step_NNNNN, its rank*.h5 in rank order) or one
rankN.h5. A point is a REV's index in its set: the Gauss point where every point has a
REV (fem biaxial, or fem solve with one material); with a material per region, the
position of the Gauss point among its set's points in ascending order. --set K: the K-th
set of REVs of other contact parameters (fem solve with such regions; 0, the default, the
first). The template is a REV file with that set's contact parameters (the run's --rev
file): its attributes are kept, its particles, contacts, cell and stress replaced. The
committed state is written: positions from the reduced coordinates and the cell H = F H0,
velocities and spins, and the touching pairs of the neighbour list with their tangential
force and cohesion flag (f_n = -k_n delta + f_c of a cohesive contact), as the batch's own
extract() builds them. Example (docs/validation.md, FD106 seed 2): the point held at its F,

    femxdem rev deform --rev rev_gp194.h5 --grad 0,0,0,0 --inertial 1e-4 --out held.h5
"""
import argparse
import glob
import os
import shutil

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("checkpoint")
ap.add_argument("--template", required=True)
ap.add_argument("--points", required=True, help="REVs (their index in the set), comma separated")
ap.add_argument("--set", type=int, default=0, help="the set of REVs (0: the first)")
ap.add_argument("--out", default="rev_gp{g}.h5", help="file name, {g} the Gauss point")
a = ap.parse_args()

files = (sorted(glob.glob(os.path.join(a.checkpoint, "rank*.h5")),
                key=lambda f: int(os.path.basename(f)[4:-3]))
         if os.path.isdir(a.checkpoint) else [a.checkpoint])
if not files:
    raise SystemExit(f"checkpoint_rev: {a.checkpoint} holds no rank*.h5")
wanted = [int(g) for g in a.points.split(",")]
first = 0  # the mesh index of this rank file's first point
for path in files:
    f = h5py.File(path, "r")
    group = "material" if a.set == 0 else f"material_{a.set}"
    if group not in f:
        raise SystemExit(f"checkpoint_rev: {path} has no set {a.set} of REVs (no /{group})")
    b = f[f"{group}/batch"]
    points = f[f"{group}/committed_F"].shape[0]
    stride = b.attrs["num_revs"] // points  # base REV and the numerical tangent's copies
    P, kn, fc = b.attrs["max_particles"], b.attrs["kn"], b.attrs["fc"]
    count, npart = b["nb_count"][:], b["num_particles"][:]
    # neighbour slots are stored packed in (REV, particle, k < nb_count) order
    per_rev = [count[r, :npart[r]].sum() for r in range(len(npart))]
    start = np.concatenate([[0], np.cumsum(per_rev)])
    for g in wanted:
        if not first <= g < first + points:
            continue
        r = (g - first) * stride
        n = npart[r]
        F = b["cell_F"][r].reshape(2, 2)
        H0 = b["cell_H0"][r].reshape(2, 2)
        H = F @ H0
        sx, sy, rad = b["sx"][r, :n], b["sy"][r, :n], b["radius"][r, :n]
        nbj = b["nb_j"][start[r]:start[r + 1]]
        nbft = b["nb_ft"][start[r]:start[r + 1]]
        nbflag = b["nb_flag"][start[r]:start[r + 1]]
        ci, cj, fn, ft, coh = [], [], [], [], []
        q = 0
        for i in range(n):
            for _ in range(count[r, i]):
                j = nbj[q]
                d = np.array([sx[j] - sx[i], sy[j] - sy[i]])
                d -= np.floor(d + 0.5)  # minimum image in reduced coordinates
                delta = np.hypot(*(H @ d)) - rad[i] - rad[j]
                if delta <= 0:
                    c = int(nbflag[q] & 1)
                    ci.append(i), cj.append(j), ft.append(nbft[q]), coh.append(c)
                    fn.append(-kn * delta + (fc if c else 0.0))
                q += 1
        out = a.out.format(g=g)
        shutil.copy(a.template, out)
        with h5py.File(out, "r+") as o:
            sigma = b["stress"][r]
            for name, v in [("cell/F", F), ("cell/H", H), ("cell/H0", H0),
                            ("particles/x", H[0, 0] * sx + H[0, 1] * sy),
                            ("particles/y", H[1, 0] * sx + H[1, 1] * sy), ("particles/r", rad),
                            ("particles/vx", b["vx"][r, :n]), ("particles/vy", b["vy"][r, :n]),
                            ("particles/omega", b["omega"][r, :n]),
                            ("contacts/i", np.array(ci, dtype=o["contacts/i"].dtype)),
                            ("contacts/j", np.array(cj, dtype=o["contacts/j"].dtype)),
                            ("contacts/fn", np.array(fn)), ("contacts/ft", np.array(ft)),
                            ("contacts/cohesive", np.array(coh, dtype=o["contacts/cohesive"].dtype)),
                            ("stress_full", sigma.reshape(2, 2)),
                            ("stress", np.array([sigma[0], sigma[3], sigma[1]]))]:
                del o[name]
                o[name] = v
        which = f"REV {g} of set {a.set}" if a.set else f"REV {g}"
        print(f"{out}: {which}, p/sigma0 {(sigma[0] + sigma[3]) / 2:.4g}, "
              f"{len(ci)} contacts ({sum(coh)} cohesive)")
    first += points
    f.close()
