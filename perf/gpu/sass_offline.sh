#!/usr/bin/env bash
# The DEM kernel's registers, spills and machine code (SASS) without a GPU (issue 7): CUDA
# 13's nvcc compiles perf/gpu/dem_kernel_probe.cpp to PTX, and the ptxas and nvdisasm of
# Debian's CUDA 11.8 (package nvidia-cuda-toolkit, component non-free; downloaded with a
# private apt state and unpacked into CUDA118, never installed) assemble and disassemble it.
# A CUDA 13 install of the compiler alone (nvcc, ptxas) has no disassembler, and 11.8's
# cannot read 13's cubins, hence the PTX route. The code 11.8's ptxas makes is not the one
# the build runs (13's ptxas), but what is native and what is a loop is the same: e.g.
# shared-memory fp64 and 64-bit integer atomic adds are compare-and-swap loops
# (ATOMS.CAST.SPIN.64), 32-bit integer ones are ATOMS.ADD.
#   OUT_DIR  gets probe13.cubin, probe.ptx, probe78.ptx, probe118.cubin, dem.sass (the
#            listing, which perf/gpu/sass_loops.py reads) and opcodes.txt (static opcode
#            counts of the fp64 kernel)
# Knobs: SM (90: the architecture), KOKKOS_CUDA (the Cuda Kokkos install of the cuda preset,
# default .deps/kokkos-cuda), CUDA118 (where 11.8's tools are unpacked, default
# $TMPDIR/femxdem-cuda118, /tmp without TMPDIR), CUDA_HOME (where CUDA 13's nvcc is, else
# PATH or /usr/local/cuda).
# Prints the registers and spills of both ptxas and the top 12 opcodes.
#   bash perf/gpu/sass_offline.sh out/sass && python3 perf/gpu/sass_loops.py out/sass/dem.sass
set -euo pipefail
GPU_ARGS="OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
case "${1:-}" in -h | --help) gpu_help ;; esac
[ $# -ge 1 ] || gpu_usage "missing OUT_DIR (the folder for the listing and the cubins)"
[ $# -le 1 ] || gpu_usage "unexpected argument '$2' (the knobs are environment variables)"
gpu_out "$1"
out=$OUT
cd "$GPU_REPO"
kokkos=${KOKKOS_CUDA:-.deps/kokkos-cuda}
[ -d "$kokkos/include" ] || gpu_usage "KOKKOS_CUDA: no folder $kokkos/include (bash scripts/build.sh cuda installs it)"
nvcc=$(gpu_tool nvcc)
[ -n "$nvcc" ] || gpu_usage "no nvcc (CUDA 13; set CUDA_HOME)"
sm=${SM:-90}
tools=${CUDA118:-${TMPDIR:-/tmp}/femxdem-cuda118}
if [ ! -x "$tools/usr/bin/ptxas" ]; then
  # A private apt state (source list, indexes, cache) under $tools: the system's own
  # package indexes are neither read nor replaced (an `apt-get update` on another source
  # list would drop theirs).
  mkdir -p "$tools/apt/lists/partial" "$tools/apt/cache/archives/partial" "$tools/deb"
  list=$tools/apt/nonfree.sources
  printf 'Types: deb\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: contrib non-free\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' > "$list"
  apt=(-o Dir::Etc::sourcelist="$list" -o Dir::Etc::sourceparts=- -o Dir::State::Lists="$tools/apt/lists"
    -o Dir::Cache="$tools/apt/cache")
  apt-get "${apt[@]}" update -qq
  (cd "$tools/deb" && apt-get "${apt[@]}" download nvidia-cuda-toolkit)
  dpkg-deb -x "$tools"/deb/nvidia-cuda-toolkit_*.deb "$tools"
fi
flags=(-x cu -ccbin g++ -DKOKKOS_DEPENDENCE -I. -isystem "$kokkos/include" -O3 -DNDEBUG
  --expt-extended-lambda --expt-relaxed-constexpr -arch=sm_$sm -std=c++17)
echo "CUDA 13 ptxas:"
"$nvcc" "${flags[@]}" -Xptxas -v -cubin perf/gpu/dem_kernel_probe.cpp -o "$out/probe13.cubin" 2>&1 |
  grep -A2 DemAdvance | grep -E "Used|spill"
"$nvcc" "${flags[@]}" -lineinfo -ptx perf/gpu/dem_kernel_probe.cpp -o "$out/probe.ptx"
sed 's/^\.version .*/.version 7.8/' "$out/probe.ptx" > "$out/probe78.ptx"
echo "CUDA 11.8 ptxas:"
"$tools/usr/bin/ptxas" -arch=sm_$sm -v "$out/probe78.ptx" -o "$out/probe118.cubin" 2>&1 | grep -E "Used|spill"
"$tools/usr/bin/nvdisasm" -g -c "$out/probe118.cubin" > "$out/dem.sass"
awk '/\.text\..*DemAdvanceKernel.*EddE/ {on = 1; next} /\.text\./ {on = 0}
     on && /\/\*[0-9a-f]+\*\// { for (f = 1; f <= NF; ++f) if ($f ~ /^[A-Z][A-Z0-9_.]+$/) { n[$f]++; break } }
     END { for (o in n) print n[o], o }' "$out/dem.sass" | sort -rn > "$out/opcodes.txt"
echo "fp64 kernel, static opcodes (top 12 of $(awk '{s += $1} END {print s}' "$out/opcodes.txt")):"
head -12 "$out/opcodes.txt"
