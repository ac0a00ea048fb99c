#!/usr/bin/env bash
# Where the DEM kernel's time goes, by source line (issue 7): after kernel_profile.sh has
# written ncu's per-instruction stall samples (OUT_DIR/sass.csv.gz, the fp64 kernel), this
# extracts the line table of the same machine code from the build's cubin with the CUDA
# toolkit's cuobjdump and nvdisasm (the kernels are compiled with -lineinfo), writes
# OUT_DIR/dem_lines.sass.gz, and where python3 is there joins the two with
# perf/gpu/sass_lines.py (else run that elsewhere on the two files): samples, instructions
# executed and the leading stall reasons per line of batch/DemAdvanceKernel.hpp and the
# headers it inlines.
#   BIN_DIR  the Cuda build's programs (femxdem; perf/gpu/common.sh)
#   OUT_DIR  kernel_profile.sh's OUT_DIR; gets dem_lines.sass.gz and lines.txt
# Knobs: SM (the cubin's architecture, e.g. 90; default: the GPU's compute capability from
# nvidia-smi, else any cubin that holds the DEM kernel), CUDA_HOME (where cuobjdump and
# nvdisasm are, else PATH or /usr/local/cuda*).
#   bash perf/gpu/kernel_profile.sh build/cuda out/gpu/profile &&
#     bash perf/gpu/sass_lines.sh build/cuda out/gpu/profile
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
cuobjdump=$(gpu_tool cuobjdump)
nvdisasm=$(gpu_tool nvdisasm)
[ -n "$cuobjdump" ] && [ -n "$nvdisasm" ] ||
  gpu_usage "no cuobjdump or nvdisasm (the CUDA toolkit's; set CUDA_HOME)"
[ -f "$OUT/sass.csv.gz" ] || echo "sass_lines: no $OUT/sass.csv.gz (kernel_profile.sh with NCU=1 writes it): the listing only"
sm=${SM:-}
if [ -z "$sm" ] && command -v nvidia-smi > /dev/null; then
  sm=$(nvidia-smi --query-gpu=compute_cap --format=csv,noheader 2> /dev/null | head -1 | tr -d ' .')
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && "$cuobjdump" -xelf all "$femxdem" > /dev/null)
cubin=$(grep -l "DemAdvanceKernel" "$tmp"/*${sm:+sm_$sm}*.cubin 2> /dev/null | head -1)
if [ -z "$cubin" ]; then
  echo "sass_lines: no ${sm:+sm_$sm }cubin with the DEM kernel in $femxdem"
  exit 1
fi
# The whole cubin with its line table; sass_lines.py picks the fp64 kernel that ncu
# profiled (DemAdvanceKernel<Kokkos::Cuda, double, double>, shared-memory tag, launch
# bounds <128, 4>, the constant-memory launch where there are two).
"$nvdisasm" -g -c "$cubin" > "$tmp/dem.sass" 2> "$tmp/nvdisasm.err" ||
  { head -5 "$tmp/nvdisasm.err"; exit 1; }
echo "sass_lines: $(basename "$cubin"), $(wc -l < "$tmp/dem.sass") lines of SASS"
gzip -c "$tmp/dem.sass" > "$OUT/dem_lines.sass.gz"
if command -v python3 > /dev/null && [ -f "$OUT/sass.csv.gz" ]; then
  python3 "$GPU_HERE/sass_lines.py" "$OUT/dem_lines.sass.gz" "$OUT/sass.csv.gz" > "$OUT/lines.txt"
  echo "sass_lines rc=$?"; head -25 "$OUT/lines.txt"
fi
