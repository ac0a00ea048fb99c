#!/usr/bin/env python3
"""Newton behaviour of fem biaxial runs (issue 6 table, docs/validation.md): from each
run's newton.csv (DIR/newton.csv, or that of its last checkpoint for a run that stopped),
iterations per axial step, cut attempts, cumulative REV-steps and seconds at given strains.
  /usr/bin/python3 perf/newton_table.py --strain 0.008 NAME=DIR|NAME=NEWTON.csv ...
"""
import argparse
import csv
import glob
import os

ap = argparse.ArgumentParser()
ap.add_argument("--strain", type=float, required=True, help="the runs' final axial strain")
ap.add_argument("--marks", default="0.001,0.002,0.003,0.004,0.0055,0.008")
ap.add_argument("runs", nargs="+", help="NAME=DIR or NAME=newton.csv")
a = ap.parse_args()
marks = [float(m) for m in a.marks.split(",")]


def newtonLog(d):
    if os.path.isfile(d):  # a Newton log itself (docs/data/*_newton.csv)
        return d, "log"
    if os.path.exists(os.path.join(d, "newton.csv")):
        return os.path.join(d, "newton.csv"), "finished"
    steps = sorted(glob.glob(os.path.join(d, "checkpoint", "step_*[0-9]")))
    return os.path.join(steps[-1], "newton.csv"), "stopped after " + os.path.basename(steps[-1])


for spec in a.runs:
    name, d = spec.split("=", 1)
    path, state = newtonLog(d)
    rows = [r for r in csv.DictReader(open(path)) if r["stage"] == "axial"]
    print(f"== {name} ({state})")
    iters = cuts = 0
    revSteps = 0
    seconds = 0.0
    stepIters = []
    k = 0
    for r in rows:
        iters += int(r["iterations"])
        seconds = float(r["seconds"])  # cumulative since the start of the run
        if r["converged"] != "1":
            cuts += 1
            continue
        revSteps = int(r["rev_steps"])  # cumulative; -1 on failed attempts
        stepIters.append(int(r["iterations"]))
        eps = float(r["load_factor_to"]) * a.strain
        while k < len(marks) and eps >= marks[k] - 1e-12:
            print(f"  to eps1 = {100 * marks[k]:.2f} %: {len(stepIters)} steps, iterations "
                  f"{iters} in all (per step {stepIters[-8:]}), {cuts} cut attempts, "
                  f"{revSteps / 1e6:.1f} M REV-steps, {seconds:.0f} s")
            k += 1
    furthest = max((float(r["load_factor_to"]) for r in rows if r["converged"] == "1"), default=0)
    print(f"  last converged eps1 = {100 * furthest * a.strain:.3f} %")
