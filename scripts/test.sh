#!/usr/bin/env bash
# The test suite: builds the release preset and runs every test through CTest.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh release
# Shared machine: idle OpenMP threads must not spin on a core a test needs.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
ctest --preset release -j 2
