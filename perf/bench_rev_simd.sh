#!/usr/bin/env bash
# perf/ benchmark 1 on the CPU, sheared state (issue 7): particle-steps per second of
# batches of the 400-disc REV after a biaxial compression to 2 % (bench rev --state
# sheared), for the scalar loop (FEMXDEM_HOST_SIMD=0), the SIMD host pass (fp64) on 1 and
# 2 threads, and fp32 contacts (scalar host loop). Each row is the median of 3 timed runs
# after a warm-up; the configurations alternate within a batch size.
#   perf/bench_rev_simd.sh [femxdem] [out.csv]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exe=${1:-build/release/apps/femxdem}
csv=${2:-perf/data/bench_rev_cpu_sheared.csv}
rev=out/bench/rev400.h5
mkdir -p out/bench "$(dirname "$csv")"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
[ -f "$rev" ] || "$exe" rev prepare --particles 400 --seed 1 --out "$rev" --threads 1 >/dev/null
sheared=out/bench/sheared400.h5
[ -f "$sheared" ] || "$exe" dem biaxial --rev "$rev" --strain 0.02 --inertial 1e-4 \
  --csv out/bench/sheared400.csv --out "$sheared" --threads 1 >/dev/null
echo "backend,threads,batch,particles,steps,state,precision,path,particle_steps_per_s,machine" > "$csv"
machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //; s/,/ /g')"
for batch in ${BATCHES:-1 8 64}; do
  steps=$(( batch >= 64 ? 1000 : 2000 ))
  for cfg in "1 fp64 1 simd" "1 fp64 0 scalar" "2 fp64 1 simd" "1 fp32 1 scalar" "2 fp32 1 scalar"; do
    set -- $cfg
    rate=$(OMP_NUM_THREADS=$1 FEMXDEM_HOST_SIMD=$3 "$exe" bench rev --rev "$sheared" \
             --batch "$batch" --steps "$steps" --repeats 3 --threads "$1" --precision "$2" |
           sed -n 's/^particle_steps_per_s=//p')
    echo "OpenMP,$1,$batch,400,$steps,sheared,$2,$4,$rate,$machine" | tee -a "$csv"
  done
done
