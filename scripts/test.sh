#!/usr/bin/env bash
# The test suite: builds the release preset and runs every test through CTest, then the
# sanitizer pass (FEMXDEM_ASAN=0 leaves it out).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh release
# The formatting is part of the suite: every C++ file as clang-format (.clang-format) writes it.
find apps batch coupling fem io kernels tests perf \( -name '*.cpp' -o -name '*.hpp' \) -print0 |
  xargs -0 clang-format --dry-run -Werror
# Shared machine: idle OpenMP threads must not spin on a core a test needs.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
ctest --preset release -j 2
[ "${FEMXDEM_ASAN:-1}" = 0 ] && exit 0
# The debug-asan preset (AddressSanitizer + UBSan, -O0): every FEM unit test, the DEM unit
# tests of the contact law, the fixed-point sums, the disc records, the batch's two-disc
# cases and the REV files and loading checks, and the bad inputs that make femxdem read a
# file (REV files, checkpoints, curves, config files). The DEM physics tests, which run
# thousands of DEM steps, take 40-120 s each at -O0 with the sanitizers and are run by the
# release build above only (docs/errors.md, "The tests that hold this"). Leak detection is
# off: MPI_Init and the OpenMP runtime keep allocations until exit that it would report.
cmake --preset debug-asan > build-debug-asan.configure.log 2>&1 ||
  { cat build-debug-asan.configure.log; exit 1; }
cmake --build --preset debug-asan -j "$(nproc)" --target femxdem femxdem_dem_tests test_fem
export ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export OMP_PROC_BIND=false
asan=build/debug-asan
"$asan/tests/fem/test_fem"
"$asan/tests/dem/femxdem_dem_tests" \
  -sf='*test_contact_law.cpp,*test_fixed_point_sum.cpp,*test_disc_records.cpp,*test_rev_batch.cpp,*test_preparation.cpp' \
  -tce='isotropic preparation*,compaction costs*'
bash tests/cli/bad_inputs.sh "$asan/apps/femxdem" "$asan/bad_inputs" \
  tests/cli/bad_inputs/cases.txt '^(info|resume|coupled|mohr|run|--config)'
