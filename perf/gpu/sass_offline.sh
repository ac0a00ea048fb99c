#!/usr/bin/env bash
# The DEM kernel's registers, spills and machine code (SASS) without a GPU (issue 7): CUDA
# 13's nvcc compiles perf/gpu/dem_kernel_probe.cpp to PTX, and the ptxas and cuobjdump of
# Debian's CUDA 11.8 (package nvidia-cuda-toolkit, component non-free; unpacked into
# /tmp, never installed) assemble and disassemble it for sm_90. CUDA 13 has neither
# disassembler here, and 11.8's cannot read 13's cubins, hence the PTX route. The code
# 11.8's ptxas makes is not the one the build runs (13's ptxas), but what is native and
# what is a loop is the same: e.g. shared-memory fp64 and 64-bit integer atomic adds are
# compare-and-swap loops (ATOMS.CAST.SPIN.64), 32-bit integer ones are ATOMS.ADD.
#   bash perf/gpu/sass_offline.sh [out-dir]   -> registers and spills (13 and 11.8), and
#   out-dir/dem.sass, out-dir/opcodes.txt (static opcode counts of the fp64 kernel)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
out=${1:-/tmp/femxdem-sass}
tools=/tmp/femxdem-cuda118
mkdir -p "$out"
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
flags=(-x cu -ccbin g++ -DKOKKOS_DEPENDENCE -I. -isystem .deps/kokkos-cuda/include -O3 -DNDEBUG
  --expt-extended-lambda --expt-relaxed-constexpr -arch=sm_90 -std=c++17)
echo "CUDA 13 ptxas:"
nvcc "${flags[@]}" -Xptxas -v -cubin perf/gpu/dem_kernel_probe.cpp -o "$out/probe13.cubin" 2>&1 |
  grep -A2 DemAdvance | grep -E "Used|spill"
nvcc "${flags[@]}" -lineinfo -ptx perf/gpu/dem_kernel_probe.cpp -o "$out/probe.ptx"
sed 's/^\.version .*/.version 7.8/' "$out/probe.ptx" > "$out/probe78.ptx"
echo "CUDA 11.8 ptxas:"
"$tools/usr/bin/ptxas" -arch=sm_90 -v "$out/probe78.ptx" -o "$out/probe118.cubin" 2>&1 | grep -E "Used|spill"
"$tools/usr/bin/nvdisasm" -g -c "$out/probe118.cubin" > "$out/dem.sass"
awk '/\.text\..*DemAdvanceKernel.*EddE/ {on = 1; next} /\.text\./ {on = 0}
     on && /\/\*[0-9a-f]+\*\// { for (f = 1; f <= NF; ++f) if ($f ~ /^[A-Z][A-Z0-9_.]+$/) { n[$f]++; break } }
     END { for (o in n) print n[o], o }' "$out/dem.sass" | sort -rn > "$out/opcodes.txt"
echo "fp64 kernel, static opcodes (top 12 of $(awk '{s += $1} END {print s}' "$out/opcodes.txt")):"
head -12 "$out/opcodes.txt"
