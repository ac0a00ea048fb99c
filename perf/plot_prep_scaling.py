"""Log-log plot of preparation and biaxial-test cost against N from perf/data/prep_scaling.csv
(written by perf/prep_scaling.sh). Medians over seeds; slopes are least-squares fits of
log(median) against log(N). Usage: plot_prep_scaling.py CSV PNG"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

rows = list(csv.DictReader(open(sys.argv[1])))
data = defaultdict(lambda: defaultdict(list))  # (protocol, stage) -> N -> [(steps, s)]
for r in rows:
    data[(r["protocol"], r["stage"])][int(r["N"])].append((int(r["steps"]), float(r["seconds"])))


def medians(key):
    ns = sorted(data[key])
    steps = np.array([np.median([k for k, _ in data[key][n]]) for n in ns])
    secs = np.array([np.median([t for _, t in data[key][n]]) for n in ns])
    return np.array(ns, float), steps, secs


def slope(x, y):
    ok = y > 0
    return np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0] if ok.sum() >= 2 else float("nan")


fig, ax = plt.subplots(1, 3, figsize=(16, 5))
styles = {"compaction": "o-", "relaxation": "s-", "cohesion": "^-", "prepare": "D-", "biaxial": "v--"}
colors = {"compaction": "C0", "relaxation": "C1", "cohesion": "C2", "prepare": "C3", "biaxial": "C4"}
print("protocol,stage,N,median_steps,median_seconds,seeds")
fits = []
for (proto, stage) in sorted(data):
    ns, k, t = medians((proto, stage))
    for i, n in enumerate(ns):
        print("%s,%s,%d,%d,%.2f,%d" % (proto, stage, n, k[i], t[i], len(data[(proto, stage)][int(n)])))
    sk, st = slope(ns, k), slope(ns, t)
    fits.append((proto, stage, sk, st))
    label = "%s%s (steps ~N^%.2f, time ~N^%.2f)" % (stage, "" if proto == "new" else " [" + proto + "]", sk, st)
    ls = styles.get(stage, "x-")
    if proto != "new":
        ls = ls.replace("-", ":")
    c = colors.get(stage, "k")
    mfc = c if proto == "new" else "none"
    ax[0].loglog(ns, k, ls, color=c, mfc=mfc, label=label)
    ax[1].loglog(ns, t, ls, color=c, mfc=mfc,
                 label="%s%s (N^%.2f)" % (stage, "" if proto == "new" else " [" + proto + "]", st))
    if stage in ("prepare", "biaxial"):
        ax[2].semilogx(ns, 1e6 * t / (ns * k), ls, color=c, mfc=mfc, label=stage + ("" if proto == "new" else " [" + proto + "]"))
for proto, stage, sk, st in fits:
    print("# fit %s %s: steps ~ N^%.2f, seconds ~ N^%.2f" % (proto, stage, sk, st))
n0 = np.array([400.0, 6400.0])
ax[1].loglog(n0, 0.5 * n0 / n0[0], "k:", lw=1, label="slope 1 (linear)")
ax[0].set_xlabel("discs N")
ax[0].set_ylabel("DEM steps (median over seeds)")
ax[0].set_title("DEM steps (deterministic); biaxial: to eps1 = 0.2 %")
ax[1].set_xlabel("discs N")
ax[1].set_ylabel("wall seconds, one thread (median)")
ax[1].set_title("wall time (2-core Debian 12 VM, shared: noisy)")
ax[2].set_xlabel("discs N")
ax[2].set_ylabel("microseconds per particle-step (median time / steps)")
ax[2].set_title("cost per particle-step")
ax[2].set_ylim(bottom=0)
for a in ax:
    a.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=7)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
print("wrote", sys.argv[2])
