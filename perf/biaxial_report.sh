#!/usr/bin/env bash
# Tables and figures of docs/validation.md ("Pure-DEM biaxial tests") from the outputs of
# perf/biaxial_validation.sh. Usage: perf/biaxial_report.sh FEMXDEM RUNDIR FIGDIR
set -euo pipefail
exe=$(realpath "$1"); runs=$(realpath "$2"); figs=$(realpath -m "$3"); mkdir -p "$figs"
here=$(cd "$(dirname "$0")/.." && pwd); py=/usr/bin/python3
cd "$runs"
echo "## peak and Mohr-Coulomb per seed (400 discs)"
for s in 1 2 3 4 5; do
  [ -f c400_s${s}_extension.csv ] || continue
  echo "seed $s"
  grep -h "peak q" c400_s${s}_compression.log c400_s${s}_extension.log
  "$exe" dem mohr-coulomb --compression c400_s${s}_compression.csv \
    --extension c400_s${s}_extension.csv --circles mohr_s$s.csv | grep -E "phi|circle"
done
$py - <<'PY'
import glob, numpy as np
rows = {}
for f in sorted(glob.glob("mohr_s*.csv")):
    d = np.genfromtxt(f, delimiter=",", names=True, dtype=None, encoding=None)
    rows[f] = d
def stat(name, vals):
    v = np.array(vals); print("%-34s mean %.3f  std %.3f  min %.3f  max %.3f  (n=%d)" % (name, v.mean(), v.std(ddof=1) if len(v) > 1 else 0, v.min(), v.max(), len(v)))
for state in ("peak", "large"):
    stat("phi_deg " + state, [d["phi_deg"][d["state"] == state][0] for d in rows.values()])
    stat("C/sigma0 " + state, [d["c_over_sigma0"][d["state"] == state][0] for d in rows.values()])
for mode in ("compression", "extension"):
    q, e, ev = [], [], []
    for f in sorted(glob.glob("c400_s*_%s.csv" % mode)):
        c = np.genfromtxt(f, delimiter=",", names=True)
        k = c["q_over_sigma0"].argmax(); q.append(c["q_over_sigma0"][k]); e.append(100 * c["eps1"][k])
        ev.append(100 * c["eps_v"][-1])
        late = np.abs(c["eps1"]) > 0.04
        print("%s: q_peak %.3f at eps1 %.2f%%, plateau q (|eps1|>4%%) %.3f, eps_v(end) %.2f%%, max|sxx-1| %.4f, 99pct %.4f, median %.4f, max I %.1e"
              % (f, q[-1], e[-1], c["q_over_sigma0"][late].mean(), ev[-1],
                 np.abs(c["sigma_xx_over_sigma0"] - 1).max(), np.percentile(np.abs(c["sigma_xx_over_sigma0"] - 1), 99),
                 np.median(np.abs(c["sigma_xx_over_sigma0"] - 1)), c["inertial_number"].max()))
    stat("q_peak " + mode, q); stat("eps1_peak(%) " + mode, e); stat("eps_v end(%) " + mode, ev)
PY
# Mean circles over the seeds for the Mohr figure.
$py - <<'PY' > mohr_mean.csv
import glob, numpy as np
ds = [np.genfromtxt(f, delimiter=",", names=True, dtype=None, encoding=None) for f in sorted(glob.glob("mohr_s*.csv"))]
print("circle,state,sigma1_over_sigma0,sigma3_over_sigma0,phi_deg,c_over_sigma0")
for k in range(4):
    print("%s,%s,%.5f,%.5f,%.3f,%.4f" % (ds[0]["circle"][k], ds[0]["state"][k], *[np.mean([d[c][k] for d in ds]) for c in ("sigma1_over_sigma0", "sigma3_over_sigma0", "phi_deg", "c_over_sigma0")]))
PY
echo "## Mohr-Coulomb of the mean circles"
$py - <<'PY'
import numpy as np, math
d = np.genfromtxt("mohr_mean.csv", delimiter=",", names=True, dtype=None, encoding=None)
for st, (a, b) in (("peak", (0, 1)), ("large", (2, 3))):
    p = [(d["sigma1_over_sigma0"][k] + d["sigma3_over_sigma0"][k]) / 2 for k in (a, b)]
    r = [(d["sigma1_over_sigma0"][k] - d["sigma3_over_sigma0"][k]) / 2 for k in (a, b)]
    s = (r[0] - r[1]) / (p[0] - p[1]); c = (r[0] - p[0] * s) / math.sqrt(1 - s * s)
    print("%s: phi %.2f deg, C/sigma0 %.3f (fit to the mean circles)" % (st, math.degrees(math.asin(s)), c))
PY
# Figures.
$py "$here/scripts/biaxial_figures.py" curve "$figs/fig3a_400.png" c400_s*_compression.csv
$py "$here/scripts/biaxial_figures.py" curve "$figs/fig3a_400_extension.png" c400_s*_extension.csv
$py "$here/scripts/plot_mohr.py" mohr_mean.csv "$figs/fig4_mohr.png"
[ -f f400_s1_compression.h5 ] && $py "$here/scripts/biaxial_figures.py" rev "$figs/fig3b_400.png" f400_s1_compression.h5
[ -f f400_s1_compression.h5 ] && $py "$here/scripts/biaxial_figures.py" strain "$figs/fig9_400.png" p400_s1.h5 f400_s1_compression.h5
size=(c400_s1_compression.csv); for f in c1600_s1.csv c6400_s1.csv; do [ -f $f ] && size+=($f); done
$py "$here/scripts/biaxial_figures.py" curve "$figs/fig7_size.png" "${size[@]}"
[ -f f1600_s1.h5 ] && $py "$here/scripts/biaxial_figures.py" strain "$figs/fig9_1600.png" p1600_s1.h5 f1600_s1.h5
[ -f f6400_s1.h5 ] && $py "$here/scripts/biaxial_figures.py" strain "$figs/fig9_6400.png" p6400_s1.h5 f6400_s1.h5
rate=(c400_s1_compression.csv); for f in rate400_fast.csv rate400_slow.csv; do [ -f $f ] && rate+=($f); done
$py "$here/scripts/biaxial_figures.py" curve "$figs/rate_400.png" "${rate[@]}"
echo "figures in $figs"
echo "## scaling: preparation and test cost per particle-step (logs of the runs above)"
$py - <<'PY'
import glob, re
print("| N | prep steps | prep s | prep us/(particle step) | test | test steps | test s | test us/(particle step) |")
print("|---|---|---|---|---|---|---|---|")
preps = {}
for f in ["p400_s2.log", "prep1600.log", "p1600_s1.log", "p6400_s1.log"]:
    try: t = open(f).read()
    except OSError: continue
    m = re.search(r"prepare: (\d+) discs", t)
    if not m or "stage 2" not in t: continue
    n = int(m.group(1))
    st = [(int(a), float(b)) for a, b in re.findall(r"stage \d\w* .*?: (\d+) steps, ([\d.]+) s", t)]
    preps[n] = (sum(a for a, _ in st), sum(b for _, b in st))
for f in ["c400_s1_compression.log", "c1600_s1.log", "c6400_s1.log", "scale400.log", "scale1600.log", "scale6400.log"]:
    try: t = open(f).read()
    except OSError: continue
    m = re.search(r"\((\d+) discs\)", t)
    if not m: continue
    n = int(m.group(1))
    m = re.search(r"(\d+) points, (\d+) DEM steps, ([\d.]+) s \(([\d.]+) s per million", t)
    if not m: continue
    ps, pt = preps.get(n, (0, 0))
    print("| %d | %d | %.1f | %.3f | %s | %s | %s | %.3f |" % (n, ps, pt, 1e6 * pt / max(1, ps * n), f, m.group(2), m.group(3), float(m.group(4))))
PY
echo "## rate and damping (seed 1, 400 discs): peak q/sigma0 and its strain, within |eps1| <= 1.5 %"
$py - <<'PY'
import numpy as np, os
for f, what in (("c400_s1_compression.csv", "default I = 1e-5, damping 0.3"), ("rate400_fast.csv", "I = 1e-4 (10x faster)"),
                ("rate400_slow.csv", "I = 1e-6 (10x slower)"), ("damp400_0.1.csv", "damping 0.1"), ("damp400_0.7.csv", "damping 0.7")):
    if not os.path.exists(f): continue
    c = np.genfromtxt(f, delimiter=",", names=True); m = c["eps1"] <= 0.015 + 1e-12
    k = c["q_over_sigma0"][m].argmax()
    print("%-32s q_peak %.3f at eps1 %.2f%%, q(1.5%%) %.3f, max|sxx-1| %.4f" % (what, c["q_over_sigma0"][m][k], 100 * c["eps1"][m][k],
          np.interp(0.015, c["eps1"], c["q_over_sigma0"]), np.abs(c["sigma_xx_over_sigma0"][m] - 1).max()))
PY
damp=(c400_s1_compression.csv); for f in damp400_0.1.csv damp400_0.7.csv; do [ -f $f ] && damp+=($f); done
$py "$here/scripts/biaxial_figures.py" curve "$figs/damping_400.png" "${damp[@]}"
