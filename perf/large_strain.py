#!/usr/bin/python3
"""Is the REV's large-strain state of 4-6 % still transient? (issue: the REV at large strain)

Biaxial compression and extension of 400-disc REVs to --strain (default 15 %), then the
Mohr-Coulomb line through the mean circles of successive windows of |eps1| (4-5 %, 5-6 %,
8-10 %, 12-15 %) and the cohesive fraction along the tests.

    PYTHONPATH=build/release/python /usr/bin/python3 perf/large_strain.py OUT --seeds 1,2,3

Writes OUT/seedN_{compression,extension}.csv (the curves) and prints the table; the REVs are
prepared with the defaults (paper Table 1) unless OUT/rev_sN.h5 exists already.
"""
import argparse
import os

import numpy as np

import femxdem

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--seeds", default="1,2,3")
ap.add_argument("--particles", type=int, default=400)
ap.add_argument("--strain", type=float, default=0.15)
ap.add_argument("--threads", type=int, default=1)
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)
femxdem.initialize(threads=a.threads)
windows = [(0.04, 0.05), (0.05, 0.06), (0.08, 0.10), (0.12, 0.15)]


def write(path, curve):
    with open(path, "w") as f:
        f.write(",".join(curve) + "\n")
        for row in zip(*curve.values()):
            f.write(",".join(repr(float(v)) for v in row) + "\n")


def window_mean(curve, lo, hi):
    e = np.abs(curve["eps1"])
    m = (e > lo) & (e <= hi)
    return curve["sigma1_over_sigma0"][m].mean(), curve["sigma2_over_sigma0"][m].mean()


def line(c1, c2):
    """The Mohr-Coulomb line tangent to two circles (sigma1, sigma3): (phi, C)."""
    return femxdem.mohr_coulomb_fit(c1[0], c1[1], c2[0], c2[1])


print(f"{'seed':>4} {'window %':>9} {'phi deg':>8} {'C/sigma0':>9} {'cohesive c/e':>13}")
for seed in map(int, a.seeds.split(",")):
    path = os.path.join(a.out, f"rev_s{seed}.h5")
    rev = femxdem.Rev.load(path) if os.path.exists(path) else \
        femxdem.Rev.prepare(particles=a.particles, seed=seed, quiet=True)
    if not os.path.exists(path):
        rev.save(path)
    curves = {}
    for mode in ("compression", "extension"):
        csv = os.path.join(a.out, f"seed{seed}_{mode}.csv")
        if os.path.exists(csv):
            curves[mode] = femxdem.read_curve(csv)
        else:
            curves[mode], _ = femxdem.dem_biaxial(rev, mode, a.strain, point_every=1e-3,
                                                  quiet=True)
            write(csv, curves[mode])
    for lo, hi in windows:
        phi, c = line(window_mean(curves["compression"], lo, hi),
                      window_mean(curves["extension"], lo, hi))
        frac = [curves[m]["cohesive_fraction"][np.abs(curves[m]["eps1"]) <= hi][-1]
                for m in ("compression", "extension")]
        print(f"{seed:4d} {100 * lo:4.0f}-{100 * hi:<4.0f} {phi:8.1f} {c:9.3f} "
              f"{frac[0]:6.2f}/{frac[1]:.2f}", flush=True)
