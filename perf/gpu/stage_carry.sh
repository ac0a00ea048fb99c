#!/usr/bin/env bash
# Here (the build machine): copies the Cuda build's non-system runtime libraries and a
# prepared REV into .carry/ (ignored by git), for the device tool's `carry`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
mkdir -p .carry/lib
for exe in build/cuda/apps/femxdem build/cuda/tests/dem/femxdem_dem_tests; do
  ldd "$exe" | awk '/=> \// { print $3 }' | while read -r lib; do
    case "$lib" in
      */libc.so*|*/libm.so*|*/libpthread*|*/libdl.so*|*/librt.so*|*/ld-linux*|*/libgcc_s*|*/libstdc++*|*/libcuda.so*) ;;
      *) cp -Lu "$lib" .carry/lib/ ;;
    esac
  done
done
mkdir -p out/prep
[ -f out/prep/rev400_s1.h5 ] || build/release/apps/femxdem rev prepare --particles 400 --seed 1 --out out/prep/rev400_s1.h5
cp out/prep/rev400_s1.h5 .carry/
du -sh .carry
