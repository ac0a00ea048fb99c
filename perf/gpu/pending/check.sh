#!/usr/bin/env bash
# Device machine, one call (perf/gpu/pending/README.md): the pack's new binary carries all
# three pending patches; its baselines are main (femxdem_main), main + wrap_unit_floor
# (femxdem_wrap) and + motion_owner_share (femxdem_motion). Most important output first, so
# a call cut short still says which is fastest and whether it is correct:
#   1. timing, fp64, two rounds alternating the four binaries (4096 sheared 400-disc REVs);
#   2. the Cuda DEM test cases of the faster of "new" and "motion" (its test binary:
#      .carry/bin/femxdem_dem_tests or .gpu/femxdem_motion_dem_tests);
#   3. the same pure-DEM biaxial run by each binary: the CSVs' md5 should all agree;
#   4. fp32 contacts of the winner and main, the coupling tests, the fp64 sheared sweep.
#   device tool, carry [".gpu"]: bash perf/gpu/pending/check.sh
# QUICK=1 stops after step 3 (about 2 minutes instead of 4), for a session short of device time.
set -u
mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry
export LD_LIBRARY_PATH=$PWD/.carry/lib
OUT=${OUT:-/tmp/out}
b=.carry/bin
CHECK=0 ROUNDS=2 PRECISIONS=fp64 SCAN_BLOCKS="" NCU=0 timeout 80 bash perf/gpu/kernel_profile.sh |
  tee "$OUT/timing.txt"
avg() { grep "round [0-9]* $1 fp64:" "$OUT/timing.txt" | sed 's/.*=//' | awk '{s+=$1;n++} END{print s/n}'; }
fv=$(avg new) dv=$(avg motion)
win=femxdem tests=$b/femxdem_dem_tests
if awk "BEGIN{exit !($dv > $fv)}"; then win=femxdem_motion tests=.gpu/femxdem_motion_dem_tests; fi
echo "faster: $win ($fv new, $dv motion)"
timeout 90 "$tests" -tc="*Cuda*,*replicat*,*tangent*,*fp32*,*pair*" -s > "$OUT/dem.log" 2>&1
echo "dem tests rc=$?"
grep -E "MESSAGE: fixed|MESSAGE: global|test cases|assertions" "$OUT/dem.log" | head
for x in femxdem femxdem_main femxdem_wrap femxdem_motion; do
  timeout 15 $b/$x dem biaxial --rev .carry/rev400_s1.h5 --strain 0.004 --inertial 1e-4 \
    --csv "$OUT/$x.csv" --out /tmp/$x.h5 > /dev/null 2>&1
  echo "$x rc=$?"
done
md5sum "$OUT"/*.csv
[ "${QUICK:-0}" = 1 ] && exit 0
. perf/gpu/bench_sheared.sh
echo "$win fp32: $(bench_sheared $b/$win fp32)"
echo "main fp32: $(bench_sheared $b/femxdem_main fp32)"
timeout 60 $b/femxdem_coupling_tests > "$OUT/coupling.log" 2>&1
echo "coupling tests (the new binary's build) rc=$?"
grep -E "test cases|assertions" "$OUT/coupling.log"
BIN=$b/$win PRECISIONS=fp64 STATES=sheared timeout 60 bash perf/gpu/bench_gpu.sh
