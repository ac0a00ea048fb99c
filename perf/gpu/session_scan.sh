#!/usr/bin/env bash
# Device machine: correctness of the current Cuda build (Cuda-vs-host DEM tests, coupling
# tests, one rev deform), then a scan of the kernel's knobs on 4096 sheared 400-disc REVs:
# SCAN holds "pair_loop,team,min_blocks,precision" sets (the kernel options pair_loop,
# cuda_team_size, cuda_min_blocks, bench --precision), each timed as the
# median of 3 runs.
# Needs the carry of perf/gpu/stage_carry.sh plus .carry/sheared400.h5.
export LD_LIBRARY_PATH=$PWD/.carry/lib OMP_WAIT_POLICY=passive
b=.carry/bin
OUT=${OUT:-/tmp/out}
nvidia-smi --query-gpu=name,clocks.max.sm --format=csv,noheader
if [ "${CHECK:-1}" = 1 ]; then
  timeout 150 $b/femxdem_dem_tests -tc="*Cuda*,*replicat*,*tangent*,*fp32*" -s > $OUT/dem.log 2>&1
  echo "dem rc=$?"; grep -E "MESSAGE|ERROR|largest|test cases" $OUT/dem.log | head -20
  timeout 60 $b/femxdem_coupling_tests > $OUT/coup.log 2>&1
  echo "coupling rc=$?"; grep -E "ERROR|test cases" $OUT/coup.log
  timeout 60 $b/femxdem rev deform --rev .carry/rev400_s1.h5 --grad 0.0002,0.0001,0,-0.001 \
    --out $OUT/d.h5 | grep -E "DEM steps|stress|unbal"
fi
. "$(dirname "${BASH_SOURCE[0]}")/bench_sheared.sh"
bench() { # pair team minblocks precision
  bench_sheared $b/femxdem $4 --kernel pair_loop=$1,cuda_team_size=$2,cuda_min_blocks=$3
}
for cfg in ${SCAN:-0,128,4,fp64 1,128,4,fp64 0,128,4,fp32 1,128,4,fp32 1,128,6,fp64 1,64,6,fp64 1,256,2,fp64 1,128,6,fp32}; do
  set -- ${cfg//,/ }
  echo "pair_loop $1 team $2 min_blocks $3 $4: $(bench $1 $2 $3 $4)"
done
