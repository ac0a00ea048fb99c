#!/usr/bin/env python3
"""The table and charts of perf/newton_strategies.sh: for every run NAME under OUTDIR (NAME/
and NAME.log), how far it got, how it ended and what it cost.
  /usr/bin/python3 perf/newton_strategies.py OUTDIR [--reference NAME] [--png PREFIX]

Columns: furthest eps1 (%), peak q/sigma0 and its eps1, q/sigma0 at eps1 = 2 % (linear
between the steps around it), converged axial steps, evaluations (Newton iterations and noise
probes, cut attempts included), failed attempts, steps accepted at the measured noise floor,
REV-steps (DEM steps summed over the REVs), wall seconds, REV-steps per REV per 0.1 % of eps1
before the peak and after it (their ratio is the post-peak penalty), and why it stopped.
With --reference NAME, the error of each run's q/sigma0 at the peak and at 2 % against it.
"""
import argparse
import csv
import glob
import os
import re

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--reference", default="")
ap.add_argument("--png", default="", help="prefix of the charts (_curves, _reach, _cost)")
ap.add_argument("--csv", default="", help="write the table as CSV here")
a = ap.parse_args()


def files(run):
    """curve.csv and newton.csv of a finished run, else of its last checkpoint."""
    if os.path.exists(os.path.join(run, "curve.csv")):
        return os.path.join(run, "curve.csv"), os.path.join(run, "newton.csv")
    steps = sorted(glob.glob(os.path.join(run, "checkpoint", "step_*[0-9]")))
    if not steps:
        return None, None
    return os.path.join(steps[-1], "curve.csv"), os.path.join(steps[-1], "newton.csv")


def at(xs, ys, x):
    for i in range(1, len(xs)):
        if xs[i - 1] <= x <= xs[i] and xs[i] > xs[i - 1]:
            t = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return None


def ending(log):
    text = open(log).read() if os.path.exists(log) else ""
    if re.search(r"^done: ", text, re.M):
        return "finished"
    m = re.search(r"^stopped: (.*)", text, re.M)  # a note appended to the log by hand
    if m:
        return "stopped: " + m.group(1)
    if re.search(r"^exit 124$", text, re.M):
        return "time limit"
    m = re.search(r"error: (.*)", text)
    if m:
        msg = m.group(1)
        n = re.search(r"last: ([^)]*)\)", msg)
        return "failed: " + (n.group(1) if n else msg[:80])
    return "running"


def summary(name):
    run = os.path.join(a.out, name)
    curve, newton = files(run)
    if not curve:
        return None
    rows = list(csv.DictReader(open(curve)))
    ax = [r for r in rows if r["stage"] == "1"]
    eps = [0.0] + [float(r["eps1"]) for r in ax]
    q = [0.0] + [float(r["q_over_sigma0"]) for r in ax]
    log = os.path.join(a.out, name + ".log")
    text = open(log).read() if os.path.exists(log) else ""
    m = re.search(r"(\d+) Gauss points", text)
    revs = int(m.group(1)) if m else 1
    m = re.search(r"^wall_seconds (\d+)", text, re.M)
    wall = int(m.group(1)) if m else None
    if wall is None:  # a run stopped from outside: the time of its last progress line
        t = re.findall(r"  ([0-9.]+)s  \(REVs", text)
        wall = int(float(t[-1])) if t else None
    nrows = [r for r in csv.DictReader(open(newton)) if r["stage"] == "axial"]
    evals = sum(int(r["iterations"]) + 1 for r in nrows)
    failed = sum(1 for r in nrows if r["converged"] == "0")
    noise = sum(1 for r in nrows if r.get("accepted_at_noise") == "1")
    floor = sum(1 for r in nrows if r.get("accepted_at_floor") == "1")
    conv = [r for r in nrows if r["converged"] == "1"]
    # Cumulative REV-steps after each converged axial step, against eps1 there.
    steps = [0] + [int(r["rev_steps"]) for r in conv]
    if len(steps) != len(eps):
        steps = steps[: len(eps)]
    # the REV-steps before the first axial step (preparation checks, the isotropic stage)
    first = [r for r in csv.DictReader(open(newton)) if r["stage"] != "axial"]
    base = int(first[-1]["rev_steps"]) if first and first[-1]["rev_steps"] not in ("", "-1") else 0
    steps[0] = base
    ipk = max(range(len(q)), key=lambda i: q[i])
    def cost(i, j):
        de = eps[j] - eps[i]
        return (steps[j] - steps[i]) / revs / (de / 0.001) if de > 0 and j < len(steps) else None
    before = cost(0, ipk)
    after = cost(ipk, len(eps) - 1) if ipk < len(eps) - 1 else None
    return dict(name=name, eps=eps, q=q, revs=revs, steps_=steps, furthest=eps[-1], peak=q[ipk], peakEps=eps[ipk],
                q2=at(eps, q, 0.02), steps=len(conv), evals=evals, failed=failed, noise=noise, floor=floor,
                revSteps=steps[-1], wall=wall, before=before, after=after, end=ending(log))


names = sorted(os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(a.out, "*.log")))
runs = [s for s in (summary(n) for n in names) if s]
ref = next((r for r in runs if r["name"] == a.reference), None)
f = lambda x, p=4: "" if x is None else f"{x:.{p}f}"
g = lambda x: "" if x is None else f"{x:.3g}"
head = ["run", "furthest eps1 %", "peak q/s0 (eps1 %)", "q/s0 at 2 %", "steps", "evaluations",
        "failed attempts", "at noise", "at floor", "REV-steps", "wall s", "cost before peak",
        "cost after peak", "after/before", "ended"]
if ref:
    head[4:4] = ["peak error %", "error at 2 %"]
print("| " + " | ".join(head) + " |")
print("|" + " --- |" * len(head))
table = []
for r in runs:
    ratio = r["after"] / r["before"] if r["after"] and r["before"] else None
    cells = [r["name"], f(100 * r["furthest"], 3), f"{r['peak']:.4f} ({100 * r['peakEps']:.3f})",
             f(r["q2"]), str(r["steps"]), str(r["evals"]), str(r["failed"]), str(r["noise"]),
             str(r["floor"]),
             g(r["revSteps"]), "" if r["wall"] is None else str(r["wall"]), g(r["before"]),
             g(r["after"]), f(ratio, 1), r["end"]]
    if ref:
        passed = lambda x: x["furthest"] > x["peakEps"] + 1e-9  # a peak behind it
        pe = 100 * (r["peak"] / ref["peak"] - 1) if passed(r) and passed(ref) else None
        e2 = 100 * (r["q2"] / ref["q2"] - 1) if r["q2"] and ref["q2"] else None
        cells[4:4] = [f(pe, 2), f(e2, 2)]
    print("| " + " | ".join(cells) + " |")
    table.append(cells)
if a.csv:
    with open(a.csv, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        w.writerows(table)
if a.png:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for k, r in enumerate(runs):
        ref_ = ref is not None and r["name"] == ref["name"]
        ax.plot([100 * e for e in r["eps"]], r["q"], label=r["name"] + (" (reference)" if ref_ else ""),
                lw=2.2 if ref_ else 1.1, color="k" if ref_ else f"C{k % 10}",
                ls="--" if r["name"].startswith("restart") else "-")
    ax.set_xlabel("eps1 (%)")
    ax.set_ylabel("q / sigma0")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.png + "_curves.png", dpi=110)
    # Reach and, with a reference, the error at 2 % against the DEM work it took (REV-steps
    # per REV: wall times of runs sharing a machine do not compare, the REV-steps do).
    fig, axes = plt.subplots(1, 2 if ref else 1, figsize=(11 if ref else 6, 4.5), squeeze=False)
    ax = axes[0][0]
    for k, r in enumerate(runs):
        ax.scatter(r["revSteps"] / r["revs"], 100 * r["furthest"], color=f"C{k % 10}",
                   marker="s" if r["name"].startswith("restart") else "o", label=r["name"])
    ax.set_xscale("log")
    ax.set_xlabel("REV-steps per REV, whole run")
    ax.set_ylabel("furthest eps1 reached (%)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if ref:
        ax = axes[0][1]
        for k, r in enumerate(runs):
            if r["q2"] is None or ref["q2"] is None or r is ref:
                continue
            c2 = at(r["eps"], [x / r["revs"] for x in r["steps_"]], 0.02)
            ax.scatter(c2, abs(100 * (r["q2"] / ref["q2"] - 1)), color=f"C{k % 10}", label=r["name"])
        c2 = at(ref["eps"], [x / ref["revs"] for x in ref["steps_"]], 0.02)
        ax.axvline(c2, color="k", lw=1, ls=":", label="reference's own cost")
        ax.set_xscale("log")
        ax.set_xlabel("REV-steps per REV to eps1 = 2 %")
        ax.set_ylabel("|error of q/sigma0 at 2 %| against the reference (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.png + "_reach.png", dpi=110)
    # The cost per 0.1 % of eps1 before and after the peak (runs that passed one).
    done = [r for r in runs if r["before"] and r["after"]]
    if done:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        xs = range(len(done))
        ax.bar([x - 0.2 for x in xs], [r["before"] for r in done], 0.4, label="up to the peak")
        ax.bar([x + 0.2 for x in xs], [r["after"] for r in done], 0.4, label="after the peak")
        ax.set_xticks(list(xs))
        ax.set_xticklabels([r["name"] for r in done], rotation=30, ha="right", fontsize=7)
        ax.set_yscale("log")
        ax.set_ylabel("REV-steps per REV per 0.1 % of eps1")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, axis="y")
        fig.tight_layout()
        fig.savefig(a.png + "_cost.png", dpi=110)
