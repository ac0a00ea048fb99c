#!/usr/bin/env bash
# The test suite: builds the release preset and runs every test through CTest.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh release
ctest --preset release -j 2
