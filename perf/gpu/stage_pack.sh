#!/usr/bin/env bash
# Here (the build machine): one xz pack for the device tool, .gpu/pack.tar.xz (ignored by
# git; carry [".gpu"]), unpacked there into .carry/: the Cuda build (bin/femxdem), the
# Cuda+MPI build (bin/femxdem-mpi), their non-system libraries (lib/), Debian 12's OpenMPI
# 4.1 runtime as installed here (root/, its files at their absolute paths) and the REVs of
# the studies (rev400_s1.h5, rev.h5: the demo's 100-disc REV), the Cuda DEM and coupling
# test programs and the sheared bench state. About 18 MB packed, 90 MB
# unpacked: the carry limit is 64 MiB. NO_MPI=1 packs neither the Cuda+MPI build nor the
# OpenMPI runtime (the DEM checks and timings need neither; it saves a second full Cuda build).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
bash perf/gpu/stage_carry.sh > /dev/null
src=$(mktemp -d)
mkdir -p "$src/lib" "$src/bin" "$src/root" .gpu
cp .carry/lib/* "$src/lib/"
[ "${NO_MPI:-0}" = 1 ] || for pkg in libopenmpi3 openmpi-bin openmpi-common libpmix2; do
  dpkg -L "$pkg" | grep -v '/doc/\|/man/\|lintian' | while read -r f; do
    if [ -f "$f" ] || [ -L "$f" ]; then mkdir -p "$src/root$(dirname "$f")"; cp -P "$f" "$src/root$f"; fi
  done
done
# What OpenMPI's programs and plugins link beyond the packages above and the C runtime.
[ "${NO_MPI:-0}" = 1 ] || ldd /usr/bin/orterun build/cuda-mpi/apps/femxdem /usr/lib/x86_64-linux-gnu/openmpi/lib/openmpi3/*.so \
    /usr/lib/x86_64-linux-gnu/pmix2/lib/pmix/*.so 2>/dev/null | awk '/=> \// { print $3 }' | sort -u |
  while read -r lib; do
    case "$lib" in
      */libc.so*|*/libm.so*|*/libpthread*|*/libdl.so*|*/librt.so*|*/ld-linux*|*/libcuda.so*) ;;
      *) [ -e "$src/lib/$(basename "$lib")" ] || cp -L "$lib" "$src/lib/" ;;
    esac
  done
cp build/cuda/apps/femxdem "$src/bin/femxdem"
[ "${NO_MPI:-0}" = 1 ] || cp build/cuda-mpi/apps/femxdem "$src/bin/femxdem-mpi"
cp build/cuda/tests/coupling/femxdem_coupling_tests build/cuda/tests/dem/femxdem_dem_tests "$src/bin/"
# BASELINE=path, BASELINE2=path, BASELINE3=path: older Cuda femxdem binaries, timed against the new one
# in the same call (perf/gpu/kernel_profile.sh), packed as bin/femxdem_<their file name>.
for base in ${BASELINE:-} ${BASELINE2:-} ${BASELINE3:-}; do cp "$base" "$src/bin/femxdem_$(basename "$base" | sed 's/^femxdem_//')"; done
cp .carry/rev400_s1.h5 "$src/"
# The sheared bench state of perf/gpu/session_scan.sh (docs/performance.md says how it is made).
[ -f .carry/sheared400.h5 ] && cp .carry/sheared400.h5 "$src/"
mkdir -p out/demo
[ -f out/demo/rev.h5 ] || build/release/apps/femxdem rev prepare --particles 100 --seed 1 --out out/demo/rev.h5
cp out/demo/rev.h5 "$src/rev.h5"
tar cJf .gpu/pack.tar.xz -C "$src" .
rm -rf "$src"
du -sh .gpu/pack.tar.xz
