#!/usr/bin/env bash
# Pure-DEM biaxial validation runs of docs/validation.md ("Pure-DEM biaxial tests"), one at a
# time (shared cores). Usage: perf/biaxial_validation.sh FEMXDEM OUTDIR [stage...]
# Stages (default: seeds size rate damping scaling; also prepcheck): seeds (400 discs, seeds 1-5, compression + extension to 6%), rate (seed 1 at 10x
# slower and 10x faster), size (1600 to 5%, 6400 discs to 5%). Each run's log has its
# time per particle-step; damping: 0.1 and 0.7 against the default 0.3; scaling: short tests at 400, 1600, 6400 back to back.
set -euo pipefail
exe=$(realpath "$1"); out=$2; shift 2
mkdir -p "$out"; cd "$out"
export OMP_PROC_BIND=false
run() { echo "+ $*" >&2; /usr/bin/time -f "wall %e s" "$exe" "$@" --threads 1; }
# REVs of the default preparation (`rev prepare`, which relaxes until every touching
# contact is cohesive; docs/validation.md, "Pure-DEM biaxial tests", says which tables an
# older preparation made and how to rebuild it from git). PREP_FLAGS adds options.
prep() { [ -f "$2" ] || run rev prepare --particles "$1" --seed "$3" ${PREP_FLAGS:-} --out "$2" > "${2%.h5}.log" 2>&1; }
for stage in ${@:-seeds size rate damping scaling}; do
case $stage in
seeds)
  for s in 1 2 3 4 5; do
    prep 400 p400_s$s.h5 $s
    for m in compression extension; do
      [ -f c400_s${s}_$m.csv ] || run dem biaxial --rev p400_s$s.h5 --mode $m --strain 0.06 \
        --csv c400_s${s}_$m.csv --out f400_s${s}_$m.h5 > c400_s${s}_$m.log 2>&1
    done
  done ;;
rate)
  run dem biaxial --rev p400_s1.h5 --mode compression --strain 0.06 --inertial 1e-4 \
    --csv rate400_fast.csv --out rate400_fast.h5 > rate400_fast.log 2>&1
  run dem biaxial --rev p400_s1.h5 --mode compression --strain 0.015 --inertial 1e-6 \
    --point-every 2e-4 --csv rate400_slow.csv --out rate400_slow.h5 > rate400_slow.log 2>&1 ;;
size)
  prep 1600 p1600_s1.h5 1
  [ -f c1600_s1.csv ] || run dem biaxial --rev p1600_s1.h5 --mode compression --strain 0.05 \
    --csv c1600_s1.csv --out f1600_s1.h5 > c1600_s1.log 2>&1
  prep 6400 p6400_s1.h5 1
  [ -f c6400_s1.csv ] || run dem biaxial --rev p6400_s1.h5 --mode compression --strain 0.05 \
    --point-every 2e-4 --csv c6400_s1.csv --out f6400_s1.h5 > c6400_s1.log 2>&1 ;;
damping)
  # Effect of the Cundall local damping (default 0.3) on the curve up to past the peak.
  for d in 0.1 0.7; do
    run dem biaxial --rev p400_s1.h5 --mode compression --strain 0.015 --damping $d \
      --csv damp400_$d.csv --out damp400_$d.h5 > damp400_$d.log 2>&1
  done ;;
prepcheck)
  # The present default preparation against the old one (stage seeds): 400 discs, seeds 1-5,
  # compression to 1.5 % (past the peak); the peaks are printed in each log.
  for s in 1 2 3 4 5; do
    [ -f pn400_s$s.h5 ] || run rev prepare --particles 400 --seed $s --out pn400_s$s.h5 > pn400_s$s.log 2>&1
    [ -f cn400_s$s.csv ] || run dem biaxial --rev pn400_s$s.h5 --mode compression --strain 0.015 \
      --csv cn400_s$s.csv --out fn400_s$s.h5 > cn400_s$s.log 2>&1
  done ;;
scaling)
  # Cost per particle-step of the test against N, the three sizes back to back (same load).
  for n in 400 1600 6400; do
    run dem biaxial --rev p${n}_s1.h5 --mode compression --strain 0.002 --point-every 2e-4 \
      --csv scale$n.csv --out scale$n.h5 > scale$n.log 2>&1
  done ;;
esac
done
