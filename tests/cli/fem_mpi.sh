#!/usr/bin/env bash
# fem_mpi.sh FEMXDEM MPIRUN TMPDIR PYTHON equal|kill: `fem biaxial` (and `fem solve`) over MPI
# ranks (issue 8);
# "equal" runs parts 1 and 3, "kill" part 2 (two CTest tests, each well under a minute).
#  1. 2 ranks give the 1-rank result bit for bit: curve.csv byte for byte, the Newton
#     history, every dataset and attribute of results.h5, the --save-revs files written by
#     the rank that owns each point; also with --rev-seeds (each rank prepares its own), and
#     for a fem solve with REVs in one region and an elastic law in another, and with REVs
#     of two sets of contact parameters in two regions.
#  2. A rank killed (SIGKILL) right after a checkpoint, and one killed while a checkpoint
#     is being written, stop the whole job (no hang: every wait here has a time limit) and
#     leave a complete checkpoint; --resume with 2 ranks continues to the uninterrupted
#     result. A resume with another number of ranks is refused, naming both.
#  3. Bad input: more ranks than Gauss points, an analytic material or another command
#     under mpirun: one clear message, from rank 0 only.
set -u
exe=$1; mpirun=$2; part=$5; tmp=$3/fem_mpi_$part; py=$4
rm -rf "$tmp"; mkdir -p "$tmp"; cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
# 2 ranks on the 2-core CI machine: one OpenMP thread each, no core binding.
mpi() { local np=$1; shift; timeout 120 "$mpirun" --oversubscribe --allow-run-as-root --bind-to none -np "$np" "$exe" "$@"; }
same_h5() { # A B: every object, dataset and attribute equal
  "$py" - "$1" "$2" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
names, other = [], []
a.visit(names.append); b.visit(other.append)
assert sorted(names) == sorted(other), "different objects"
for n in names + ["/"]:
    assert dict(a[n].attrs).keys() == dict(b[n].attrs).keys(), n
    for k in a[n].attrs:
        assert np.array_equal(a[n].attrs[k], b[n].attrs[k]), (n, k)
    if isinstance(a[n], h5py.Dataset):
        # NaN where a field has no value (the REVs' fields at the points of an analytic law)
        nan = a[n].dtype.kind == "f"
        assert a[n].dtype == b[n].dtype and np.array_equal(a[n][()], b[n][()], equal_nan=nan), n
PY
}
same_run() { # REF DIR: the same results
  cmp "$1/curve.csv" "$2/curve.csv" || fail "$2/curve.csv differs from $1/curve.csv"
  # columns 1-11: the Newton history and REV counts (12 is wall time, 13 the failure text,
  # which names the rank of a failing REV)
  [ "$(cut -d, -f1-11 "$1/newton.csv")" = "$(cut -d, -f1-11 "$2/newton.csv")" ] || fail "$2/newton.csv: Newton history differs"
  same_h5 "$1/results.h5" "$2/results.h5" || fail "$2/results.h5 differs from $1/results.h5"
}
"$exe" rev prepare --particles 30 --seed 1 --compaction-band 0 --compaction-tol 0 --out rev.h5 --threads 1 > prep.log 2>&1 || fail "prepare: $(cat prep.log)"
# fem_resume.sh's run: steps 4-7 are cut once each (the reduced increment must survive a
# resume too); Gauss points 0 (rank 0) and 7 (rank 1) save their REVs.
run=(fem biaxial --mesh 1x2 --rev rev.h5 --tangent frozen --inertial 1e-4 --strain 0.0035
     --steps 4 --max-iterations 5 --threads 1 --save-revs 0,7)
"$exe" "${run[@]}" --out one > one.log 2>&1 || fail "1-rank run: $(cat one.log)"
grep -q "cuts 1" one.log || fail "the reference run has no step cuts; the test needs some"

if [ "$part" = equal ]; then
# 1. 2 ranks = 1 rank
mpi 2 "${run[@]}" --out two > two.log 2>&1 || fail "2-rank run: $(cat two.log)"
grep -q "MPI: 2 ranks, one RevBatch each: rank 0 points 0-3 rank 1 points 4-7" two.log || fail "no placement line: $(cat two.log)"
[ "$(grep -c '^\[axial' two.log)" = "$(grep -c '^\[axial' one.log)" ] || fail "2-rank run printed its progress more than once: $(cat two.log)"
same_run one two
for g in 0 7; do same_h5 "one/rev_gp$g.h5" "two/rev_gp$g.h5" || fail "rev_gp$g.h5 differs"; done
seeds=(fem biaxial --mesh 1x2 --rev rev.h5 --rev-seeds 3,4,5,6,7,8,9,10 --tangent frozen
       --inertial 1e-4 --strain 0.001 --steps 2 --threads 1)
"$exe" "${seeds[@]}" --out seeds1 > seeds1.log 2>&1 || fail "1-rank --rev-seeds: $(cat seeds1.log)"
mpi 2 "${seeds[@]}" --out seeds2 > seeds2.log 2>&1 || fail "2-rank --rev-seeds: $(cat seeds2.log)"
grep -q "prepared 4 REVs of 30 discs (seeds 3 4 5 6)" seeds2.log || fail "rank 0 should prepare the seeds of its 4 points: $(cat seeds2.log)"
same_run seeds1 seeds2
# fem solve with a material per region: the sand's REVs over the ranks, the rock's elastic
# law on both (examples/footing_on_rock.toml, coarse).
ex=$(cd "$(dirname "$0")/../../examples" && pwd)
sed -e "s#\"rev100_s1.h5\"#\"$ex/rev100_s1.h5\"#" -e "s#\"footing_on_rock.msh\"#\"$ex/footing_on_rock.msh\"#" \
  -e 's/steps = 20/steps = 1/' -e 's/uy = -0.04/uy = -0.001/' "$ex/footing_on_rock.toml" > rock.toml
"$exe" fem solve rock.toml --out rock1 --threads 1 --save-revs 60,130 > rock1.log 2>&1 || fail "1-rank fem solve: $(cat rock1.log)"
mpi 2 fem solve rock.toml --out rock2 --threads 1 --save-revs 60,130 > rock2.log 2>&1 || fail "2-rank fem solve: $(cat rock2.log)"
grep -q "MPI: 2 ranks, one RevBatch each: rank 0 points 0-41 rank 1 points 42-83" rock2.log ||
  fail "fem solve: not the sand's 84 REVs over 2 ranks: $(grep MPI rock2.log)"
cmp rock1/groups.csv rock2/groups.csv || fail "fem solve: groups.csv of 1 and 2 ranks differ"
same_run rock1 rock2
for g in 60 130; do same_h5 "rock1/rev_gp$g.h5" "rock2/rev_gp$g.h5" || fail "fem solve: rev_gp$g.h5 differs"; done
# REVs of two sets of contact parameters, one batch each, each spread over the ranks: the
# rock given REVs of another friction (40 discs, mu = 0.3) beside the sand's.
"$exe" rev prepare --particles 40 --seed 1 --mu 0.3 --threads 1 --out mu03.h5 > mu03.log 2>&1 ||
  fail "rev prepare --mu 0.3: $(cat mu03.log)"
sed -e 's#^law = "elastic"#rev = "mu03.h5"#' -e '/^E = /d' -e '/^nu = /d' rock.toml > sets.toml
"$exe" fem solve sets.toml --out sets1 --threads 1 --save-revs 0,60 > sets1.log 2>&1 || fail "1-rank two REV sets: $(cat sets1.log)"
mpi 2 fem solve sets.toml --out sets2 --threads 1 --save-revs 0,60 > sets2.log 2>&1 || fail "2-rank two REV sets: $(cat sets2.log)"
grep -q "MPI: 2 ranks, one RevBatch each per set of REVs: sand: rank 0 points 0-41 rank 1 points 42-83; rock: rank 0 points 0-27 rank 1 points 28-55" sets2.log ||
  fail "two REV sets: not the sand's 84 and the rock's 56 REVs over 2 ranks: $(grep MPI sets2.log)"
same_run sets1 sets2
for g in 0 60; do same_h5 "sets1/rev_gp$g.h5" "sets2/rev_gp$g.h5" || fail "two REV sets: rev_gp$g.h5 differs"; done
fi

if [ "$part" = kill ]; then
# 2. A rank dies. OpenMPI's mpirun ends the job when a rank dies without MPI_Finalize.
check_stopped() { # DIR RC STEP: the job stopped, not hung; last complete checkpoint is STEP
  [ "$2" -ne 124 ] || fail "$1: the job hung after a rank died (killed by timeout)"
  [ "$2" -ne 0 ] || fail "$1: the job reported success after a rank died"
  grep -q "exited on signal 9" "$1.log" || fail "$1: no message about the dead rank: $(cat "$1.log")"
  [ -e "$1/curve.csv" ] && fail "$1/curve.csv exists: a stopped run must not look finished"
  local last; last=$(ls -d "$1"/checkpoint/step_* | grep -v '\.part$' | sort | tail -1)
  [ "$last" = "$1/checkpoint/$(printf 'step_%05d' "$3")" ] || fail "$1: last checkpoint is $last, expected step $3"
  for f in state.h5 rank0.h5 rank1.h5 curve.csv; do [ -s "$last/$f" ] || fail "$last/$f missing"; done
}
mpi 2 "${run[@]}" --out k1 --test-kill-after-step 5 --test-kill-rank 1 > k1.log 2>&1; rc=$?
check_stopped k1 $rc 5
# mpirun stops the other ranks with SIGTERM first: rank 0 says how to go on.
grep -q "stopped by a signal.*the run goes on from k1/checkpoint/step_00005 with: mpirun -np 2 femxdem fem biaxial --resume k1" k1.log || fail "rank 0 did not say how to resume: $(cat k1.log)"
mpi 2 "${run[@]}" --out k2 --test-kill-after-step 6 --test-kill-rank 1 --test-kill-during-checkpoint > k2.log 2>&1; rc=$?
check_stopped k2 $rc 5
[ -d k2/checkpoint/step_00006.part ] || fail "rank 1 died while writing step 6: its .part directory should be there"
# Another number of ranks is refused (without mpirun: 1 rank).
out=$("$exe" fem biaxial --resume k1 --threads 1 2>&1) && fail "resume of a 2-rank run on 1 rank accepted"
grep -q "started on 2 MPI rank(s), this one has 1.*mpirun -np 2" <<<"$out" || fail "message: $out"
out=$(mpi 3 fem biaxial --resume k1 --threads 1 2>&1) && fail "resume of a 2-rank run on 3 ranks accepted"
grep -q "started on 2 MPI rank(s), this one has 3" <<<"$out" || fail "message: $out"
[ "$(grep -c "error" <<<"$out")" = 1 ] || fail "the refusal should be printed once, by rank 0: $out"
for d in k1 k2; do
  mpi 2 fem biaxial --resume $d --threads 1 > $d.resume.log 2>&1 || fail "resume $d: $(cat $d.resume.log)"
  same_run one $d
  [ -d $d/checkpoint ] && fail "$d: checkpoint left after the resumed run finished"
done

# A rank killed from outside at whatever it is doing (here: once the checkpoint of step 3
# exists, while the REVs of later steps are being computed or checkpointed). I = 1e-5 makes
# the run last seconds after that checkpoint (at 1e-4 it ended in 0.3 s, before the kill).
long=(fem biaxial --mesh 1x2 --rev rev.h5 --tangent frozen --inertial 1e-5 --strain 0.004
      --steps 8 --threads 1)
"$exe" "${long[@]}" --out long1 > long1.log 2>&1 || fail "1-rank long run: $(cat long1.log)"
"$mpirun" --oversubscribe --allow-run-as-root --bind-to none -np 2 "$exe" "${long[@]}" --out k3 > k3.log 2>&1 &
mpid=$!
for _ in $(seq 600); do [ -d k3/checkpoint/step_00003 ] && break; sleep 0.05; done
victim=""
for p in $(pgrep -P $mpid); do
  tr '\0' '\n' < /proc/$p/environ 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 && victim=$p
done
[ -n "$victim" ] || fail "rank 1 not found among the children of mpirun ($mpid): $(cat k3.log)"
kill -9 "$victim"
for _ in $(seq 600); do kill -0 $mpid 2>/dev/null || break; sleep 0.1; done
kill -0 $mpid 2>/dev/null && { kill -9 $mpid; fail "the job hung after rank 1 was killed"; }
wait $mpid; rc=$?
[ "$rc" -ne 0 ] || fail "the job reported success after rank 1 was killed"
grep -q "exited on signal 9" k3.log || fail "no message about the dead rank: $(cat k3.log)"
[ -e k3/curve.csv ] && fail "k3/curve.csv exists: a stopped run must not look finished"
mpi 2 fem biaxial --resume k3 --threads 1 > k3.resume.log 2>&1 || fail "resume k3: $(cat k3.resume.log)"
same_run long1 k3
echo "ok: a killed rank stops the job (after a checkpoint, while writing one, from outside mid-run), resumed on 2 ranks to the uninterrupted result; another rank count refused"
exit 0
fi

[ "$part" = equal ] || fail "part must be equal or kill, not '$part'"
# 3. Bad input.
out=$(mpi 9 "${run[@]}" --out nine 2>&1) && fail "9 ranks for 8 Gauss points accepted"
grep -q "mpirun -np 9 with structured 1x2: 9 MPI ranks for 8 Gauss points.*at most 8 ranks" <<<"$out" || fail "message: $out"
[ "$(grep -c "error" <<<"$out")" = 1 ] || fail "the refusal should be printed once: $out"
out=$(mpi 2 fem biaxial --mesh 1x2 --out ana 2>&1) && fail "an analytic material on 2 ranks accepted"
grep -q "only the REVs of --rev are spread over ranks" <<<"$out" || fail "message: $out"
out=$(mpi 2 rev info --rev rev.h5 2>&1) && fail "rev info on 2 ranks accepted"
grep -q "only \`fem biaxial\` and \`fem solve\` run over several ranks" <<<"$out" || fail "message: $out"
echo "ok: 2 ranks = 1 rank (curve.csv, newton.csv, results.h5, saved REVs, --rev-seeds); bad input refused once"
