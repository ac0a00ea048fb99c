#!/usr/bin/env python3
"""How the failed attempts of coupled runs ended, from their newton.csv files, and which of
them the extra iterations (fem::SolverOptions::extraIterations, docs/design.md, "When the
iterations are still converging") would have let go on.
  /usr/bin/python3 perf/failed_attempts.py NEWTON.csv ... [--tol 1e-2] [--window 5] [--extra 15]

An attempt that ran all its iterations is classed by the medians of its last `window`
relative residuals (L) and of the `window` before (B), as the solver judges it:
  falling: L <= 0.9 B and L above the tolerance (the extra iterations' case; `need` is the
           iterations its rate (L/B)^(1/window) takes to the tolerance, `extended` when
           need <= extra);
  floor:   L > 0.9 B (the floor rule's case, the cap aside);
  below:   L at or below the tolerance (its increments held it);
  other:   an attempt that ended before its last iteration (a REV out of steps, divergence).
Prints one line per file and the totals, with the range and median of the falling ones'
rate loss per iteration and L over the tolerance.
"""
import argparse
import csv
import math
import statistics


def classify(res, tol, w):
    if len(res) <= 2 * w:
        return "other", None
    last, before = statistics.median(res[-w:]), statistics.median(res[-2 * w:-w])
    if last <= tol:
        return "below", None
    if last > 0.9 * before:
        return "floor", None
    rate = (last / before) ** (1.0 / w)
    return "falling", (rate, last / tol, math.log(tol / last) / math.log(rate))


ap = argparse.ArgumentParser()
ap.add_argument("files", nargs="+")
ap.add_argument("--tol", type=float, default=1e-2, help="Newton's tolerance (--newton-tol)")
ap.add_argument("--window", type=int, default=5, help="SolverOptions::floorWindow")
ap.add_argument("--extra", type=int, default=15, help="--extra-iterations")
ap.add_argument("--max-iterations", type=int, default=25)
a = ap.parse_args()

total = {"falling": 0, "floor": 0, "below": 0, "other": 0}
falling = []
for f in a.files:
    counts = dict.fromkeys(total, 0)
    extended = []
    for r in csv.DictReader(open(f)):
        if r["converged"] == "1":
            continue
        res = [float(x) for x in r["residuals"].split(";") if x]
        if int(r["iterations"]) < a.max_iterations:
            kind, info = "other", None
        else:
            kind, info = classify(res, a.tol, a.window)
        counts[kind] += 1
        if info:
            falling.append(info)
            extended.append("step %s: need %.1f%s" % (r["step"], info[2],
                                                       " (extended)" if info[2] <= a.extra else ""))
    for k in total:
        total[k] += counts[k]
    print("%s: %s%s" % (f, ", ".join("%s %d" % kv for kv in counts.items()),
                        ("; " + "; ".join(extended)) if extended else ""))
print("all: %s, %d attempts" % (", ".join("%s %d" % kv for kv in total.items()),
                                sum(total.values())))
if falling:
    loss = [1 - x[0] for x in falling]
    over = [x[1] for x in falling]
    n_ext = sum(1 for x in falling if x[2] <= a.extra)
    print("falling: %.0f-%.0f %% an iteration (median %.0f %%), at %.1f-%.1fx the tolerance "
          "(median %.1fx); %d of %d within %d extra iterations"
          % (100 * min(loss), 100 * max(loss), 100 * statistics.median(loss), min(over), max(over),
             statistics.median(over), n_ext, len(falling), a.extra))
