#!/usr/bin/env bash
# perf/ benchmark 1: particle-steps per second of batches of prepared 400-disc REVs
# (isotropic state at sigma0, deformed during the timed steps), Serial and OpenMP.
#   perf/bench_rev.sh [femxdem] [out.csv]
# Each row is the median of 5 timed runs after one warm-up (femxdem bench rev).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exe=${1:-build/release/apps/femxdem}
csv=${2:-perf/data/bench_rev_cpu.csv}
rev=out/bench/rev400.h5
mkdir -p out/bench "$(dirname "$csv")"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
[ -f "$rev" ] || "$exe" rev prepare --particles 400 --seed 1 --out "$rev" --threads 1 >/dev/null
echo "backend,threads,batch,particles,steps,particle_steps_per_s,machine" > "$csv"
machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //; s/,/ /g')"
for batch in 1 16 64 256; do
  steps=$(( batch >= 64 ? 400 : 4000 / batch ))
  for cfg in "serial 1" "default 1" "default 2"; do
    set -- $cfg
    rate=$("$exe" bench rev --rev "$rev" --batch "$batch" --steps "$steps" --repeats 5 \
             --backend "$1" --threads "$2" | sed -n 's/^particle_steps_per_s=//p')
    name=$([ "$1" = serial ] && echo Serial || echo OpenMP)
    echo "$name,$2,$batch,400,$steps,$rate,$machine" | tee -a "$csv"
  done
done
