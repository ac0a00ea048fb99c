#!/usr/bin/env bash
# Device machine, one call (perf/gpu/pending/README.md): the pack's new binary carries the
# three patches; its baselines are main (femxdem_main), main + wrap_unit_floor (femxdem_wrap)
# and + motion_owner_share (femxdem_motion). Where .gpu/extra.tar.xz is there it adds
# main + touching_first (femxdem_part) and all four patches (femxdem_all4), with their test
# programs (tests/{part,all4}_{dem,coupling}_tests). Most important output first, so a
# call cut short still says which is fastest and whether it is correct:
#   1. timing, fp64, two rounds alternating the binaries (4096 sheared 400-disc REVs);
#   2. the Cuda DEM test cases of the fastest of new, motion, part and all4;
#   3. the same pure-DEM biaxial run (lateral stress servo) by each binary: md5 of the CSVs
#      (the three patches keep main's bits), and each one's largest stress difference from
#      main's in sigma0 (touching_first changes the order of the stress sum, so its last bits);
#   4. fp32 contacts of the winner and main, the coupling tests, the fp64 sheared sweep.
#   device tool, carry [".gpu"]: bash perf/gpu/pending/check.sh
# QUICK=1 stops after step 3, for a session short of device time; ROUNDS=1 times once.
set -u
mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry
[ -f .gpu/extra.tar.xz ] && tar xJf .gpu/extra.tar.xz -C .carry
[ -f .gpu/head.tar.xz ] && tar xJf .gpu/head.tar.xz -C .carry
export LD_LIBRARY_PATH=$PWD/.carry/lib
OUT=${OUT:-/tmp/out}
b=.carry/bin
CHECK=0 ROUNDS=${ROUNDS:-2} PRECISIONS=fp64 SCAN_BLOCKS="" NCU=0 timeout 150 bash perf/gpu/kernel_profile.sh |
  tee "$OUT/timing.txt"
avg() { grep "round [0-9]* $1 fp64:" "$OUT/timing.txt" | sed 's/.*=//' | awk '{s+=$1;n++} END{if(n)print s/n; else print 0}'; }
win="" tests="" best=0
for c in new:femxdem:$b/femxdem_dem_tests motion:femxdem_motion:.gpu/femxdem_motion_dem_tests \
  part:femxdem_part:.carry/tests/part_dem_tests all4:femxdem_all4:.carry/tests/all4_dem_tests; do
  IFS=: read -r name bin t <<< "$c"
  val=$(avg "$name")
  [ -x "$t" ] && awk "BEGIN{exit !($val > $best)}" && win=$bin tests=$t best=$val
done
echo "fastest: $win ($best)"
timeout 90 "$tests" -tc="*Cuda*,*replicat*,*tangent*,*fp32*,*pair*" -s > "$OUT/dem.log" 2>&1
echo "dem tests rc=$?"
grep -E "MESSAGE: fixed|MESSAGE: global|test cases|assertions" "$OUT/dem.log" | head
for x in femxdem_main femxdem femxdem_wrap femxdem_motion femxdem_part femxdem_all4; do
  [ -x $b/$x ] || continue
  timeout 15 $b/$x dem biaxial --rev .carry/rev400_s1.h5 --strain 0.004 --inertial 1e-4 \
    --csv "$OUT/$x.csv" --out /tmp/$x.h5 > /dev/null 2>&1
  echo "$x rc=$? stress vs main (sigma0): $(paste -d, "$OUT/femxdem_main.csv" "$OUT/$x.csv" |
    awk -F, 'NR > 1 {for (c = 7; c <= 9; ++c) {d = $c - $(c + 15); if (d < 0) d = -d; if (d > m) m = d}} END {print m + 0}')"
done
md5sum "$OUT"/*.csv
# main's own Cuda test programs (.gpu/head.tar.xz, built at d81c116 + comments): the tangent
# cases, whose frozen-tangent kernel changed there after the packs above were built.
for t in dem coupling; do
  [ -x .carry/tests/head_${t}_tests ] || continue
  timeout 60 .carry/tests/head_${t}_tests -tc="*tangent*" > "$OUT/head_$t.log" 2>&1
  echo "main's $t tangent tests rc=$? $(grep -E 'test cases' "$OUT/head_$t.log")"
done
[ "${QUICK:-0}" = 1 ] && exit 0
. perf/gpu/bench_sheared.sh
echo "$win fp32: $(bench_sheared $b/$win fp32)"
echo "main fp32: $(bench_sheared $b/femxdem_main fp32)"
coupling=$b/femxdem_coupling_tests
case "$win" in femxdem_part) coupling=.carry/tests/part_coupling_tests ;;
  femxdem_all4) coupling=.carry/tests/all4_coupling_tests ;; esac
timeout 60 $coupling > "$OUT/coupling.log" 2>&1
echo "coupling tests ($coupling) rc=$?"
grep -E "test cases|assertions" "$OUT/coupling.log"
BIN=$b/$win PRECISIONS=fp64 STATES=sheared timeout 60 bash perf/gpu/bench_gpu.sh
