#!/usr/bin/python3
"""Accuracy against speed of the pure-DEM biaxial test (issue 7 chart), from
perf/data/accuracy_speed.csv (perf/accuracy_speed.sh): the error of peak q/sigma0 and of
q/sigma0 at eps1 = 3 % against the run with I = 1e-6, damping 0.3, plotted against the
DEM time of each run. Filled markers satisfy the paper's quasi-static criterion I < 1e-4
(§3, after Radjai & Dubois 2011); hollow ones do not. Writes perf/accuracy_speed.png.
    /usr/bin/python3 perf/plot_accuracy_speed.py"""
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
rows = list(csv.DictReader(open(os.path.join(here, "data", "accuracy_speed.csv"))))
ref = next(r for r in rows if float(r["inertial"]) == 1e-6 and float(r["damping"]) == 0.3)
refPeak, refQ3 = float(ref["peak_q"]), float(ref["q_at_3pct"])
colours = {"0.1": "tab:blue", "0.3": "tab:green", "0.6": "tab:red"}
fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharex=True)
for r in rows:
    if r is ref or r["steps"] == "nan":
        continue
    inertial = float(r["inertial"])
    seconds = int(r["steps"]) * 400 * float(r["s_per_million_particle_steps"]) / 1e6
    quasiStatic = inertial < 1e-4
    style = dict(color=colours.get(r["damping"], "k"), ms=7,
                 mfc=colours.get(r["damping"], "k") if quasiStatic else "none")
    for ax, key, refValue in ((axes[0], "peak_q", refPeak), (axes[1], "q_at_3pct", refQ3)):
        if r[key] == "nan":
            ax.plot(seconds, 1.0, "x", color=style["color"], ms=8)
            ax.annotate(f"I={r['inertial']}: {r['end']}", (seconds, 1.0), fontsize=7,
                        xytext=(4, -10), textcoords="offset points")
            continue
        err = max(abs(float(r[key]) - refValue) / refValue, 1e-5)
        ax.plot(seconds, err, "^" if r.get("precision") == "fp32" else "o", **style)
        ax.annotate(f"I={r['inertial']}", (seconds, err), fontsize=7, xytext=(4, 3),
                    textcoords="offset points")
for ax, title in ((axes[0], "peak q/σ0"), (axes[1], "q/σ0 at ε1 = 3 %")):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("DEM time of the test, 1 thread (s)")
    ax.set_title(f"relative error of {title} vs I = 1e-6")
    ax.grid(True, which="both", alpha=0.3)
axes[0].set_ylabel("relative error")
for d, c in colours.items():
    axes[1].plot([], [], "o", color=c, label=f"damping {d}")
axes[1].plot([], [], "o", color="k", label="I < 1e-4 (paper's quasi-static criterion)")
axes[1].plot([], [], "o", color="k", mfc="none", label="I ≥ 1e-4")
axes[1].plot([], [], "x", color="k", label="test stopped (σ_xx not held)")
axes[1].plot([], [], "^", color="k", label="fp32 contacts (host SIMD pass)")
axes[1].legend(fontsize=7, loc="lower left")
fig.suptitle(f"400-disc REV (seed 1), biaxial compression to 3 %: reference peak "
             f"{refPeak:.3f}, q(3 %) {refQ3:.3f}", fontsize=9)
fig.tight_layout()
out = os.path.join(here, "accuracy_speed.png")
fig.savefig(out, dpi=120)
print("wrote", out)
