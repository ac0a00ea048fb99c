#!/usr/bin/env bash
# Installs what is missing (Debian packages, Kokkos into .deps/) and builds a preset.
#   scripts/build.sh [preset]     (default: release)
#   FEMXDEM_CUDA_ARCH=AMPERE80 scripts/build.sh cuda   # for another GPU than sm_90
#                                 (TURING75, AMPERE80, AMPERE86, HOPPER90: the default)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
preset=${1:-release}
arch=${FEMXDEM_CUDA_ARCH:-HOPPER90}
extra=()
if [ "${preset%-mpi}" = cuda ]; then
  bash cmake/bootstrap.sh --cuda --cuda-arch "$arch"
  if [ "$arch" != HOPPER90 ]; then # that Kokkos and its nvcc_wrapper instead of the preset's
    k=$PWD/.deps/kokkos-cuda-$(tr 'A-Z' 'a-z' <<<"$arch")
    extra=(-DFEMXDEM_CUDA_ARCH="$arch" -DKokkos_ROOT="$k" -DCMAKE_CXX_COMPILER="$k/bin/nvcc_wrapper")
  fi
else
  bash cmake/bootstrap.sh
fi
cmake --preset "$preset" "${extra[@]}" > "build-$preset.configure.log" 2>&1 ||
  { cat "build-$preset.configure.log"; exit 1; }
cmake --build --preset "$preset" -j "$(nproc)"
