#!/usr/bin/env bash
# fem_resume.sh FEMXDEM TMPDIR [PYTHON]: a FEM x DEM biaxial run killed (SIGKILL, at a
# chosen step: after a checkpoint is published, and while one is being written) leaves
# complete results up to its last checkpoint and nothing that looks finished; --resume goes
# on to the same result as the uninterrupted run, bit for bit: curve.csv byte for byte and,
# with a Python that has h5py, every dataset and attribute of results.h5 exactly. Resumes
# that disagree with the run (options, REV file, finished run, no checkpoint) are refused.
set -u
exe=$1; tmp=$2/fem_resume; py=${3:-}
rm -rf "$tmp"; mkdir -p "$tmp"; cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
# The REV of the former preparation protocol (band 0, tolerance 0): the kill points below
# were chosen on its step-cut history.
"$exe" rev prepare --particles 30 --seed 1 --compaction-band 0 --compaction-tol 0 --out rev.h5 --threads 1 > prep.log 2>&1 || fail "prepare: $(cat prep.log)"
# 4 nominal steps with at most 5 Newton iterations: steps 4-7 are cut once each, so a
# resume must also restore the reduced load increment, not only the converged state.
run=(fem biaxial --mesh 1x2 --rev rev.h5 --tangent frozen --inertial 1e-4 --strain 0.0035
     --steps 4 --max-iterations 5 --threads 2)
"$exe" "${run[@]}" --out full > full.log 2>&1 || fail "uninterrupted run: $(cat full.log)"
grep -q "cuts 1" full.log || fail "the reference run has no step cuts; the test needs some: $(cat full.log)"
[ -d full/checkpoint ] && fail "a finished run keeps its checkpoint"
nrows=$(wc -l < full/curve.csv)

check_killed() { # DIR STEP: killed run, last complete checkpoint is STEP
  local d=$1 k=$2
  for f in results.xdmf curve.csv groups.csv results.h5 newton.csv; do
    [ -e "$d/$f" ] && fail "$d/$f exists after the kill: a killed run must not look finished"
  done
  local last; last=$(ls -d "$d"/checkpoint/step_* | grep -v '\.part$' | sort | tail -1)
  [ "$last" = "$d/checkpoint/$(printf 'step_%05d' "$k")" ] || fail "$d: last checkpoint is $last, expected step $k"
  for f in state.h5 results.h5 results.xdmf curve.csv groups.csv newton.csv; do
    [ -s "$last/$f" ] || fail "$last/$f missing"
  done
  # the checkpoint's curve is the uninterrupted curve up to that step (initial row + k steps)
  head -n $((k + 2)) full/curve.csv | cmp -s - "$last/curve.csv" || fail "$last/curve.csv is not the first $k steps of the full curve"
  # DIR/running/ holds the tables as far as the run got, at least to that checkpoint
  for f in curve.csv groups.csv newton.csv; do
    [ -s "$d/running/$f" ] || fail "$d/running/$f missing: a run in progress shows its tables there"
  done
  head -n $((k + 2)) "$d/running/curve.csv" | cmp -s - "$last/curve.csv" ||
    fail "$d/running/curve.csv does not begin with the checkpoint's curve"
}
resume_and_compare() { # DIR
  "$exe" fem biaxial --resume "$1" --threads 2 > "$1.resume.log" 2>&1 || fail "resume $1: $(cat "$1.resume.log")"
  cmp full/curve.csv "$1/curve.csv" || fail "$1/curve.csv differs from the uninterrupted run"
  cmp full/groups.csv "$1/groups.csv" || fail "$1/groups.csv differs from the uninterrupted run"
  [ -d "$1/checkpoint" ] && fail "$1: checkpoint left after the resumed run finished"
  [ -d "$1/running" ] && fail "$1: running/ left after the run finished"
  [ "$(cut -d, -f1-11,13 full/newton.csv)" = "$(cut -d, -f1-11,13 "$1/newton.csv")" ] || fail "$1/newton.csv: Newton history differs"
  # The progress line's REV time is the step's own: at most the wall time of the resumed
  # process so far, not the REV time the checkpoint had summed (both printed to 0.01 s).
  local line wall revs
  line=$(grep -m1 '^\[axial' "$1.resume.log")
  wall=$(sed -E 's/.* ([0-9.]+)s  \(REVs ([0-9.]+)s.*/\1/' <<<"$line")
  revs=$(sed -E 's/.* ([0-9.]+)s  \(REVs ([0-9.]+)s.*/\2/' <<<"$line")
  awk -v w="$wall" -v r="$revs" 'BEGIN { exit !(r <= w + 0.01) }' || fail "$1.resume.log: the first step after the resume reports REVs ${revs}s in ${wall}s of wall time: $line"
  if [ -n "$py" ]; then
    "$py" - full/results.h5 "$1/results.h5" <<'PY' || fail "$1/results.h5 differs from the uninterrupted run"
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
names = []
a.visit(names.append)
other = []
b.visit(other.append)
assert sorted(names) == sorted(other), "different objects"
for n in names + ["/"]:
    assert dict(a[n].attrs) .keys() == dict(b[n].attrs).keys(), n
    for k in a[n].attrs:
        assert np.array_equal(a[n].attrs[k], b[n].attrs[k]), (n, k)
    if isinstance(a[n], h5py.Dataset):
        assert a[n].dtype == b[n].dtype and np.array_equal(a[n][()], b[n][()]), n
print("results.h5 identical:", len(names), "objects")
PY
  else
    echo "note: results.h5 not compared (no Python with h5py); curve.csv was"
  fi
}

# 1. SIGKILL right after the checkpoint of step 5 (isotropic step + 4 axial, in the cut steps).
"$exe" "${run[@]}" --out k1 --test-kill-after-step 5 > k1.log 2>&1; rc=$?
[ "$rc" -eq 137 ] || fail "expected death by SIGKILL (137), got $rc: $(cat k1.log)"
check_killed k1 5
resume_and_compare k1
# 2. SIGKILL while the checkpoint of step 6 is being written (files there, not yet renamed):
# the incomplete one is ignored, the run goes on from step 5.
"$exe" "${run[@]}" --out k2 --test-kill-after-step 6 --test-kill-during-checkpoint > k2.log 2>&1; rc=$?
[ "$rc" -eq 137 ] || fail "expected death by SIGKILL (137), got $rc"
[ -d k2/checkpoint/step_00006.part ] || fail "the half-written checkpoint should be there under its .part name"
check_killed k2 5
resume_and_compare k2

# 2b. --checkpoint-every 2: checkpoints after steps 2, 4, 6 only; killed after step 6, the run
# resumes from it to the same result (the option changes no result, only what is written).
"$exe" "${run[@]}" --out k5 --checkpoint-every 2 --test-kill-after-step 6 > k5.log 2>&1; rc=$?
[ "$rc" -eq 137 ] || fail "k5: expected death by SIGKILL (137), got $rc: $(cat k5.log)"
check_killed k5 6
for odd in 1 3 5; do
  [ -e "k5/checkpoint/$(printf 'step_%05d' $odd)" ] && fail "k5: a checkpoint after step $odd with --checkpoint-every 2"
done
resume_and_compare k5
out=$("$exe" "${run[@]}" --out k7 --frozen-tol 0 2>&1) && fail "--frozen-tol 0 accepted"
grep -q -- "--frozen-tol 0: the relative residual of the frozen tangent's CG" <<<"$out" || fail "message: $out"
out=$("$exe" "${run[@]}" --out k6 --checkpoint-every 0 2>&1) && fail "--checkpoint-every 0 accepted"
grep -q -- "--checkpoint-every 0: a number of steps, at least 1" <<<"$out" || fail "message: $out"

# 3. Refusals, before any work.
"$exe" "${run[@]}" --out k3 --test-kill-after-step 2 > k3.log 2>&1
out=$("$exe" fem biaxial --resume k3 --strain 0.01 2>&1) && fail "resume with another --strain accepted"
grep -q -- "--strain 0.01 (the run has 0.0035" <<<"$out" || fail "message: $out"
out=$("$exe" "${run[@]}" --out k3 2>&1) && fail "a new run over an unfinished one accepted"
grep -q -- "checkpoint of an unfinished run.*--resume k3" <<<"$out" || fail "message: $out"
# Newton's own controls may change on resume (the way on from a step stuck at the REVs'
# noise floor): the run goes on from its checkpoint with them, to the end.
cp -r k3 k4
"$exe" fem biaxial --resume k4 --newton-tol 5e-3 --max-iterations 8 --frozen-tol 1e-6 --threads 2 > k4.log 2>&1 || fail "resume with a new --newton-tol and --frozen-tol: $(cat k4.log)"
[ -f k4/curve.csv ] || fail "k4: no curve after the resume with a new --newton-tol"
"$exe" rev prepare --particles 30 --seed 2 --out rev.h5 --threads 1 > prep2.log 2>&1 || fail "prepare 2"
out=$("$exe" fem biaxial --resume k3 2>&1) && fail "resume with a changed REV file accepted"
grep -q "REV file rev.h5 no longer holds the REV the run started with" <<<"$out" || fail "message: $out"
out=$("$exe" fem biaxial --resume full 2>&1) && fail "resume of a finished run accepted"
grep -q "has finished" <<<"$out" || fail "message: $out"
mkdir -p empty
out=$("$exe" fem biaxial --resume empty 2>&1) && fail "resume without checkpoint accepted"
grep -q "no checkpoint in empty/checkpoint" <<<"$out" || fail "message: $out"
echo "ok: killed after step 5, during step 6's checkpoint and after step 6 with --checkpoint-every 2, all resumed to the uninterrupted result ($nrows curve rows)"
