#!/usr/bin/env bash
# Macro linear solve against REV time per Newton iteration as the mesh grows (issue 8).
#   perf/solver_scaling.sh [REV.h5]     (default: a 400-disc REV, prepared if missing)
# 1. perf/solver_scaling (the FEM alone, neo-Hookean material): medians per Newton
#    iteration of assembly, factorisation and substitution for Eigen SparseLU and UMFPACK
#    on meshes 4x8 ... 100x200 -> perf/data/solver_scaling.csv.
# 2. The REV time per Newton iteration, measured: a coupled run on 2x4 elements (32 REVs)
#    with the frozen tangent, one OpenMP thread, -> seconds per REV per evaluation and
#    REV-steps per REV per evaluation -> perf/data/rev_iteration.csv.
# Single-threaded throughout (the solvers are sequential; the REV time is per core).
# About 4 minutes on the 2-core development machine.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
b=build/release
[ -x $b/perf/solver_scaling ] || bash scripts/build.sh release
machine="$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc --all) cores, $(date -u +%Y-%m-%d)"
echo "machine: $machine"
mkdir -p perf/data out/perf
csv=perf/data/solver_scaling.csv
{ echo "# $machine; perf/solver_scaling.sh"; $b/perf/solver_scaling 4x8,8x16,16x32,25x50,50x100,100x200 eigen-lu,umfpack 2; } | tee $csv
rev=${1:-out/prep/rev400_s1.h5}
[ -f "$rev" ] || { mkdir -p "$(dirname "$rev")"; $b/apps/femxdem rev prepare --particles 400 --seed 1 --out "$rev" --threads 1; }
log=out/perf/rev_iteration.log
$b/apps/femxdem fem biaxial --mesh 2x4 --rev "$rev" --tangent frozen --strain 0.002 --steps 2 \
  --threads 1 --out out/perf/rev_iteration --overwrite | tee $log
# "DEM work: R REV-steps in N evaluations (S s, T Gauss-point tangents included)"
read -r steps evals secs < <(sed -n 's/^DEM work: \([0-9]*\) REV-steps in \([0-9]*\) evaluations (\([0-9.]*\) s,.*/\1 \2 \3/p' $log)
particles=$($b/apps/femxdem rev info --rev "$rev" | awk '$1 == "particles" { print $2 }')
{ echo "# $machine; perf/solver_scaling.sh; 2x4 mesh, 32 REVs, frozen tangent, 1 thread"
  echo "rev,particles,revs,evaluations,rev_steps,seconds,s_per_rev_per_evaluation,rev_steps_per_rev_per_evaluation"
  awk -v r="$rev" -v p="$particles" -v n=32 -v e="$evals" -v st="$steps" -v s="$secs" \
    'BEGIN { printf "%s,%s,%d,%d,%d,%s,%.4g,%.4g\n", r, p, n, e, st, s, s / (n * e), st / (n * e) }'
} | tee perf/data/rev_iteration.csv
