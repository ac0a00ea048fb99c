#!/usr/bin/env bash
# Runs on the GPU machine, from the repository root, with the Cuda build's executables in
# .carry/bin, their runtime libraries in .carry/lib and a prepared REV in .carry/ (see
# perf/gpu/stage_carry.sh). Checks the Cuda backend against the host and times it.
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib:${LD_LIBRARY_PATH:-}
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
bin=${BIN:-.carry/bin}
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader
echo "== rev deform on Cuda: 400 discs, seed 1, dh = (2e-4, 1e-4, 0, -1e-3) =="
timeout 60 $bin/femxdem rev deform --rev .carry/rev400_s1.h5 --grad 0.0002,0.0001,0,-0.001 \
  --out "$OUT/gpu_def.h5" > "$OUT/deform.log" 2>&1
echo "rc=$?"; cat "$OUT/deform.log"
echo "== dem tests on Cuda: Cuda vs host, replication and tangents on the device =="
timeout 180 $bin/femxdem_dem_tests -tc="*Cuda*,*replicat*,*tangent*,*two discs*,*periodic*,*lattice*" \
  -s --duration=true > "$OUT/dem_tests.log" 2>&1
echo "rc=$?"; grep -E "MESSAGE|ERROR|largest|test cases|Status|s: " "$OUT/dem_tests.log" | head -40
echo "== coupling tests on Cuda =="
timeout 120 $bin/femxdem_coupling_tests --duration=true > "$OUT/coupling_tests.log" 2>&1
echo "rc=$?"; grep -E "MESSAGE|ERROR|test cases|Status|s: " "$OUT/coupling_tests.log" | head -30
echo "== bench rev on Cuda (median of 3) =="
# CONFIGS: "batch team state" triples.
for cfg in ${CONFIGS:-"1 128 isotropic" "256 128 isotropic" "4096 128 isotropic" "4096 64 isotropic" "4096 256 isotropic" "4096 128 sheared"}; do
  set -- $cfg
  timeout 120 $bin/femxdem bench rev --rev .carry/rev400_s1.h5 --kernel cuda_team_size="$2" \
    --batch "$1" --steps "${STEPS:-500}" --repeats 3 --state "$3" > "$OUT/bench_$1_$2_$3.log" 2>&1
  echo "batch $1 team $2 $3: $(grep -E 'per run|particle_steps|error' "$OUT/bench_$1_$2_$3.log" | tr '\n' ' ')"
done
