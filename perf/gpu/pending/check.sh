#!/usr/bin/env bash
# The pending kernel patches of this folder (README.md) checked and timed on a GPU, from the
# packs of build_packs.sh. The new binary (bin/femxdem) carries the first three patches; its
# baselines are main (femxdem_main), main + wrap_unit_floor (femxdem_wrap) and
# + motion_owner_share (femxdem_motion). Where pending-extra.tar.xz was unpacked too, it adds
# main + touching_first (femxdem_part) and all four patches (femxdem_all4), with the test
# programs of tests/. Most important output first, so a run cut short still says which is
# fastest and whether it is correct:
#   1. timing, fp64, ROUNDS rounds alternating the binaries (perf/gpu/kernel_profile.sh with
#      CHECK=0 NCU=0: BATCH sheared 400-disc REVs, 500 steps, median of 3);
#   2. the Cuda DEM test cases of the fastest of new, motion, part and all4 (those whose DEM
#      test program is there);
#   3. the same pure-DEM biaxial run (rev400_s1 to 0.4 %, lateral stress servo) by each
#      binary: md5 of the CSVs (the first three patches keep main's bits), and each one's
#      largest stress difference from main's in sigma0 (touching_first changes the order of
#      the stress sum, so its last bits); then the tangent cases of main's own DEM and
#      coupling test programs, so that a failing case there is told apart from the patches';
#   4. fp32 contacts of the fastest and of main, the fastest's coupling tests, and its fp64
#      sheared batch sweep (perf/gpu/bench_gpu.sh, STATES=sheared).
#   PACK_DIR  the folder pending.tar.xz (and pending-extra.tar.xz) were unpacked into
#   OUT_DIR   gets timing.txt (1), dem.log (2), biaxial/NAME.csv, main_dem.log and
#             main_coupling.log (3), coupling.log and bench_rev_gpu.csv (4)
# Knobs: QUICK=1 stops after step 3; ROUNDS (2) timing rounds; BATCH (4096); REV400 and
# SHEARED400 (default: those at the top of PACK_DIR; perf/gpu/common.sh).
#   mkdir -p PACK && tar xf pending.tar.xz -C PACK && tar xf pending-extra.tar.xz -C PACK
#   bash perf/gpu/pending/check.sh PACK out/gpu/pending
set -u
GPU_ARGS="PACK_DIR OUT_DIR"
gpu_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$gpu_dir/common.sh"
GPU_SCRIPT=pending/check.sh
case "${1:-}" in -h | --help) gpu_help ;; esac
[ $# -ge 1 ] || gpu_usage "missing PACK_DIR (the folder the packs of build_packs.sh were unpacked into)"
[ $# -ge 2 ] || gpu_usage "missing OUT_DIR (the folder for what it writes)"
[ $# -le 2 ] || gpu_usage "unexpected argument '$3' (the knobs are environment variables)"
[ -d "$1/bin" ] || gpu_usage "PACK_DIR: no folder $1/bin (mkdir -p PACK_DIR && tar xf pending.tar.xz -C PACK_DIR)"
rounds=${ROUNDS:-2}
case "$rounds" in '' | *[!0-9]* | 0) gpu_usage "ROUNDS: '$rounds' is not a whole number above 0" ;; esac
gpu_args "$1/bin" "$2"
tests=$(dirname "$BIN_DIR")/tests
gpu_program femxdem femxdem
gpu_program dem_tests femxdem_dem_tests
gpu_program coupling_tests femxdem_coupling_tests
gpu_program main femxdem_main
gpu_input REV400
gpu_input SHEARED400
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# 1. Timing: every femxdem_* beside bin/femxdem is a baseline, labelled NAME.
CHECK=0 ROUNDS=$rounds PRECISIONS=fp64 SCAN_BLOCKS="" NCU=0 BASELINES="" \
  timeout $((75 * rounds)) bash "$gpu_dir/kernel_profile.sh" "$BIN_DIR" "$OUT"
avg() { # the mean fp64 rate of NAME in timing.txt, 0 if none
  grep "^round [0-9]* $1 fp64:" "$OUT/timing.txt" | sed 's/.*=//' |
    awk '{ s += $1; n++ } END { if (n) print s / n; else print 0 }'
}
best=0 win="" win_name="" win_dem="" win_coupling=""
candidate() { # NAME BINARY DEM_TESTS COUPLING_TESTS
  local val
  [ -x "$2" ] && [ -x "$3" ] || return 0
  val=$(avg "$1")
  if awk -v v="$val" -v b="$best" 'BEGIN { exit !(v > b) }'; then
    best=$val win=$2 win_name=$1 win_dem=$3 win_coupling=$4
  fi
}
candidate new "$femxdem" "$dem_tests" "$coupling_tests"
candidate motion "$BIN_DIR/femxdem_motion" "$tests/motion_dem_tests" "$coupling_tests"
candidate part "$BIN_DIR/femxdem_part" "$tests/part_dem_tests" "$tests/part_coupling_tests"
candidate all4 "$BIN_DIR/femxdem_all4" "$tests/all4_dem_tests" "$tests/all4_coupling_tests"
if [ -z "$win" ]; then
  echo "fastest: none timed; the checks below take new"
  win=$femxdem win_name=new win_dem=$dem_tests win_coupling=$coupling_tests
else
  echo "fastest: $win_name ($best particle-steps/s)"
fi

# 2. The fastest's Cuda DEM test cases.
timeout 90 "$win_dem" -tc="*Cuda*,*replicat*,*tangent*,*fp32*,*pair*" -s > "$OUT/dem.log" 2>&1
echo "dem tests ($win_name) rc=$?"
grep -E "MESSAGE: fixed|MESSAGE: global|test cases|assertions" "$OUT/dem.log" | head

# 3. The same biaxial run by each binary, against main's.
mkdir -p "$OUT/biaxial"
for name in main new wrap motion part all4; do
  bin=$BIN_DIR/femxdem_$name
  [ "$name" = new ] && bin=$femxdem
  [ -x "$bin" ] || continue
  rm -f "$OUT/biaxial/$name.csv"
  timeout 15 "$bin" dem biaxial --rev "$REV400" --strain 0.004 --inertial 1e-4 \
    --csv "$OUT/biaxial/$name.csv" --out "$scratch/$name.h5" > /dev/null 2>&1
  echo "$name rc=$? stress vs main (sigma0): $(paste -d, "$OUT/biaxial/main.csv" "$OUT/biaxial/$name.csv" |
    awk -F, 'NR > 1 {for (c = 7; c <= 9; ++c) {d = $c - $(c + 15); if (d < 0) d = -d; if (d > m) m = d}} END {print m + 0}')"
done
(cd "$OUT/biaxial" && md5sum ./*.csv)
for t in dem coupling; do
  [ -x "$tests/main_${t}_tests" ] || continue
  timeout 60 "$tests/main_${t}_tests" -tc="*tangent*" > "$OUT/main_$t.log" 2>&1
  echo "main's $t tangent tests rc=$? $(grep -E 'test cases' "$OUT/main_$t.log")"
done
[ "${QUICK:-0}" = 1 ] && exit 0

# 4. fp32 contacts, the coupling tests, the sheared sweep of the fastest.
echo "$win_name fp32: $(bench_sheared "$win" fp32)"
echo "main fp32: $(bench_sheared "$main" fp32)"
timeout 60 "$win_coupling" > "$OUT/coupling.log" 2>&1
rc=$?
echo "coupling tests ($(basename "$win_coupling")) rc=$rc"
grep -E "test cases|assertions" "$OUT/coupling.log"
mkdir -p "$scratch/fastest" # bench_gpu.sh times BIN_DIR's femxdem
ln -s "$win" "$scratch/fastest/femxdem"
PRECISIONS=fp64 STATES=sheared timeout 60 bash "$gpu_dir/bench_gpu.sh" "$scratch/fastest" "$OUT"
