#!/usr/bin/python3
"""How well does the biaxial test hold sigma_2 = sigma0, and what does its error change?

`dem biaxial` of 400-disc REVs in compression and extension to --strain (6 %) with each
lateral servo of VARIANTS: the error |sigma_xx - sigma0| / sigma0 along the curve (median,
99th percentile, maximum over the points after the first, every 1e-4 of strain), the peak
q/sigma0, and `dem mohr-coulomb`'s two parameter sets (peak; mean circles over |eps1| > 4 %).

    /usr/bin/python3 perf/servo_study.py OUT --femxdem build/release/apps/femxdem \
        --revs REV_DIR --seeds 1,2,3

REV_DIR holds rev_sN.h5 (as perf/large_strain.py prepares them); the curves go to
OUT/sN_MODE_VARIANT.csv (a finished curve is not run again), the table to OUT/table.md;
--png draws the lateral error and q/sigma0 of the first seed's curves.
"""
import argparse
import os
import re
import subprocess

import numpy as np

VARIANTS = {  # name: dem biaxial options
    "p1": ["--servo", "proportional", "--servo-transits", "1"],
    "p0.05": ["--servo", "proportional", "--servo-transits", "0.05"],
    "ff0.05": ["--servo", "feed-forward", "--servo-transits", "0.05"],
}

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--femxdem", default="build/release/apps/femxdem")
ap.add_argument("--revs", required=True)
ap.add_argument("--seeds", default="1,2,3")
ap.add_argument("--strain", default="0.06")
ap.add_argument("--variants", default=",".join(VARIANTS))
ap.add_argument("--png", default="")
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)


def curve(seed, mode, v):
    path = os.path.join(a.out, f"s{seed}_{mode}_{v}.csv")
    if not os.path.exists(path):
        subprocess.run([a.femxdem, "dem", "biaxial", "--rev",
                        os.path.join(a.revs, f"rev_s{seed}.h5"), "--mode", mode, "--strain",
                        a.strain, "--threads", "1", "--csv", path, "--out",
                        os.path.join(a.out, f"s{seed}_{mode}_{v}.h5")] + VARIANTS[v],
                       check=True, stdout=subprocess.DEVNULL)
    return path


def mohr(comp, ext):
    out = subprocess.run([a.femxdem, "dem", "mohr-coulomb", "--compression", comp,
                          "--extension", ext], check=True, capture_output=True, text=True).stdout
    sets = re.findall(r"phi = ([-0-9.]+) deg  C/sigma0 = ([-0-9.]+)", out)
    return [(float(p), float(c)) for p, c in sets]


rows = []
for seed in a.seeds.split(","):
    for v in a.variants.split(","):
        paths = {m: curve(seed, m, v) for m in ("compression", "extension")}
        stats = []
        for m in ("compression", "extension"):
            d = np.genfromtxt(paths[m], delimiter=",", names=True)
            e = np.abs(d["sigma_xx_over_sigma0"][1:] - 1)
            stats.append((m, np.median(e), np.percentile(e, 99), e.max(), d["q_over_sigma0"].max()))
        sets = mohr(paths["compression"], paths["extension"])
        rows.append((seed, v, stats, sets))

with open(os.path.join(a.out, "table.md"), "w") as f:
    f.write("| seed | servo | compression: median, p99, max error | extension: median, p99, "
            "max error | peak q/σ0 (compression) | φ_p, C_p/σ0 | φ_t, C_t/σ0 |\n")
    f.write("| --- | --- | --- | --- | --- | --- | --- |\n")
    for seed, v, stats, sets in rows:
        c, e = stats
        (pp, cp), (pt, ct) = sets[0], sets[1]
        peak, large = f"{pp:.1f}°, {cp:.2f}", f"{pt:.1f}°, {ct:.2f}"
        f.write(f"| {seed} | {v} | {100*c[1]:.2f}, {100*c[2]:.2f}, {100*c[3]:.2f} % | "
                f"{100*e[1]:.2f}, {100*e[2]:.2f}, {100*e[3]:.2f} % | {c[4]:.3f} | {peak} | "
                f"{large} |\n")
print(open(os.path.join(a.out, "table.md")).read())

if a.png:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    seed = a.seeds.split(",")[0]
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex="col")
    for col, mode in enumerate(("compression", "extension")):
        for v in a.variants.split(","):
            d = np.genfromtxt(os.path.join(a.out, f"s{seed}_{mode}_{v}.csv"), delimiter=",",
                              names=True)
            e = np.abs(d["eps1"]) * 100
            ax[0, col].plot(e, 100 * (d["sigma_xx_over_sigma0"] - 1), lw=0.7, label=v)
            ax[1, col].plot(e, d["q_over_sigma0"], lw=0.7, label=v)
        ax[0, col].set_title(f"seed {seed}, {mode}")
        ax[0, col].set_ylabel("(σ_xx − σ0)/σ0 (%)")
        ax[1, col].set_ylabel("q/σ0")
        ax[1, col].set_xlabel("|ε1| (%)")
        ax[0, col].axhline(0, color="k", lw=0.5)
        ax[0, col].legend(title="servo (p: proportional, ff: feed-forward; transits)")
    fig.tight_layout()
    fig.savefig(a.png, dpi=120)
