#!/usr/bin/env bash
# Device machine (issue 7): check a new Cuda build, time it against baseline binaries in the
# same call, and profile its DEM kernel with Nsight Compute where the machine has it.
#   1. CHECK=1 (default): the Cuda DEM test cases (Cuda vs host, pair loop, tangents,
#      replication, fp32) and the coupling tests;
#   2. 4096 sheared 400-disc REVs, 500 steps, median of 3, alternating the new binary
#      (.carry/bin/femxdem) and every .carry/bin/femxdem_<name> baseline that stage_pack.sh
#      packed (BASELINE=path, BASELINE2=path), and the new binary under each kernel-option
#      set of VARIANTS ("warp_sums=0 fixed_forces=0,warp_sums=1 ...": a space between
#      variants, a comma between the options of one, as --kernel takes them), in each of
#      PRECISIONS (default "fp64 fp32"),
#      ROUNDS times;
#   3. SCAN_BLOCKS (default "3 5"; "" for none): the new binary under other launch bounds;
#   4. NCU=1 (default): ncu on one launch of 200 steps of the new binary: speed of light,
#      occupancy, warp states, launch statistics, memory workload, instruction mix and the
#      per-instruction stall samples (the build compiles the kernels with -lineinfo), the
#      SASS table as $OUT/sass.csv.gz (perf/gpu/sass_lines.sh joins it to source lines);
#      NCU_KERNEL="fixed_forces=0,..." sets the profiled run's kernel options. At most 8 files come back.
# Here: bash scripts/build.sh cuda && BASELINE=... bash perf/gpu/stage_pack.sh. There
# (device tool, carry [".gpu"]):
#   mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry && bash perf/gpu/kernel_profile.sh
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib OMP_WAIT_POLICY=passive
b=.carry/bin
OUT=${OUT:-/tmp/out}
nvidia-smi --query-gpu=name,clocks.max.sm,driver_version --format=csv,noheader
if [ "${CHECK:-1}" = 1 ]; then
  timeout 200 $b/femxdem_dem_tests -tc="*Cuda*,*replicat*,*tangent*,*fp32*,*pair*" -s > $OUT/dem.log 2>&1
  echo "dem tests rc=$?"; grep -E "MESSAGE|ERROR|test cases|assertions" $OUT/dem.log | head -30
  timeout 120 $b/femxdem_coupling_tests > $OUT/coupling.log 2>&1
  echo "coupling tests rc=$?"; grep -E "ERROR|test cases|assertions" $OUT/coupling.log | head -20
fi
. "$(dirname "${BASH_SOURCE[0]}")/bench_sheared.sh"
bench() { bench_sheared "$@"; } # binary precision
for round in $(seq 1 "${ROUNDS:-2}"); do
  for prec in ${PRECISIONS:-fp64 fp32}; do
    echo "round $round new $prec: $(bench $b/femxdem $prec)"
    for var in ${VARIANTS:-}; do # kernel options of the new binary, e.g. warp_sums=0 or
      # several in one variant joined by commas: fixed_forces=0,warp_sums=1
      echo "round $round new $var $prec: $(bench $b/femxdem $prec --kernel "$var")"
    done
    for base in $b/femxdem_*; do
      case "$base" in *_tests) continue ;; esac
      echo "round $round ${base#$b/femxdem_} $prec: $(bench "$base" $prec)"
    done
  done
done
for mb in ${SCAN_BLOCKS-3 5}; do # the register budget of the new kernel (launch bounds)
  echo "new, cuda_min_blocks=$mb fp64: $(bench $b/femxdem fp64 --kernel cuda_min_blocks=$mb)"
done
if [ "${NCU:-1}" = 1 ]; then
  ncu=$(command -v ncu || ls /usr/local/cuda*/bin/ncu /opt/nvidia/nsight-compute/*/ncu 2>/dev/null | head -1)
  if [ -z "$ncu" ]; then
    echo "ncu: not found on this machine"
  else
    echo "ncu: $ncu ($($ncu --version | tail -1))"
    # NCU_KERNEL: kernel options of the profiled run, comma-joined as in VARIANTS
    (timeout 240 "$ncu" --kernel-name-base demangled -k regex:DemAdvance -c 1 --import-source yes \
      --section SpeedOfLight --section Occupancy --section WarpStateStats --section LaunchStats \
      --section MemoryWorkloadAnalysis --section SchedulerStats --section SourceCounters \
      --section InstructionStats -o $OUT/dem_kernel -f \
      $b/femxdem bench rev --rev .carry/sheared400.h5 --batch ${BATCH:-4096} --steps 200 \
      --repeats 1 ${NCU_KERNEL:+--kernel "$NCU_KERNEL"} > $OUT/ncu_details.txt 2>&1
    echo "ncu ${NCU_KERNEL:-default} rc=$?")
    "$ncu" -i $OUT/dem_kernel.ncu-rep --print-details all >> $OUT/ncu_details.txt 2>&1
    "$ncu" -i $OUT/dem_kernel.ncu-rep --page source --csv --print-source sass 2>> $OUT/ncu_details.txt |
      gzip > $OUT/sass.csv.gz
    grep -E "Registers Per|Achieved Occupancy|Theoretical Occupancy|Duration|Warp Cycles Per Issued|Issued Ipc|Local Memory Spill|Block Limit|L1/TEX Hit|L2 Hit|Instructions Executed  " \
      $OUT/ncu_details.txt | head -30
  fi
fi
