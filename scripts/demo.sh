#!/usr/bin/env bash
# The demo: builds femxdem, prepares a 400-disc cohesive REV at sigma0 (paper Table 1,
# Fig. 5), loads it back, and deforms it by 0.1% vertical shortening.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh release
exe=build/release/apps/femxdem
out=out/demo
mkdir -p "$out"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
"$exe" rev prepare --particles 400 --seed 1 --out "$out/rev.h5"
"$exe" rev info --rev "$out/rev.h5"
"$exe" rev deform --rev "$out/rev.h5" --grad 0,0,0,-1e-3 --out "$out/rev_deformed.h5"
echo "demo results in $out/"
