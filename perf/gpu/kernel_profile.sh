#!/usr/bin/env bash
# A new Cuda build checked, timed against baseline binaries and kernel variants in the same
# run, and its DEM kernel profiled with Nsight Compute where the machine has it (issue 7):
#   1. CHECK=1 (default): the Cuda DEM test cases (Cuda vs host, pair loop, tangents,
#      replication, fp32) and the coupling tests;
#   2. BATCH (4096) sheared 400-disc REVs, 500 steps, median of 3, ROUNDS (2) rounds, each
#      alternating, in each precision of PRECISIONS (default "fp64 fp32"): the new binary
#      (BIN_DIR's femxdem), the new binary under each kernel-option set of VARIANTS (a space
#      between variants, a comma between the options of one, as --kernel takes them:
#      "warp_sums=0 fixed_forces=0,warp_sums=1"; "pair_loop=0 pair_loop=1" is the disc loop
#      against the pair loop, "cuda_team_size=64,cuda_min_blocks=6" another team size), and
#      every baseline: the femxdem binaries of BASELINES ("PATH ..."), labelled by their file
#      name less femxdem_, and the femxdem_NAME binaries beside BIN_DIR's femxdem (what
#      pack.sh packs from BASELINES);
#   3. SCAN_BLOCKS (default "3 5"; "" for none): the new binary under other launch bounds
#      (the kernel option cuda_min_blocks), fp64;
#   4. NCU=1 (default): ncu on one launch of 200 steps of the new binary: speed of light,
#      occupancy, warp states, launch statistics, memory workload, instruction mix and the
#      per-instruction stall samples (the build compiles the kernels with -lineinfo);
#      NCU_KERNEL ("fixed_forces=0,...") sets the profiled run's kernel options.
#   BIN_DIR  the Cuda build's programs (femxdem, femxdem_dem_tests, femxdem_coupling_tests;
#            perf/gpu/common.sh)
#   OUT_DIR  gets dem.log, coupling.log (the tests), timing.txt (the lines of 2 and 3),
#            dem_kernel.ncu-rep, ncu_details.txt and sass.csv.gz (ncu's SASS table, which
#            perf/gpu/sass_lines.sh joins to source lines)
# Knobs: SHEARED400 (the sheared bench state, common.sh) and those above.
#   VARIANTS="pair_loop=0 fixed_forces=0" BASELINES=out/femxdem_main \
#     bash perf/gpu/kernel_profile.sh build/cuda out/gpu/profile
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
if [ "${CHECK:-1}" = 1 ]; then
  gpu_program dem_tests femxdem_dem_tests
  gpu_program coupling_tests femxdem_coupling_tests
fi
gpu_input SHEARED400
bases=()
for base in ${BASELINES:-}; do
  [ -f "$base" ] && [ -x "$base" ] || gpu_usage "BASELINES: no program $base"
  bases+=("$(cd "$(dirname "$base")" && pwd)/$(basename "$base")")
done
for base in "$(dirname "$femxdem")"/femxdem_*; do
  case "$base" in *_tests | *"femxdem_*") continue ;; esac
  bases+=("$base")
done
label() { local n; n=$(basename "$1"); [ "$n" = femxdem ] && n=$1; echo "${n#femxdem_}"; }
gpu_line name,clocks.max.sm,driver_version
if [ "${CHECK:-1}" = 1 ]; then
  timeout 200 "$dem_tests" -tc="*Cuda*,*replicat*,*tangent*,*fp32*,*pair*" -s > "$OUT/dem.log" 2>&1
  echo "dem tests rc=$?"; grep -E "MESSAGE|ERROR|test cases|assertions" "$OUT/dem.log" | head -30
  timeout 120 "$coupling_tests" > "$OUT/coupling.log" 2>&1
  echo "coupling tests rc=$?"; grep -E "ERROR|test cases|assertions" "$OUT/coupling.log" | head -20
fi
: > "$OUT/timing.txt"
for round in $(seq 1 "${ROUNDS:-2}"); do
  for prec in ${PRECISIONS:-fp64 fp32}; do
    echo "round $round new $prec: $(bench_sheared "$femxdem" "$prec")" | tee -a "$OUT/timing.txt"
    for var in ${VARIANTS:-}; do
      echo "round $round new $var $prec: $(bench_sheared "$femxdem" "$prec" --kernel "$var")" |
        tee -a "$OUT/timing.txt"
    done
    for base in ${bases[@]+"${bases[@]}"}; do
      echo "round $round $(label "$base") $prec: $(bench_sheared "$base" "$prec")" | tee -a "$OUT/timing.txt"
    done
  done
done
for mb in ${SCAN_BLOCKS-3 5}; do # the register budget of the new kernel (launch bounds)
  echo "new, cuda_min_blocks=$mb fp64: $(bench_sheared "$femxdem" fp64 --kernel cuda_min_blocks="$mb")" |
    tee -a "$OUT/timing.txt"
done
if [ "${NCU:-1}" = 1 ]; then
  ncu=$(gpu_tool ncu)
  if [ -z "$ncu" ]; then
    echo "ncu: not found on this machine"
  else
    echo "ncu: $ncu ($("$ncu" --version | tail -1))"
    (timeout 240 "$ncu" --kernel-name-base demangled -k regex:DemAdvance -c 1 --import-source yes \
      --section SpeedOfLight --section Occupancy --section WarpStateStats --section LaunchStats \
      --section MemoryWorkloadAnalysis --section SchedulerStats --section SourceCounters \
      --section InstructionStats -o "$OUT/dem_kernel" -f \
      "$femxdem" bench rev --rev "$SHEARED400" --batch "${BATCH:-4096}" --steps 200 \
      --repeats 1 ${NCU_KERNEL:+--kernel "$NCU_KERNEL"} > "$OUT/ncu_details.txt" 2>&1
    echo "ncu ${NCU_KERNEL:-default} rc=$?")
    "$ncu" -i "$OUT/dem_kernel.ncu-rep" --print-details all >> "$OUT/ncu_details.txt" 2>&1
    "$ncu" -i "$OUT/dem_kernel.ncu-rep" --page source --csv --print-source sass 2>> "$OUT/ncu_details.txt" |
      gzip > "$OUT/sass.csv.gz"
    grep -E "Registers Per|Achieved Occupancy|Theoretical Occupancy|Duration|Warp Cycles Per Issued|Issued Ipc|Local Memory Spill|Block Limit|L1/TEX Hit|L2 Hit|Instructions Executed  " \
      "$OUT/ncu_details.txt" | head -30
  fi
fi
