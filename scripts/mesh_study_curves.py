#!/usr/bin/python3
"""The mesh study of issue 6 in one chart and one table: several coupled runs' curves.

    /usr/bin/python3 scripts/mesh_study_curves.py LABEL=CURVE.csv [LABEL=CURVE.csv ...]
        [--dem DEM_CURVE.csv] [--at 0.1,0.3,0.85,1.0] [--out FIG.png]

Each CURVE.csv is a `femxdem fem biaxial` curve (columns eps1,q_over_sigma0; only the axial
stage is drawn when a stage column is there), --dem the pure-DEM curve of the same REV
(`femxdem dem biaxial --csv`). Prints, for every curve, its peak (q/sigma0 and eps1) and
q/sigma0 at the strains of --at (in %, linear interpolation between the converged steps;
blank past a curve's end), as a Markdown table, and draws all of them into --out.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from fem_dem_figures import read_curve  # noqa: E402  (beside this script)


def axial_curve(path):
    """eps1 (%) and q/sigma0 of the axial stage of a curve file."""
    rows = read_curve(path)
    axial = [r for r in rows if r.get("stage", "1") in ("1", "1.0")] or rows
    return [100 * float(r["eps1"]) for r in axial], [float(r["q_over_sigma0"]) for r in axial]


def at(e, q, x):
    """q at strain x (%) by linear interpolation, None outside the curve."""
    for k in range(1, len(e)):
        if e[k - 1] <= x <= e[k] and e[k] > e[k - 1]:
            t = (x - e[k - 1]) / (e[k] - e[k - 1])
            return q[k - 1] + t * (q[k] - q[k - 1])
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("curves", nargs="+", help="LABEL=CURVE.csv")
    ap.add_argument("--dem", help="pure-DEM curve of the same REV")
    ap.add_argument("--at", default="0.1,0.2,0.3,0.5,0.8,0.85,0.9,0.95,1.0",
                    help="strains (%%) for the table")
    ap.add_argument("--out", default="mesh_study_curves.png")
    a = ap.parse_args()
    runs = []
    for c in a.curves:
        if "=" not in c:
            sys.exit(f"{c}: give LABEL=CURVE.csv")
        label, path = c.split("=", 1)
        runs.append((label, *axial_curve(path)))
    if a.dem:
        runs.append(("pure DEM", *axial_curve(a.dem)))
    strains = [float(s) for s in a.at.split(",")]

    print("| curve | peak q/σ0 (ε1 %) | " + " | ".join(f"{s:g} %" for s in strains) + " |")
    print("| --- | --- | " + " | ".join("---" for _ in strains) + " |")
    for label, e, q in runs:
        k = max(range(len(q)), key=lambda i: q[i])
        cells = []
        for s in strains:
            v = at(e, q, s)
            cells.append("" if v is None else f"{v:.4f}")
        print(f"| {label} | {q[k]:.4f} ({e[k]:.3f}) | " + " | ".join(cells) + " |")

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for label, e, q in runs:
        if label == "pure DEM":
            ax.plot(e, q, "k-", lw=1, label="pure DEM, same REV")
        else:
            ax.plot(e, q, "o-", ms=2.5, lw=1.2, label=label)
    ax.set_xlabel(r"$\varepsilon_1$ (%)")
    ax.set_ylabel(r"$q/\sigma_0$")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=130)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
