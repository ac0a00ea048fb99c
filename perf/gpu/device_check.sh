#!/usr/bin/env bash
# A Cuda build against the host, and a first timing: rev deform of one 400-disc REV, the
# device DEM test cases (Cuda vs host, replication, tangents, two discs, periodic cell,
# lattice), the coupling tests, then femxdem bench rev (median of 3) for a few batch sizes,
# team sizes and states.
#   BIN_DIR  the Cuda build's programs (femxdem, femxdem_dem_tests, femxdem_coupling_tests;
#            perf/gpu/common.sh)
#   OUT_DIR  gets deform.log, gpu_def.h5, dem_tests.log, coupling_tests.log and
#            bench_BATCH_TEAM_STATE.log per benchmark
# Knobs: REV400 (the 400-disc REV, common.sh), CONFIGS ("batch,team,state" triples, default
# "1,128,isotropic 256,128,isotropic 4096,128,isotropic 4096,64,isotropic 4096,256,isotropic
# 4096,128,sheared"; team: the kernel option cuda_team_size; state: bench rev --state, sheared
# made from REV400 by the benchmark), STEPS (500 per timed run).
# Prints the GPU, each stage's exit status and the lines of its log that matter.
#   bash perf/gpu/device_check.sh build/cuda out/gpu/check
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
gpu_program dem_tests femxdem_dem_tests
gpu_program coupling_tests femxdem_coupling_tests
gpu_input REV400
gpu_line
echo "== rev deform on Cuda: 400 discs, seed 1, dh = (2e-4, 1e-4, 0, -1e-3) =="
timeout 60 "$femxdem" rev deform --rev "$REV400" --grad 0.0002,0.0001,0,-0.001 \
  --out "$OUT/gpu_def.h5" > "$OUT/deform.log" 2>&1
echo "rc=$?"; cat "$OUT/deform.log"
echo "== dem tests on Cuda: Cuda vs host, replication and tangents on the device =="
timeout 180 "$dem_tests" -tc="*Cuda*,*replicat*,*tangent*,*two discs*,*periodic*,*lattice*" \
  -s --duration=true > "$OUT/dem_tests.log" 2>&1
echo "rc=$?"; grep -E "MESSAGE|ERROR|largest|test cases|Status|s: " "$OUT/dem_tests.log" | head -40
echo "== coupling tests on Cuda =="
timeout 120 "$coupling_tests" --duration=true > "$OUT/coupling_tests.log" 2>&1
echo "rc=$?"; grep -E "MESSAGE|ERROR|test cases|Status|s: " "$OUT/coupling_tests.log" | head -30
echo "== bench rev on Cuda (median of 3) =="
for cfg in ${CONFIGS:-1,128,isotropic 256,128,isotropic 4096,128,isotropic 4096,64,isotropic 4096,256,isotropic 4096,128,sheared}; do
  set -- ${cfg//,/ }
  timeout 120 "$femxdem" bench rev --rev "$REV400" --kernel cuda_team_size="$2" \
    --batch "$1" --steps "${STEPS:-500}" --repeats 3 --state "$3" > "$OUT/bench_$1_$2_$3.log" 2>&1
  echo "batch $1 team $2 $3: $(grep -E 'per run|particle_steps|error' "$OUT/bench_$1_$2_$3.log" | tr '\n' ' ')"
done
