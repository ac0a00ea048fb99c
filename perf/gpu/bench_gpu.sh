#!/usr/bin/env bash
# Benchmark 1 of perf/ on a GPU (issue 7): particle-steps per second of batches of 400-disc
# REVs on a Cuda build, in the isotropic state (rev400_s1, as prepared) and the sheared state
# (sheared400: the same REV after a biaxial compression to 2 %), median of 3 timed runs
# after a warm-up, 2000 steps up to 256 REVs and 500 from 1024.
#   BIN_DIR  the Cuda build's programs (femxdem; perf/gpu/common.sh)
#   OUT_DIR  gets bench_rev_gpu.csv: backend, team, min_blocks, batch, particles, steps,
#            state, particle_steps_per_s, machine (the GPU's name), precision; one row per
#            batch, state and precision (perf/plot_throughput.py plots it)
# Knobs: REV400 and SHEARED400 (the two states, common.sh), PRECISIONS (contact precision,
# default fp64; "fp64 fp32"), STATES (default "sheared isotropic"), BATCHES (default
# "1 16 64 256 1024 4096 16384"), TEAM (128 threads per REV) and MIN_BLOCKS (4: launch
# bounds), the kernel options cuda_team_size and cuda_min_blocks.
#   PRECISIONS="fp64 fp32" bash perf/gpu/bench_gpu.sh build/cuda out/gpu/bench
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
states=${STATES:-sheared isotropic}
for state in $states; do
  case "$state" in
    sheared) gpu_input SHEARED400 ;;
    isotropic) gpu_input REV400 ;;
    *) gpu_usage "STATES: unknown state $state (sheared, isotropic)" ;;
  esac
done
csv=$OUT/bench_rev_gpu.csv
gpu=$(gpu_line name | head -1)
echo "backend,team,min_blocks,batch,particles,steps,state,particle_steps_per_s,machine,precision" > "$csv"
for prec in ${PRECISIONS:-fp64}; do
  for state in $states; do
    rev=${REV400:-}
    [ "$state" = sheared ] && rev=$SHEARED400
    for batch in ${BATCHES:-1 16 64 256 1024 4096 16384}; do
      steps=$(( batch >= 1024 ? 500 : 2000 ))
      rate=$(timeout 120 "$femxdem" bench rev --rev "$rev" --batch "$batch" --steps "$steps" --repeats 3 \
        --precision "$prec" --kernel "cuda_team_size=${TEAM:-128},cuda_min_blocks=${MIN_BLOCKS:-4}" |
        sed -n 's/^particle_steps_per_s=//p')
      echo "Cuda,${TEAM:-128},${MIN_BLOCKS:-4},$batch,400,$steps,$state,$rate,$gpu,$prec" | tee -a "$csv"
    done
  done
done
