#!/usr/bin/python3
"""Throughput against batch size per backend (issue 7 chart), from the benchmark CSVs:
perf/data/bench_rev_cpu*.csv (perf/bench_rev.sh) and perf/data/bench_rev_gpu*.csv
(perf/gpu/bench_gpu.sh). Writes perf/throughput.png.
    /usr/bin/python3 perf/plot_throughput.py"""
import csv
import glob
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
fig, ax = plt.subplots(figsize=(11, 5))
for path in sorted(glob.glob(os.path.join(here, "data", "bench_rev_cpu*.csv"))):
    if path.endswith("_sheared.csv"):
        continue
    rows = list(csv.DictReader(open(path)))
    for backend, threads in (("Serial", "1"), ("OpenMP", "1"), ("OpenMP", "2")):
        pts = sorted((int(r["batch"]), float(r["particle_steps_per_s"])) for r in rows
                     if r["backend"] == backend and r["threads"] == threads)
        if pts:
            ax.plot(*zip(*pts), "o--", ms=4, alpha=0.7,
                    label=f"{backend} {threads} thr, isotropic ({os.path.basename(path)})")
sheared = os.path.join(here, "data", "bench_rev_cpu_sheared.csv")  # perf/bench_rev_simd.sh
if os.path.exists(sheared):
    rows = list(csv.DictReader(open(sheared)))
    for threads, precision, path, marker in (("1", "fp64", "scalar", "x-"), ("1", "fp64", "simd", "D-"),
                                             ("2", "fp64", "simd", "D-"), ("1", "fp32", "scalar", "v:"),
                                             ("1", "fp32", "simd", "v-"), ("2", "fp32", "simd", "v-")):
        pts = sorted((int(r["batch"]), float(r["particle_steps_per_s"])) for r in rows
                     if r["threads"] == threads and r["precision"] == precision and r["path"] == path
                     and r["particle_steps_per_s"])
        if pts:
            ax.plot(*zip(*pts), marker, ms=5,
                    label=f"CPU {threads} thr, sheared, {precision} {path}")
# The sweep of the Cuda kernel that is the default now (perf/gpu/bench_gpu.sh).
CURRENT_GPU = "bench_rev_gpu_h100_owner.csv"
earlier_labelled = False
for path in sorted(glob.glob(os.path.join(here, "data", "bench_rev_gpu*.csv"))):
    rows = list(csv.DictReader(open(path)))
    if "pair_loop" in rows[0]:  # kernel-option sets (kernel_profile.sh VARIANTS): one batch size
        for r in rows:
            loop = "pairs" if r["pair_loop"] == "1" else "discs"
            ax.plot(int(r["batch"]) * (1.08 if r["precision"] == "fp32" else 1.0),
                    float(r["particle_steps_per_s"]), "^" if r["precision"] == "fp32" else "*",
                    ms=8, color="tab:red" if loop == "pairs" else "tab:gray",
                    label=f"Cuda {r['precision']}, sheared, over {loop} ({r['machine']})")
        continue
    # The current kernel's sweep in colour, the earlier kernels' in gray.
    current = os.path.basename(path) == CURRENT_GPU
    for state in ("sheared", "isotropic"):
        for precision in ("fp64", "fp32"):  # older CSVs have no precision column: fp64
            pts = sorted((int(r["batch"]), float(r["particle_steps_per_s"])) for r in rows
                         if r["state"] == state and r.get("precision", "fp64") == precision
                         and r["particle_steps_per_s"])
            if not pts:
                continue
            style = dict(ms=4, lw=1.6) if current else dict(ms=2, lw=0.7, color="0.6", alpha=0.7)
            if current:
                label = f"Cuda {precision}, {state} ({rows[0]['machine']}, {CURRENT_GPU})"
            else:  # one legend entry for all of them
                label = None if earlier_labelled else "Cuda, earlier kernels (perf/data)"
                earlier_labelled = True
            ax.plot(*zip(*pts), ("s" if precision == "fp64" else "^") +
                    ("-" if state == "sheared" else ":"), **style, label=label)
ax.axhline(3e10, color="k", lw=0.8, ls=":")
ax.text(1.1, 3.3e10, "issue 7 target, H100 fp64 (3e10)", fontsize=8)
ax.axhline(5e10, color="k", lw=0.8, ls="--")
ax.text(1.1, 5.5e10, "issue 7 target, H100 fp32 contacts (5e10)", fontsize=8)
ax.axhline(4e7, color="gray", lw=0.8, ls=":")
ax.text(1.1, 4.4e7, "issue 7 target, CPU fp64 per core (4e7)", fontsize=8, color="gray")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("batch size (REVs of 400 discs)")
ax.set_ylabel("particle-steps per second")
ax.set_title("femxdem bench rev: throughput against batch size")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
fig.tight_layout()
out = os.path.join(here, "throughput.png")
fig.savefig(out, dpi=120)
print("wrote", out)
