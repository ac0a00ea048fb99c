#!/usr/bin/env bash
# Installs what is missing (Debian packages, Kokkos into .deps/) and builds a preset.
#   scripts/build.sh [preset]     (default: release)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
preset=${1:-release}
if [ "${preset%-mpi}" = cuda ]; then bash cmake/bootstrap.sh --cuda; else bash cmake/bootstrap.sh; fi
cmake --preset "$preset" > "build-$preset.configure.log" 2>&1 || { cat "build-$preset.configure.log"; exit 1; }
cmake --build --preset "$preset" -j "$(nproc)"
