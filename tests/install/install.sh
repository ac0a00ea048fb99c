#!/usr/bin/env bash
# install.sh BUILD_DIR SOURCE_DIR TMP PYTHON(ON|OFF): `cmake --install` into a fresh prefix, then what a
# user does with it: the installed executable, a C++ project that finds femxdem with
# find_package and links femxdem::batch, and the Python package from the prefix.
set -euo pipefail
build=$1 src=$2 tmp=$3 python=$4
prefix=$tmp/prefix
mkdir -p "$tmp"
rm -rf "$prefix" "$tmp/consumer-build"
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
"$prefix/bin/femxdem" --version | grep -q "^femxdem "
test -f "$prefix/include/femxdem/batch/RevBatch.hpp"
test -f "$prefix/lib/cmake/femxdem/femxdemConfig.cmake"
cmake -S "$src/tests/install/consumer" -B "$tmp/consumer-build" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$tmp/consumer-configure.log" 2>&1 ||
  { cat "$tmp/consumer-configure.log"; exit 1; }
cmake --build "$tmp/consumer-build" > "$tmp/consumer-build.log" 2>&1 ||
  { tail -40 "$tmp/consumer-build.log"; exit 1; }
rev=$src/examples/rev100_s1.h5
OMP_NUM_THREADS=1 "$tmp/consumer-build/consumer" "$rev" | tee "$tmp/consumer.log"
grep -Eq "sigma_yy/sigma0 [0-9.]+ -> [0-9.]+ in [0-9]+ DEM steps" "$tmp/consumer.log"
# The package from the prefix, not from the build tree.
[ "$python" = ON ] || exit 0
cd "$tmp"
PYTHONPATH="$prefix/lib/python3/dist-packages" OMP_NUM_THREADS=1 /usr/bin/python3 -c "
import femxdem, sys
assert femxdem.__file__.startswith('$prefix'), femxdem.__file__
r = femxdem.Rev.load('$rev')
print('python from the prefix:', r)
"
