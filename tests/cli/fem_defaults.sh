#!/usr/bin/env bash
# fem_defaults.sh FEMXDEM TMPDIR: a coupled run with no option but the mesh, the REV, the
# strain and the output passes its peak: the default tangent (frozen, one per step), REVs that go on from
# the last iterate, I = 1e-4 and the noise-floor acceptance carry a 100-disc REV past the
# peak it has near eps1 = 0.8 % on a 1x2 mesh, and the run ends with its cost line. A
# negative strain is an extension test: the top goes up and sigma1 falls below sigma0.
set -u
exe=$1; tmp=$2/fem_defaults
rm -rf "$tmp"; mkdir -p "$tmp"; cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
"$exe" rev prepare --particles 100 --seed 3 --out rev.h5 --threads 1 > prep.log 2>&1 || fail "prepare: $(cat prep.log)"
"$exe" fem biaxial --mesh 1x2 --rev rev.h5 --strain 0.012 --out run > run.log 2>&1 || fail "run: $(tail -5 run.log)"
grep -q "tangent frozen (one per step)," run.log || fail "not the frozen tangent once per step: $(head -1 run.log)"
grep -q "inertial number 1.0e-04" run.log || fail "not I = 1e-4: $(head -1 run.log)"
grep -Eq "^cost: .* up to the peak .* after it" run.log || fail "no cost line past a peak: $(tail -3 run.log)"
head -1 run/newton.csv | grep -q ",noise,accepted_at_noise,floor,accepted_at_floor$" || fail "newton.csv has no noise columns"
# The peak lies inside the run and the curve ends below it.
/usr/bin/python3 - run/curve.csv <<'PY' || fail "no peak passed: $(tail -3 run/curve.csv)"
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["stage"] == "1"]
q = [float(r["q_over_sigma0"]) for r in rows]
eps = [float(r["eps1"]) for r in rows]
k = max(range(len(q)), key=q.__getitem__)
assert abs(eps[-1] - 0.012) < 1e-9, eps[-1]
assert k < len(q) - 1 and q[-1] < q[k], (k, q[k], q[-1])
print("peak", q[k], "at", eps[k], "end", q[-1])
PY
"$exe" fem biaxial --mesh 1x2 --rev rev.h5 --strain -0.003 --steps 6 --out ext > ext.log 2>&1 || fail "extension: $(tail -5 ext.log)"
/usr/bin/python3 - ext/curve.csv <<'PY' || fail "not an extension test: $(tail -3 ext/curve.csv)"
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["stage"] == "1"]
q = [float(r["q_over_sigma0"]) for r in rows]
eps = [float(r["eps1"]) for r in rows]
assert abs(eps[-1] + 0.003) < 1e-9, eps[-1]
assert all(b < a for a, b in zip(eps, eps[1:])), eps  # the top goes up step by step
# The REV's axial stress falls from sigma0 towards zero (measured: q/sigma0 -0.94 by 0.12 %).
assert max(q) < 0 and q[-1] < -0.5, q
print("extension: q/sigma0", q[-1], "at", eps[-1])
PY
# A checkpoint written before --tangent-update was recorded resumes as those runs ran, with
# a tangent every iteration; the new ones record the default they ran with.
("$exe" fem biaxial --mesh 1x2 --rev rev.h5 --strain 0.002 --steps 3 --threads 1 --out old \
  --test-kill-after-step 2 > old.log 2>&1; true) 2> /dev/null # the kill is the test's own
[ -d old/checkpoint/step_00002 ] || fail "no checkpoint after step 2: $(tail -3 old.log)"
if /usr/bin/python3 -c "import h5py" 2> /dev/null; then
  /usr/bin/python3 - old/checkpoint/step_00002/state.h5 <<'PY' || fail "the setting is not recorded as attempt"
import h5py, sys
with h5py.File(sys.argv[1], "r+") as f:
    assert f["/options"].attrs["tangent-update"] == b"attempt", f["/options"].attrs["tangent-update"]
    del f["/options"].attrs["tangent-update"]
PY
  "$exe" fem biaxial --resume old --threads 1 > resumed.log 2>&1 || fail "resume: $(tail -3 resumed.log)"
  head -1 resumed.log | grep -q "tangent frozen, " || fail "resumed with one tangent per step: $(head -1 resumed.log)"
else
  echo "note: no h5py: the resume of a checkpoint without the setting was not checked"
fi
echo "ok"
