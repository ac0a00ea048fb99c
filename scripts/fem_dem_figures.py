#!/usr/bin/python3
"""Figures of a coupled FEM x DEM biaxial run (paper Fig. 7 and 8).

    /usr/bin/python3 scripts/fem_dem_figures.py RUN_DIR [--dem DEM_CURVE.csv] [--label L]

    /usr/bin/python3 scripts/fem_dem_figures.py RUN_DIR --elements A,B

Writes RUN_DIR/fig7_curve.png (q/sigma0 against eps1, with the pure-DEM curve of the same
REV when given), RUN_DIR/fig8_mesh_epsD.png (deformed mesh, elements coloured by the
deviatoric strain eps_D = eps_I - eps_II at the last step) and RUN_DIR/fig10_principal.png
(paper Fig. 10-11: principal stresses sigma_1 >= sigma_2, compression positive, and the
direction of sigma_1 against eps1 in two elements; by default the elements of largest
and smallest eps_D at the last step, i.e. the most and least strained, in and out of a
band when one forms), from RUN_DIR/curve.csv and RUN_DIR/results.h5 as `femxdem fem
biaxial` writes them.
"""
import argparse
import csv
import math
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


def deformed_elements(f, step):
    """Each Q8 element of results.h5 (an open h5py file) at `step` (a /step_NNNNN name) as a
    polygon on the deformed mesh, and its eps_D: what the eps_D maps draw."""
    geo, topo = f["mesh/geometry"][()], f["mesh/topology"][()]
    xy = geo[:, :2] + f[f"{step}/displacement"][()][:, :2]
    # Q8 corner nodes then mid-side nodes: outline corner, mid, corner, ... for a smooth polygon.
    order = [0, 4, 1, 5, 2, 6, 3, 7]
    return [xy[e[order]] for e in topo], f[f"{step}/cell/eps_D"][()]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--dem", help="pure-DEM biaxial curve of the same REV (femxdem dem biaxial --csv)")
    ap.add_argument("--label", default="FEM x DEM")
    ap.add_argument("--elements", help="two element indices (0-based) for fig10, e.g. 3,12")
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
        steps = sorted(k for k in f.keys() if k.startswith("step_"))
        polys, epsD = deformed_elements(f, steps[-1])
    fig, ax = plt.subplots(figsize=(3.6, 6))
    pc = PolyCollection(polys, array=epsD, cmap="viridis", edgecolors="k", linewidths=0.3)
    ax.add_collection(pc)
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_title(rf"$\varepsilon_D$ at $\varepsilon_1$ = {100 * float(axial[-1]['eps1']):.2f}%")
    fig.colorbar(pc, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(f"{a.run}/fig8_mesh_epsD.png", dpi=130)

    # Fig. 10-11: principal stresses and the direction of the major one in two elements.
    # results.h5 stores Cauchy stresses tension positive: sigma_I >= sigma_II, so in the
    # paper's compression-positive convention sigma_1 = -sigma_II and sigma_2 = -sigma_I,
    # and sigma_1 acts perpendicular to the stored direction of sigma_I.
    if a.elements:
        try:
            chosen = [int(x) for x in a.elements.split(",")]
        except ValueError:
            sys.exit(f"--elements {a.elements}: give two element indices, e.g. 3,12")
        if len(chosen) != 2 or not all(0 <= e < len(polys) for e in chosen):
            sys.exit(f"--elements {a.elements}: two indices in [0, {len(polys) - 1}] are needed")
    else:
        chosen = [int(epsD.argmax()), int(epsD.argmin())]
    series = {e: ([], [], [], [], []) for e in chosen}
    with h5py.File(f"{a.run}/results.h5") as f:
        for k in steps:
            g = f[k]
            if int(g.attrs.get("stage", 1)) != 1:
                continue
            e1 = 100 * float(g.attrs["eps1"])
            sI, sII = g["cell/sigma_I"][()], g["cell/sigma_II"][()]
            d = g["cell/sigma_I_direction"][()]
            eD = g["cell/eps_D"][()]
            for e in chosen:
                # in [0, 180): 90 is vertical, the loading axis of the test
                angle = (math.degrees(math.atan2(d[e][1], d[e][0])) + 90.0) % 180.0
                series[e][0].append(e1)
                series[e][1].append(-sII[e])
                series[e][2].append(-sI[e])
                series[e][3].append(angle)
                series[e][4].append(eD[e])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.8))
    for e, style in zip(chosen, ("-", "--")):
        x, s1, s2, th, _ = series[e]
        tag = f"element {e} (eps_D {epsD[e]:.4f})"
        ax1.plot(x, s1, "o" + style, ms=3, label=rf"$\sigma_1$, {tag}")
        ax1.plot(x, s2, "s" + style, ms=3, label=rf"$\sigma_2$, {tag}")
        ax2.plot(x, th, "o" + style, ms=3, label=tag)
    ax1.set_xlabel(r"$\varepsilon_1$ (%)")
    ax1.set_ylabel(r"principal stress / $\sigma_0$ (compression > 0)")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7)
    ax2.set_xlabel(r"$\varepsilon_1$ (%)")
    ax2.set_ylabel(r"direction of $\sigma_1$ from the x axis (degrees)")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f"{a.run}/fig10_principal.png", dpi=130)
    # The two elements at the peak of the curve and at the last step, as numbers (in the band
    # eps_D keeps growing after the peak; outside it, it falls back: unloading).
    x0 = series[chosen[0]][0]
    # The peak in the direction of the test: the largest q in compression, the least
    # (most negative) in extension (eps1 < 0).
    sign = -1.0 if float(axial[-1]["eps1"]) < 0 else 1.0
    top = max(axial, key=lambda r: sign * float(r["q_over_sigma0"]))
    peak = min(range(len(x0)), key=lambda i: abs(x0[i] - 100 * float(top["eps1"])))
    for e in chosen:
        x, s1, _, th, eD = series[e]
        print(f"element {e}: eps1 {x[peak]:.3f} % (peak of q) -> {x[-1]:.3f} %: eps_D "
              f"{eD[peak]:.4f} -> {eD[-1]:.4f}, sigma_1 {s1[peak]:.3f} -> {s1[-1]:.3f}, "
              f"direction {th[peak]:.2f} -> {th[-1]:.2f} deg (range after the peak "
              f"{min(th[peak:]):.2f} .. {max(th[peak:]):.2f})")
    print(f"wrote {a.run}/fig7_curve.png, {a.run}/fig8_mesh_epsD.png and "
          f"{a.run}/fig10_principal.png (elements {chosen[0]}, {chosen[1]})")


if __name__ == "__main__":
    main()
