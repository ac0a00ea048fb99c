#!/usr/bin/env bash
# Runs on the GPU machine, from the repository root, with the Cuda build carried in
# build/cuda and its runtime libraries plus a prepared REV in .carry/ (see
# perf/gpu/stage_carry.sh). Checks the Cuda backend against the host and times it.
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib:${LD_LIBRARY_PATH:-}
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
B=${B:-build/cuda}
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader
echo "== dem test suite on the Cuda build (host backend: Serial) =="
timeout 200 ${TESTS:-$B/tests/dem/femxdem_dem_tests} 2>&1 | tee "$OUT/dem_tests.log" | grep -E "MESSAGE|ERROR|test cases|Status|largest"
echo "== rev deform on Cuda: 400 discs, seed 1, dh = (2e-4, 1e-4, 0, -1e-3) =="
timeout 60 ${EXE:-$B/apps/femxdem} rev deform --rev .carry/rev400_s1.h5 --grad 0.0002,0.0001,0,-0.001 --out "$OUT/gpu_def.h5" 2>&1 | tee "$OUT/deform.log" | grep -E "increment|stress|contacts"
echo "== bench rev on Cuda (median of 3; team size 128 unless noted) =="
for b in ${BATCHES:-1 64 256 1024 4096}; do
  timeout 100 ${EXE:-$B/apps/femxdem} bench rev --rev .carry/rev400_s1.h5 --batch "$b" --steps "${STEPS:-1000}" --repeats 3 2>&1 | tee -a "$OUT/bench.log" | grep -E "particle_steps" | tr '\n' ' '; echo " batch $b"
done
for ts in 64 256; do
  FEMXDEM_CUDA_TEAM_SIZE=$ts timeout 100 ${EXE:-$B/apps/femxdem} bench rev --rev .carry/rev400_s1.h5 --batch 4096 --steps "${STEPS:-1000}" --repeats 3 2>&1 | tee -a "$OUT/bench.log" | grep -E "particle_steps" | tr '\n' ' '; echo " batch 4096 team $ts"
done
