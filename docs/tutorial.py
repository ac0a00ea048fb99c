#!/usr/bin/python3
"""The paper's Fig. 3a and Fig. 4 from Python (docs/python.md, "Tutorial").

A REV of cohesive discs is prepared at sigma0 (Table 1), tested in biaxial compression and
extension, and the two curves give the Mohr-Coulomb lines of the peak and of large strain.
Then the REV's disc and contact arrays, and a small batch driven along strain paths, the way
a user's own macro code would drive its Gauss points.

    PYTHONPATH=build/release/python /usr/bin/python3 docs/tutorial.py OUT_DIR [--particles 400]

Writes OUT_DIR/fig3a.png, OUT_DIR/fig4.png and the curves as CSV.
"""
import argparse
import os
import time

import matplotlib
import numpy as np

import femxdem

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
parser.add_argument("out", help="folder for the figures and curves")
parser.add_argument("--particles", type=int, default=400, help="discs in the REV (paper: 400)")
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--strain", type=float, default=0.05, help="|eps1| at the end of each test")
parser.add_argument("--threads", type=int, default=0, help="OpenMP threads (0: every core)")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)
femxdem.initialize(threads=args.threads)
t0 = time.perf_counter()

# 1. A REV at sigma0: Table 1's parameters are the defaults (kappa = 1000, mu = 0.5, p* = 1,
#    R_max / R_min = 2.5); any of them is a keyword (femxdem rev prepare --help).
rev = femxdem.Rev.prepare(particles=args.particles, seed=args.seed, quiet=True)
s = rev.summary()
print(f"prepared {rev.particles} discs: {s['contacts']} contacts, all cohesive: "
      f"{s['cohesive_contacts'] == s['contacts']}, stress/sigma0 = {np.diag(rev.stress)}")

# 2. Its arrays, as numpy views: radii, positions, contact forces (compression positive).
fn = rev.contacts["fn"]
print(f"radii {rev.radii.min():.3f}..{rev.radii.max():.3f}, mean contact force "
      f"{fn.mean():.3f}, largest {fn.max():.3f} (sigma0 = 1)")

# 3. The biaxial tests (Fig. 3a): lateral stress sigma0, the axial strain imposed.
curves = {}
for mode in ("compression", "extension"):
    curve, final = femxdem.dem_biaxial(rev, mode, args.strain, quiet=True)
    curves[mode] = curve
    k = int(np.argmax(curve["q_over_sigma0"]))
    print(f"{mode}: peak q/sigma0 = {curve['q_over_sigma0'][k]:.3f} at eps1 = "
          f"{100 * curve['eps1'][k]:.2f} %, final {final}")
    with open(os.path.join(args.out, f"{mode}.csv"), "w") as f:
        f.write(",".join(curve) + "\n")
        for row in zip(*curve.values()):
            f.write(",".join(repr(float(v)) for v in row) + "\n")

fig, ax = plt.subplots(figsize=(6.4, 4.4))
ax2 = ax.twinx()
for mode, col in (("compression", "C0"), ("extension", "C3")):
    c = curves[mode]
    ax.plot(100 * abs(c["eps1"]), c["q_over_sigma0"], "-", color=col, label=mode)
    ax2.plot(100 * abs(c["eps1"]), 100 * c["eps_v"], "--", color=col)
ax.set_xlabel(r"$|\varepsilon_1|$ (%)")
ax.set_ylabel(r"$q/\sigma_0$ (solid)")
ax2.set_ylabel(r"$\varepsilon_v$ (%) (dashed, compression > 0)")
ax.set_ylim(bottom=0)
ax.legend(loc="lower right")
ax.set_title(f"Fig. 3a: biaxial tests of one {rev.particles}-disc REV")
fig.tight_layout()
fig.savefig(os.path.join(args.out, "fig3a.png"), dpi=130)

# 4. Mohr-Coulomb (Fig. 4): the line tangent to the compression and extension circles, at
#    the peak and at large strain (the mean over |eps1| > 4 %).
mc = femxdem.mohr_coulomb(curves["compression"], curves["extension"],
                          large_strain=min(0.04, 0.8 * args.strain),
                          png=os.path.join(args.out, "fig4.png"))
for state in ("peak", "large"):
    print(f"Mohr-Coulomb, {state}: phi = {mc[state]['phi_deg']:.1f} deg, "
          f"C/sigma0 = {mc[state]['c_over_sigma0']:.3f}")

# 5. A batch: four copies of the REV along four strain paths, one call per increment, all
#    advanced together -- what a macro code does with its Gauss points.
batch = femxdem.RevBatch([rev.copy() for _ in range(4)], ["--inertial", "1e-4"])
paths = 1e-3 * np.array([[[0, 0], [0, -1]],      # vertical compression
                         [[-1, 0], [0, 0]],      # horizontal compression
                         [[0, 1], [1, 0]],       # pure shear (symmetric)
                         [[-1, 0], [0, -1]]])    # isotropic compression
for step in range(3):
    batch.deform(paths)
    batch.commit()
sig = batch.stress
print("after 3 increments of 0.1 %: sigma_xx, sigma_yy, sigma_xy / sigma0 per path")
for name, s_ in zip(("vertical", "horizontal", "shear", "isotropic"), sig):
    print(f"  {name:10s} {s_[0, 0]:7.3f} {s_[1, 1]:7.3f} {s_[0, 1]:7.3f}")
print(f"wrote {args.out}/fig3a.png, fig4.png, compression.csv, extension.csv "
      f"({time.perf_counter() - t0:.0f} s)")
