#!/usr/bin/env bash
# kokkos-cuda13-patch.sh SRC DST
#
# Copies the pristine Kokkos 3.4.1 source tree SRC to DST (DST is recreated) and adapts
# the copy to CUDA 13 + NVIDIA Hopper (H100, sm_90): 1. half_t falls back to float,
# 2. CUDA 13 cudaMemPrefetchAsync signature, 3. new arch Kokkos_ARCH_HOPPER90 (sm_90,
# also nvcc_wrapper's default arch), 4. fewer absolute paths in the installed
# KokkosConfig*.cmake. SRC itself is never modified and none of this is committed: it is
# applied at build time by cmake/bootstrap.sh --cuda.
#
# Every edit is an exact-text replacement that must match exactly once; if the text is
# not found (other Kokkos version, already patched, ...) the script aborts with an error
# instead of silently producing a half-patched tree.
set -euo pipefail

[ $# -eq 2 ] || { echo "usage: $0 SRC DST" >&2; exit 2; }
src=$1 dst=$2
die() { echo "kokkos-cuda13-patch.sh: $*" >&2; exit 1; }

[ -f "$src/CMakeLists.txt" ] && [ -f "$src/core/src/Kokkos_Core.hpp" ] || die "'$src' is not a Kokkos source tree"
grep -q 'set(Kokkos_VERSION_MAJOR 3)' "$src/CMakeLists.txt" \
  && grep -q 'set(Kokkos_VERSION_MINOR 4)' "$src/CMakeLists.txt" \
  || die "'$src' is not Kokkos 3.4.x; these edits were written for Kokkos 3.4.1"
src_abs=$(cd "$src" && pwd -P)
mkdir -p "$(dirname "$dst")"
dst_abs=$(cd "$(dirname "$dst")" && pwd -P)/$(basename "$dst")
[ "$src_abs" != "$dst_abs" ] || die "SRC and DST are the same directory"
case "$dst_abs/" in "$src_abs"/*) die "DST must not lie inside SRC" ;; esac

rm -rf "$dst_abs"
cp -a "$src_abs" "$dst_abs"
# never leave a half-patched copy behind
trap 'rc=$?; [ $rc -eq 0 ] || rm -rf "$dst_abs"; exit $rc' EXIT

# replace FILE OLD NEW: replace the literal text OLD by NEW in DST/FILE; OLD must occur
# exactly once.
replace() {
  local f="$dst_abs/$1"
  [ -f "$f" ] || die "file not found: $1"
  OLD=$2 NEW=$3 python3 - "$f" <<'PY' || die "patch failed in $1"
import os, sys
path = sys.argv[1]
old, new = os.environ["OLD"], os.environ["NEW"]
text = open(path).read()
n = text.count(old)
if n != 1:
    sys.stderr.write("kokkos-cuda13-patch.sh: expected exactly 1 occurrence in %s, found %d of:\n%s\n"
                     % (path, n, old))
    sys.exit(1)
open(path, "w").write(text.replace(old, new))
PY
}

# ---- 1. half_t: fall back to float with CUDA 13 ------------------------------------
# Kokkos 3.4.1's Kokkos::Experimental::half_t wraps __half from <cuda_fp16.h>; with
# CUDA 13's cuda_fp16 headers that wrapper no longer compiles. Kokkos_Half.hpp already
# has a generic fallback (half_t = float, KOKKOS_HALF_T_IS_FLOAT true) that is used
# whenever the Cuda header does not define KOKKOS_IMPL_HALF_TYPE_DEFINED, e.g. for
# Kepler/Maxwell. Add "CUDA >= 13" to the conditions that skip the Cuda half_t.
# (CUDA_VERSION comes from <cuda.h>, included by Kokkos_Macros.hpp -> Kokkos_Setup_Cuda.hpp.)
replace core/src/Cuda/Kokkos_Cuda_Half.hpp \
'#if !(defined(KOKKOS_COMPILER_CLANG) && KOKKOS_COMPILER_CLANG < 900) && \
    !(defined(KOKKOS_ARCH_KEPLER) || defined(KOKKOS_ARCH_MAXWELL50) ||  \
      defined(KOKKOS_ARCH_MAXWELL52))
#include <cuda_fp16.h>' \
'/* femxdem (kokkos-cuda13-patch.sh): no __half based half_t with CUDA >= 13 */
#if !(defined(KOKKOS_COMPILER_CLANG) && KOKKOS_COMPILER_CLANG < 900) && \
    !(defined(KOKKOS_ARCH_KEPLER) || defined(KOKKOS_ARCH_MAXWELL50) ||  \
      defined(KOKKOS_ARCH_MAXWELL52)) &&                                \
    !(defined(CUDA_VERSION) && (CUDA_VERSION >= 13000))
#include <cuda_fp16.h>'

# ---- 2. cudaMemPrefetchAsync: CUDA 13 signature ------------------------------------
# CUDA 13 removed cudaMemPrefetchAsync(ptr, bytes, int dstDevice, stream); the only
# overload left is cudaMemPrefetchAsync(ptr, bytes, cudaMemLocation location,
# unsigned int flags, stream) (see cuda_runtime_api.h). Build the location of type
# cudaMemLocationTypeDevice with the device ordinal Kokkos used before, flags = 0.
replace core/src/Cuda/Kokkos_CudaSpace.cpp \
'    CUDA_SAFE_CALL(cudaMemPrefetchAsync(ptr, bytes, space.cuda_device(),
                                        space.cuda_stream()));' \
'#if CUDA_VERSION >= 13000  // femxdem (kokkos-cuda13-patch.sh): CUDA 13 signature
    cudaMemLocation loc = {};
    loc.type            = cudaMemLocationTypeDevice;
    loc.id              = space.cuda_device();
    CUDA_SAFE_CALL(
        cudaMemPrefetchAsync(ptr, bytes, loc, 0u, space.cuda_stream()));
#else
    CUDA_SAFE_CALL(cudaMemPrefetchAsync(ptr, bytes, space.cuda_device(),
                                        space.cuda_stream()));
#endif'

# ---- 3. Hopper: new arch option Kokkos_ARCH_HOPPER90 (sm_90) -----------------------
# Kokkos 3.4.1 knows architectures up to AMPERE86. An sm_80 build aborts in
# Kokkos::Cuda::initialize on an H100 (compute capability 9.0: compiled major 8 !=
# device major 9), and CUDA 13 no longer accepts sm_35 (nvcc_wrapper's default).
# Add HOPPER90 exactly like the other CUDA archs (same name as later Kokkos releases
# use), so that -DKokkos_ARCH_HOPPER90=ON puts -arch=sm_90 into the compile and link
# options exported on Kokkos::kokkos (KokkosTargets.cmake) and KOKKOS_ARCH_HOPPER90
# into KokkosCore_config.h / Kokkos_ARCH in KokkosConfigCommon.cmake.
replace cmake/kokkos_arch.cmake \
'KOKKOS_ARCH_OPTION(AMPERE86        GPU  "NVIDIA Ampere generation CC 8.6")' \
'KOKKOS_ARCH_OPTION(AMPERE86        GPU  "NVIDIA Ampere generation CC 8.6")
KOKKOS_ARCH_OPTION(HOPPER90        GPU  "NVIDIA Hopper generation CC 9.0")  # femxdem patch'
replace cmake/kokkos_arch.cmake \
'CHECK_CUDA_ARCH(AMPERE86  sm_86)' \
'CHECK_CUDA_ARCH(AMPERE86  sm_86)
CHECK_CUDA_ARCH(HOPPER90  sm_90)  # femxdem patch'
replace cmake/kokkos_arch.cmake \
'  IF (KOKKOS_ARCH_AMPERE80 OR KOKKOS_ARCH_AMPERE86)
    SET(KOKKOS_ARCH_AMPERE ON)
  ENDIF()' \
'  IF (KOKKOS_ARCH_AMPERE80 OR KOKKOS_ARCH_AMPERE86)
    SET(KOKKOS_ARCH_AMPERE ON)
  ENDIF()

  IF (KOKKOS_ARCH_HOPPER90)  # femxdem patch
    SET(KOKKOS_ARCH_HOPPER ON)
  ENDIF()'
replace cmake/KokkosCore_config.h.in \
'#cmakedefine KOKKOS_ARCH_AMPERE86' \
'#cmakedefine KOKKOS_ARCH_AMPERE86
#cmakedefine KOKKOS_ARCH_HOPPER
#cmakedefine KOKKOS_ARCH_HOPPER90'
# nvcc_wrapper (used as CMAKE_CXX_COMPILER for Kokkos and downstream, and installed to
# PREFIX/bin) adds -arch=$default_arch whenever no -arch is given, e.g. during CMake's
# compiler identification and try_compile checks. Its default sm_35 is rejected by
# CUDA 13 ("Unsupported gpu architecture"), so default to sm_90 instead.
replace bin/nvcc_wrapper \
'default_arch="sm_35"' \
'default_arch="sm_90"  # femxdem (kokkos-cuda13-patch.sh): sm_35 is rejected by CUDA 13'
# nvcc_wrapper calls "nvcc" from PATH (or $CUDA_ROOT/bin/nvcc); the CUDA toolkit's
# bin/ is often not on PATH, so fall back to the standard /usr/local/cuda location.
replace bin/nvcc_wrapper \
'if [ ! -z $CUDA_ROOT ]; then
  nvcc_compiler="$CUDA_ROOT/bin/nvcc"
fi' \
'if [ ! -z $CUDA_ROOT ]; then
  nvcc_compiler="$CUDA_ROOT/bin/nvcc"
elif ! command -v nvcc >/dev/null 2>&1 && [ -x /usr/local/cuda/bin/nvcc ]; then
  nvcc_compiler=/usr/local/cuda/bin/nvcc  # femxdem (kokkos-cuda13-patch.sh)
fi'

# ---- 4. relocatable install tree (not CUDA 13 specific) ----------------------------
# The install tree is built here and used on a GPU machine where the repository root
# (and CUDA) may live elsewhere. KokkosTargets.cmake is relative (_IMPORT_PREFIX) but
# KokkosConfig*.cmake hard-code two absolute paths:
#  a) Kokkos_CXX_COMPILER = the nvcc_wrapper of THIS source copy (used when a downstream
#     project does not use nvcc_wrapper itself and Kokkos redirects compiles through
#     kokkos_launch_compiler). Point it to the installed PREFIX/bin/nvcc_wrapper instead.
replace cmake/KokkosConfigCommon.cmake.in \
'SET(Kokkos_CXX_COMPILER "@CMAKE_CXX_COMPILER@")' \
'SET(Kokkos_CXX_COMPILER "@CMAKE_CXX_COMPILER@")
# femxdem (kokkos-cuda13-patch.sh): use the nvcc_wrapper installed next to this file
GET_FILENAME_COMPONENT(_femxdem_nvcc_wrapper "${CMAKE_CURRENT_LIST_DIR}/../../../bin/nvcc_wrapper" ABSOLUTE)
IF(Kokkos_CXX_COMPILER MATCHES "nvcc_wrapper$" AND EXISTS "${_femxdem_nvcc_wrapper}")
  SET(Kokkos_CXX_COMPILER "${_femxdem_nvcc_wrapper}")
ENDIF()
UNSET(_femxdem_nvcc_wrapper)'
#  b) CUDA::cudart / CUDA::cuda_driver are exported as IMPORTED targets with the
#     absolute library paths found at build time (e.g. /usr/local/cuda/lib/libcudart.so);
#     those blocks are skipped when the targets already exist, so first try CMake's own
#     FindCUDAToolkit on the machine that consumes the install tree.
replace cmake/KokkosConfig.cmake.in \
'#the Kokkos targets depend in some way on the TPL imports
@KOKKOS_TPL_EXPORTS@' \
'#the Kokkos targets depend in some way on the TPL imports
# femxdem (kokkos-cuda13-patch.sh): prefer the CUDA toolkit of the consuming machine
IF(@Kokkos_ENABLE_CUDA@ AND (NOT TARGET CUDA::cudart OR NOT TARGET CUDA::cuda_driver))
  FIND_PACKAGE(CUDAToolkit QUIET)
ENDIF()
@KOKKOS_TPL_EXPORTS@'

echo "kokkos-cuda13-patch.sh: patched copy of $src_abs in $dst_abs" > "$dst_abs/.femxdem-cuda13-patched"
echo "kokkos-cuda13-patch.sh: patched Kokkos copy ready in $dst_abs"
