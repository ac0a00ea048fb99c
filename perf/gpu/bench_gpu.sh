#!/usr/bin/env bash
# perf/ benchmark 1 on the GPU machine (issue 7): particle-steps per second of batches of
# 400-disc REVs on Cuda, in the isotropic state (rev400_s1, as prepared) and the sheared
# state (sheared400: the same REV after a biaxial compression to 2 %), default knobs.
# Writes $OUT/bench_rev_gpu.csv (one row per batch and state, median of 3 timed runs after
# a warm-up), in each contact precision of PRECISIONS (default fp64; "fp64 fp32"), states
# of STATES (default "sheared isotropic"), with TEAM threads per REV (128) and MIN_BLOCKS
# launch bounds (4), the kernel options cuda_team_size and cuda_min_blocks. Needs the carry of perf/gpu/stage_carry.sh plus .carry/sheared400.h5.
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib:${LD_LIBRARY_PATH:-} OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
bin=${BIN:-.carry/bin/femxdem}
OUT=${OUT:-/tmp/out}
csv=$OUT/bench_rev_gpu.csv
gpu=$(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)
echo "backend,team,min_blocks,batch,particles,steps,state,particle_steps_per_s,machine,precision" > "$csv"
for prec in ${PRECISIONS:-fp64}; do
for state in ${STATES:-sheared isotropic}; do
  rev=.carry/rev400_s1.h5
  [ "$state" = sheared ] && rev=.carry/sheared400.h5
  for batch in ${BATCHES:-1 16 64 256 1024 4096 16384}; do
    steps=$(( batch >= 1024 ? 500 : 2000 ))
    rate=$(timeout 120 "$bin" bench rev --rev "$rev" --batch "$batch" --steps "$steps" --repeats 3 \
             --precision "$prec" --kernel "cuda_team_size=${TEAM:-128},cuda_min_blocks=${MIN_BLOCKS:-4}" | sed -n 's/^particle_steps_per_s=//p')
    echo "Cuda,${TEAM:-128},${MIN_BLOCKS:-4},$batch,400,$steps,$state,$rate,$gpu,$prec" | tee -a "$csv"
  done
done
done
