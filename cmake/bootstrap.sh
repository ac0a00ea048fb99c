#!/usr/bin/env bash
# femxdem dependency bootstrap: Debian packages + Kokkos 3.4.1 built from Debian's
# trilinos source package. Idempotent: seconds when everything is already there.
#
#   cmake/bootstrap.sh            # packages + Kokkos (OpenMP+Serial) into .deps/
#   cmake/bootstrap.sh --cuda     # additionally Kokkos (Cuda sm_90 + Serial) into .deps/
#   cmake/bootstrap.sh --cuda --cuda-arch AMPERE80   # Kokkos Cuda for another GPU
#                                 # (TURING75, AMPERE80, AMPERE86; HOPPER90 is the default)
#
# Kokkos is never committed: the source is unpacked into .deps/src, the install trees
# live in .deps/kokkos-openmp and .deps/kokkos-cuda (both ignored by git).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
deps="$here/.deps"
want_cuda=0
cuda_arch=HOPPER90
while [ $# -gt 0 ]; do
  case "$1" in
    --cuda) want_cuda=1 ;;
    --cuda-arch) [ $# -ge 2 ] || { echo "bootstrap.sh: --cuda-arch needs a name (e.g. AMPERE80)" >&2; exit 2; }
                 cuda_arch=$2; shift ;;
    --cuda-arch=*) cuda_arch=${1#--cuda-arch=} ;;
    *) echo "bootstrap.sh: unknown option '$1' (known: --cuda, --cuda-arch NAME)" >&2; exit 2 ;;
  esac
  shift
done
# Kokkos' names of the CUDA 13 architectures (sm_75 and later): Kokkos 3.4 knows these, and
# HOPPER90 through cmake/kokkos-cuda13-patch.sh.
case "$cuda_arch" in
  TURING75 | AMPERE80 | AMPERE86 | HOPPER90) ;;
  *) echo "bootstrap.sh: --cuda-arch $cuda_arch: use TURING75, AMPERE80, AMPERE86 or HOPPER90 (sm_75, sm_80, sm_86, sm_90)" >&2; exit 2 ;;
esac
# HOPPER90 in .deps/kokkos-cuda, another architecture beside it (.deps/kokkos-cuda-ampere80).
cuda_name=cuda
[ "$cuda_arch" = HOPPER90 ] || cuda_name=cuda-$(tr 'A-Z' 'a-z' <<<"$cuda_arch")

log() { printf '[bootstrap] %s\n' "$*"; }

# ---- Debian packages -------------------------------------------------------------
# libopenblas0-pthread: Debian's alternatives then serve libblas.so.3 from OpenBLAS, not the
# reference BLAS: UMFPACK factorises the 120,399 equations of the 100x200 mesh 2.6x faster
# (docs/performance.md, "Macro solve against REV time").
pkgs=(build-essential cmake ninja-build pkg-config libeigen3-dev libxsimd-dev
      libhdf5-dev doctest-dev libcli11-dev
      python3-matplotlib python3-h5py python3-numpy python3-meshio xz-utils
      pybind11-dev python3-dev python3-pytest
      libopenmpi-dev openmpi-bin libsuitesparse-dev libopenblas0-pthread clang-format)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" = 0 ] || { echo "bootstrap.sh: missing packages ${missing[*]}; run as root or install them" >&2; exit 1; }
  log "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# ---- Kokkos source (Debian trilinos 13.2.0 source package) -----------------------
ksrc="$deps/src/kokkos"
if [ ! -f "$ksrc/CMakeLists.txt" ]; then
  mkdir -p "$deps/src"
  if ! ls "$deps"/src/trilinos_*.orig.tar.* >/dev/null 2>&1; then
    if ! grep -rqs '^Types:.*deb-src' /etc/apt/sources.list.d/ && ! grep -qs '^deb-src' /etc/apt/sources.list; then
      log "adding a deb-src entry for bookworm"
      cat > /etc/apt/sources.list.d/femxdem-src.sources <<SRC
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
      apt-get update -qq
    fi
    log "downloading trilinos source package (Kokkos 3.4.1 lives in it)"
    # A deb-src entry whose index is missing or stale (another tool ran apt-get update
    # on other lists) fails here: refresh the indexes once and try again.
    if ! (cd "$deps/src" && apt-get source --download-only -qq trilinos >/dev/null 2>&1); then
      log "apt-get source failed; refreshing the package indexes and trying again"
      apt-get update -qq
      (cd "$deps/src" && apt-get source --download-only -qq trilinos >/dev/null)
    fi
  fi
  tarball=$(ls "$deps"/src/trilinos_*.orig.tar.* | head -n1)
  top=$( (tar -tf "$tarball" || true) | head -n1 | cut -d/ -f1)
  log "unpacking $top/packages/kokkos from $(basename "$tarball")"
  rm -rf "$deps/src/unpack" && mkdir -p "$deps/src/unpack"
  tar -xf "$tarball" -C "$deps/src/unpack" "$top/packages/kokkos"
  mv "$deps/src/unpack/$top/packages/kokkos" "$ksrc"
  rm -rf "$deps/src/unpack"
fi

build_kokkos() { # name, cmake args...
  local name=$1; shift
  local prefix="$deps/kokkos-$name" bdir="$deps/build-kokkos-$name"
  # The OpenMP install is built with position-independent code: the Python module is a
  # shared object and links the static Kokkos libraries into it. Its stamp says so; an
  # older install without it is rebuilt.
  if { [ -f "$prefix/lib/cmake/Kokkos/KokkosConfig.cmake" ] || [ -f "$prefix/lib64/cmake/Kokkos/KokkosConfig.cmake" ]; } &&
     { [ "$name" != openmp ] || [ -f "$prefix/femxdem-pic.stamp" ]; }; then
    return 0
  fi
  log "building Kokkos ($name) into $prefix"
  rm -rf "$bdir"
  cmake -S "$ksrc" -B "$bdir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_CXX_STANDARD=17 \
        -DKokkos_ENABLE_SERIAL=ON "$@" > "$bdir.log" 2>&1 || { tail -30 "$bdir.log"; exit 1; }
  cmake --build "$bdir" -j "$(nproc)" >> "$bdir.log" 2>&1 || { tail -30 "$bdir.log"; exit 1; }
  rm -rf "$prefix"
  cmake --install "$bdir" >> "$bdir.log" 2>&1
  [ "$name" != openmp ] || touch "$prefix/femxdem-pic.stamp"
  rm -rf "$bdir"
}

build_kokkos openmp -DKokkos_ENABLE_OPENMP=ON -DCMAKE_POSITION_INDEPENDENT_CODE=ON

if [ "$want_cuda" = 1 ]; then
  # Kokkos 3.4.1 predates CUDA 13 and Hopper: build from a patched copy of the source
  # (cmake/kokkos-cuda13-patch.sh: half_t -> float, cudaMemPrefetchAsync signature,
  # new Kokkos_ARCH_HOPPER90 = sm_90, nvcc_wrapper default arch sm_90). The copy's
  # nvcc_wrapper is the C++ compiler; it is installed as kokkos-cuda/bin/nvcc_wrapper
  # and must be the CMAKE_CXX_COMPILER of downstream builds too.
  cprefix="$deps/kokkos-$cuda_name"
  if [ ! -f "$cprefix/lib/cmake/Kokkos/KokkosConfig.cmake" ] && [ ! -f "$cprefix/lib64/cmake/Kokkos/KokkosConfig.cmake" ]; then
    if ! command -v nvcc >/dev/null 2>&1; then
      [ -x /usr/local/cuda/bin/nvcc ] || { echo "bootstrap.sh: --cuda needs nvcc (CUDA 13) on PATH or in /usr/local/cuda/bin" >&2; exit 1; }
      export PATH="/usr/local/cuda/bin:$PATH"
    fi
    log "preparing CUDA 13 patched Kokkos source in $deps/src/kokkos-cuda"
    "$here/cmake/kokkos-cuda13-patch.sh" "$ksrc" "$deps/src/kokkos-cuda" >/dev/null
    ksrc="$deps/src/kokkos-cuda"
    build_kokkos "$cuda_name" -DKokkos_ENABLE_CUDA=ON -DKokkos_ENABLE_CUDA_LAMBDA=ON \
          -DKokkos_ARCH_"$cuda_arch"=ON \
          -DCMAKE_CXX_COMPILER="$ksrc/bin/nvcc_wrapper"
    ksrc="$deps/src/kokkos"
  fi
fi
log "ok: Kokkos OpenMP at $deps/kokkos-openmp"
if [ "$want_cuda" = 1 ]; then
  log "ok: Kokkos Cuda ($cuda_arch) at $deps/kokkos-$cuda_name (CXX compiler: $deps/kokkos-$cuda_name/bin/nvcc_wrapper)"
fi
