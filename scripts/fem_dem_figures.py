#!/usr/bin/python3
"""Figures of a coupled FEM x DEM biaxial run (paper Fig. 7 and 8).

    /usr/bin/python3 scripts/fem_dem_figures.py RUN_DIR [--dem DEM_CURVE.csv] [--label L]

Writes RUN_DIR/fig7_curve.png (q/sigma0 against eps1, with the pure-DEM curve of the same
REV when given) and RUN_DIR/fig8_mesh_epsD.png (deformed mesh, elements coloured by the
deviatoric strain eps_D = eps_I - eps_II at the last step), from RUN_DIR/curve.csv and
RUN_DIR/results.h5 as `femxdem fem biaxial` writes them.
"""
import argparse
import csv
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402


def read_curve(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows or "eps1" not in rows[0] or "q_over_sigma0" not in rows[0]:
        sys.exit(f"{path}: not a curve with columns eps1,q_over_sigma0")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--dem", help="pure-DEM biaxial curve of the same REV (femxdem dem biaxial --csv)")
    ap.add_argument("--label", default="FEM x DEM")
    a = ap.parse_args()

    rows = read_curve(f"{a.run}/curve.csv")
    axial = [r for r in rows if r.get("stage", "1") in ("1", "1.0")] or rows
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([100 * float(r["eps1"]) for r in axial], [float(r["q_over_sigma0"]) for r in axial],
            "o-", ms=3, label=a.label)
    if a.dem:
        dem = read_curve(a.dem)
        ax.plot([100 * float(r["eps1"]) for r in dem], [float(r["q_over_sigma0"]) for r in dem],
                "k-", lw=1, label="pure DEM, same REV")
    ax.set_xlabel(r"$\varepsilon_1$ (%)")
    ax.set_ylabel(r"$q/\sigma_0$")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(f"{a.run}/fig7_curve.png", dpi=130)

    with h5py.File(f"{a.run}/results.h5") as f:
        geo = f["mesh/geometry"][()]
        topo = f["mesh/topology"][()]
        steps = sorted(k for k in f.keys() if k.startswith("step_"))
        last = steps[-1]
        u = f[f"{last}/displacement"][()]
        epsD = f[f"{last}/cell/eps_D"][()]
    xy = geo[:, :2] + u[:, :2]
    # Q8 corner nodes then mid-side nodes: outline corner, mid, corner, ... for a smooth polygon.
    order = [0, 4, 1, 5, 2, 6, 3, 7]
    polys = [xy[e[order]] for e in topo]
    fig, ax = plt.subplots(figsize=(3.6, 6))
    pc = PolyCollection(polys, array=epsD, cmap="viridis", edgecolors="k", linewidths=0.3)
    ax.add_collection(pc)
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_title(rf"$\varepsilon_D$ at $\varepsilon_1$ = {100 * float(axial[-1]['eps1']):.2f}%")
    fig.colorbar(pc, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(f"{a.run}/fig8_mesh_epsD.png", dpi=130)
    print(f"wrote {a.run}/fig7_curve.png and {a.run}/fig8_mesh_epsD.png")


if __name__ == "__main__":
    main()
