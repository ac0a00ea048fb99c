#!/usr/bin/env bash
# Where a Cuda build hangs or crashes on a GPU machine: one stage at a time, each under its
# own timeout and with its whole output kept, so that a hang or a crash names its stage:
# the runtime libraries (ldd), a kernel-free command (rev info), a short increment (rev
# deform at I = 1e-3, at most 2000 steps), a whole increment (rev deform at the default
# I = 1e-5), the Cuda-vs-host test case, then, where compute-sanitizer is installed, its
# memcheck, synccheck and racecheck on 50 steps of a tenth of the increment at I = 1e-3
# (the REV is not at equilibrium by then, so femxdem exits 1 there: the sanitizer's summary
# is the result).
#   BIN_DIR  the Cuda build's programs (femxdem, femxdem_dem_tests; perf/gpu/common.sh)
#   OUT_DIR  gets STAGE.log per stage (its whole output) and the REV files the stages write
# Knobs: REV400 (the 400-disc REV, common.sh), TAIL (15: lines of each log printed),
# NO_SANITIZER=1 (skip compute-sanitizer).
# Prints the GPU, then per stage its exit status, time and the tail of its log.
#   bash perf/gpu/device_diag.sh build/cuda out/gpu/diag
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
gpu_program dem_tests femxdem_dem_tests
gpu_input REV400
stage() { # stage NAME TIMEOUT CMD...: runs CMD, keeps its output, prints its tail and time
  local name=$1 limit=$2
  shift 2
  echo "== $name (limit ${limit}s)"
  local t0=$(date +%s%N)
  timeout "$limit" stdbuf -oL -eL "$@" > "$OUT/$name.log" 2>&1
  local rc=$?
  echo "-- rc=$rc after $(( ($(date +%s%N) - t0) / 1000000 )) ms"
  tail -n "${TAIL:-15}" "$OUT/$name.log"
}
gpu_line
san=$(gpu_tool compute-sanitizer)
echo "compute-sanitizer: ${san:-none}"
ldd "$femxdem" | grep -i "not found" || echo "all libraries found"
grad=0.0002,0.0001,0,-0.001 # as device_check.sh
stage info 30 "$femxdem" rev info --rev "$REV400"
stage deform_2000_steps 60 "$femxdem" rev deform --rev "$REV400" --grad $grad --inertial 1e-3 \
  --max-steps 2000 --out "$OUT/d1.h5"
stage deform_full 120 "$femxdem" rev deform --rev "$REV400" --grad $grad --out "$OUT/d2.h5"
stage test_cuda_vs_host 120 "$dem_tests" -tc="*Cuda and the host*" -s --duration=true
if [ -n "$san" ] && [ -z "${NO_SANITIZER:-}" ]; then
  for tool in memcheck synccheck racecheck; do
    stage "sanitizer_$tool" 120 "$san" --tool $tool --print-limit 20 \
      "$femxdem" rev deform --rev "$REV400" --grad 0.00002,0.00001,0,-0.0001 --inertial 1e-3 \
      --max-steps 50 --out "$OUT/s_$tool.h5"
  done
fi
