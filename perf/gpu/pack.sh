#!/usr/bin/env bash
# Packs a Cuda build into one tarball for a GPU machine without the CUDA toolkit (and
# without an MPI): bin/ holds femxdem, femxdem_dem_tests and femxdem_coupling_tests, the
# Cuda+MPI build as femxdem-mpi, and each BASELINES binary as femxdem_NAME; lib/ the
# non-system runtime libraries they link (the CUDA runtime, HDF5, SuiteSparse, ...; not the
# C runtime, libstdc++, libgcc_s or the driver's libcuda, which the GPU machine has); root/
# Debian 12's OpenMPI 4.1 runtime at its absolute paths, for perf/gpu/two_ranks_one_gpu.sh;
# and the REV files named on the command line, at the top under their file names.
#   BUILD_DIR  the Cuda build: a build tree (build/cuda) or a folder holding its programs
#   TARBALL    the pack to write; its name sets the compression (tar -a: .tar.xz, .tar.gz, ...)
#   REV.h5     REV files to pack; the scripts of perf/gpu/ take rev400_s1.h5, sheared400.h5
#              and rev.h5 from the top of the pack (REV400, SHEARED400, REV100 of
#              perf/gpu/common.sh, which says how to make them)
# Knobs: MPI_BUILD (the Cuda+MPI build, preset cuda-mpi; default BUILD_DIR with -mpi
# appended: build/cuda-mpi), NO_MPI=1 (pack neither the Cuda+MPI build nor the OpenMPI
# runtime: the DEM checks and timings need neither), BASELINES ("PATH ...": older Cuda
# femxdem binaries that perf/gpu/kernel_profile.sh times against the new one, packed as
# bin/femxdem_NAME, NAME their file name less femxdem_), MPI_PACKAGES (the Debian packages
# of the OpenMPI runtime, default "libopenmpi3 openmpi-bin openmpi-common libpmix2").
# Prints what it packed and the tarball's size. On the GPU machine:
#   mkdir -p PACK && tar xf TARBALL -C PACK && bash perf/gpu/kernel_profile.sh PACK/bin OUT_DIR
# To pack the build of the cuda preset with the REVs of common.sh:
#   NO_MPI=1 bash perf/gpu/pack.sh build/cuda out/femxdem-cuda.tar.xz out/prep/rev400_s1.h5 \
#     out/bench/sheared400.h5 out/demo/rev.h5
set -euo pipefail
GPU_ARGS="BUILD_DIR TARBALL [REV.h5 ...]"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
case "${1:-}" in -h | --help) gpu_help ;; esac
[ $# -ge 1 ] || gpu_usage "missing BUILD_DIR (the Cuda build, e.g. build/cuda)"
[ $# -ge 2 ] || gpu_usage "missing TARBALL (the pack to write, e.g. out/femxdem-cuda.tar.xz)"
gpu_folder BIN_DIR "$1" BUILD_DIR
build=$BIN_DIR
tarball=$2
shift 2
case "$tarball" in */) gpu_usage "TARBALL: $tarball names a folder, not a file" ;; esac
mkdir -p "$(dirname "$tarball")" 2> /dev/null || gpu_usage "TARBALL: cannot make the folder $(dirname "$tarball")"
tarball=$(cd "$(dirname "$tarball")" && pwd)/$(basename "$tarball")
declare -A revname
for rev in "$@"; do
  [ -f "$rev" ] || gpu_usage "REV: no file $rev"
  [ -z "${revname[$(basename "$rev")]:-}" ] || gpu_usage "REV: two files named $(basename "$rev")"
  revname[$(basename "$rev")]=$rev
done
gpu_program femxdem femxdem
gpu_program dem_tests femxdem_dem_tests
gpu_program coupling_tests femxdem_coupling_tests
ldd "$femxdem" | grep -q libcudart || echo "note: $femxdem links no libcudart: not a Cuda build"
femxdem_mpi=
if [ "${NO_MPI:-0}" != 1 ]; then
  BIN_DIR=${MPI_BUILD:-$build-mpi}
  [ -d "$BIN_DIR" ] || gpu_usage "MPI_BUILD: no folder $BIN_DIR (the cuda-mpi build; NO_MPI=1 packs without MPI)"
  BIN_DIR=$(cd "$BIN_DIR" && pwd)
  gpu_program femxdem_mpi femxdem-mpi femxdem
  ldd "$femxdem_mpi" | grep -q 'libmpi\.' ||
    gpu_usage "MPI_BUILD: $femxdem_mpi is not an MPI build (NO_MPI=1 packs without MPI)"
  command -v dpkg > /dev/null || gpu_usage "no dpkg: the OpenMPI runtime is packed from Debian's packages (NO_MPI=1 packs without MPI)"
  for pkg in ${MPI_PACKAGES:-libopenmpi3 openmpi-bin openmpi-common libpmix2}; do
    dpkg -L "$pkg" > /dev/null 2>&1 || gpu_usage "MPI_PACKAGES: package $pkg is not installed (NO_MPI=1 packs without MPI)"
  done
fi
for base in ${BASELINES:-}; do
  [ -f "$base" ] && [ -x "$base" ] || gpu_usage "BASELINES: no program $base"
done
src=$(mktemp -d)
trap 'rm -rf "$src"' EXIT
mkdir -p "$src/bin" "$src/lib"
cp "$femxdem" "$dem_tests" "$coupling_tests" "$src/bin/"
for base in ${BASELINES:-}; do cp "$base" "$src/bin/femxdem_$(basename "$base" | sed 's/^femxdem_//')"; done
exes=("$src"/bin/*)
if [ -n "$femxdem_mpi" ]; then
  cp "$femxdem_mpi" "$src/bin/femxdem-mpi"
  for pkg in ${MPI_PACKAGES:-libopenmpi3 openmpi-bin openmpi-common libpmix2}; do
    dpkg -L "$pkg" | grep -v '/doc/\|/man/\|lintian' | while read -r f; do
      if [ -f "$f" ] || [ -L "$f" ]; then mkdir -p "$src/root$(dirname "$f")"; cp -P "$f" "$src/root$f"; fi
    done
  done
  # What OpenMPI's programs and plugins link beyond those packages.
  exes+=("$src/bin/femxdem-mpi" /usr/bin/orterun /usr/lib/x86_64-linux-gnu/openmpi/lib/openmpi3/*.so
    /usr/lib/x86_64-linux-gnu/pmix2/lib/pmix/*.so)
fi
{ ldd "${exes[@]}" 2> /dev/null || true; } | awk '/=> \// { print $3 }' | sort -u | while read -r lib; do
  case "$lib" in
    */libc.so* | */libm.so* | */libpthread* | */libdl.so* | */librt.so* | */ld-linux* | */libgcc_s* | \
      */libstdc++* | */libcuda.so*) ;;
    *) [ -e "$src/lib/$(basename "$lib")" ] || cp -L "$lib" "$src/lib/" ;;
  esac
done
for name in "${!revname[@]}"; do cp "${revname[$name]}" "$src/$name"; done
tar -caf "$tarball" -C "$src" .
echo "bin: $(cd "$src/bin" && echo *)"
echo "lib: $(ls "$src/lib" | wc -l) libraries, $(du -sh "$src/lib" | cut -f1)"
[ -d "$src/root" ] && echo "root: the OpenMPI runtime, $(du -sh "$src/root" | cut -f1)"
echo "REVs: ${!revname[*]}"
du -h "$tarball"
