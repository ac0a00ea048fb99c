#!/usr/bin/env bash
# Runs on the GPU machine (see perf/gpu/stage_carry.sh): one step at a time, each under
# its own timeout and with its whole output kept, so that a hang or a crash names the
# stage it happened in. Stages: runtime libraries, a kernel-free command, one launch,
# a whole increment, the Cuda-vs-host test case, then compute-sanitizer when present.
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib:${LD_LIBRARY_PATH:-}
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
bin=${BIN:-.carry/bin}
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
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
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader
san=$(command -v compute-sanitizer || ls /usr/local/cuda*/bin/compute-sanitizer 2>/dev/null | head -1)
echo "compute-sanitizer: ${san:-none}"
ldd $bin/femxdem | grep -i "not found" || echo "all libraries found"
rev=.carry/rev400_s1.h5
grad=0.0002,0.0001,0,-0.001
stage info 30 $bin/femxdem rev info --rev $rev
stage deform_2000_steps 60 $bin/femxdem rev deform --rev $rev --grad $grad --max-steps 2000 --out "$OUT/d1.h5"
stage deform_full 120 $bin/femxdem rev deform --rev $rev --grad $grad --out "$OUT/d2.h5"
stage test_cuda_vs_host 120 $bin/femxdem_dem_tests -tc="*Cuda and the host*" -s --duration=true
if [ -n "$san" ] && [ -z "${NO_SANITIZER:-}" ]; then
  for tool in memcheck synccheck racecheck; do
    stage "sanitizer_$tool" 120 "$san" --tool $tool --print-limit 20 \
      $bin/femxdem rev deform --rev $rev --grad $grad --max-steps 50 --out "$OUT/s.h5"
  done
fi
