#!/usr/bin/python3
"""The paper's Fig. 8 on several meshes: the eps_D map of each coupled run at one strain.

    /usr/bin/python3 scripts/epsd_maps.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] --at 3.0
        [--out FIG.png]

Each RUN_DIR is a `femxdem fem biaxial` run (finished, or one of its checkpoints:
checkpoint/step_NNNNN holds the same results.h5 and curve.csv up to that step). For each,
the converged step whose eps1 is nearest to --at (in %) is drawn on its deformed mesh,
eps_D = eps_I - eps_II per element, all panels on one colour scale; the step, its eps1
and the largest eps_D are printed and written into the panel's title. A run that has not
reached --at (by more than half a step) is refused, naming how far it got.
"""
import argparse
import csv
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from fem_dem_figures import deformed_elements  # noqa: E402  (beside this script)


def nearest_step(run, at):
    """Index (into the results' steps) of the axial point nearest to `at` (a strain, not %)."""
    path = f"{run}/curve.csv"
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror} (a femxdem fem biaxial run or checkpoint folder)")
    if not rows or "eps1" not in rows[0]:
        sys.exit(f"{path}: not a fem biaxial curve (no eps1 column)")
    axial = [(k, float(r["eps1"])) for k, r in enumerate(rows) if r.get("stage") in ("1", "1.0")]
    if not axial:
        sys.exit(f"{path}: no axial step yet")
    k, e = min(axial, key=lambda ke: abs(ke[1] - at))
    step = axial[1][1] - axial[0][1] if len(axial) > 1 else at
    if abs(e - at) > 0.5 * abs(step) + 1e-12:
        sys.exit(f"{run}: reached eps1 = {100 * axial[-1][1]:.3f} %, not {100 * at:.3f} %")
    return k, e


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("runs", nargs="+", metavar="LABEL=RUN_DIR")
    ap.add_argument("--at", type=float, required=True, help="eps1 in %%")
    ap.add_argument("--out", default="epsd_maps.png")
    a = ap.parse_args()
    panels = []
    for item in a.runs:
        if "=" not in item:
            sys.exit(f"'{item}': give LABEL=RUN_DIR, e.g. FD64=runs/fd64")
        label, run = item.split("=", 1)
        k, e = nearest_step(run, a.at / 100)
        path = f"{run}/results.h5"
        try:
            f = h5py.File(path, "r")
        except OSError as err:
            sys.exit(f"{path}: cannot read it ({err})")
        with f:
            name = f"step_{k:05d}"
            if name not in f:
                sys.exit(f"{path}: no {name} (curve.csv and results.h5 of different runs?)")
            polys, eps_d = deformed_elements(f, name)
        panels.append((label, e, name, polys, eps_d))
        print(f"{label}: {name}, eps1 {100 * e:.3f} %, eps_D up to {eps_d.max():.4f} "
              f"({len(polys)} elements)")
    vmax = max(p[4].max() for p in panels)
    fig, axes = plt.subplots(1, len(panels), figsize=(2.6 * len(panels) + 1.0, 5.2), squeeze=False)
    for ax, (label, e, name, polys, eps_d) in zip(axes[0], panels):
        pc = PolyCollection(polys, array=eps_d, cmap="viridis", edgecolors="k", linewidths=0.2)
        pc.set_clim(0.0, vmax)
        ax.add_collection(pc)
        ax.autoscale()
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"{label}\n$\\varepsilon_1$ = {100 * e:.2f} %, max {eps_d.max():.3f}",
                     fontsize=9)
    fig.colorbar(pc, ax=axes[0].tolist(), shrink=0.8, label=r"$\varepsilon_D$")
    fig.savefig(a.out, dpi=130)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
