#!/usr/bin/env bash
# Particle-steps/s of a Cuda build against the Verlet skin (femxdem bench rev --skin), on
# BATCH (4096) sheared 400-disc REVs, 500 steps, median of 3 per run, the skins alternated
# ROUNDS times (issue 7). A larger skin lists more pairs that do not touch (pair-loop work)
# and rebuilds less often (rebuild work); the contact forces are the same either way.
#   BIN_DIR  the Cuda build's programs (femxdem; perf/gpu/common.sh)
#   OUT_DIR  gets skin_scan.txt, the lines it prints:
#            "round R skin S PRECISION: particle_steps_per_s=..."
# Knobs: SHEARED400 (the sheared bench state, common.sh), SKINS (mean diameters, default
# "0.02 0.03 0.05 0.1 0.15"), PRECISIONS (fp64), ROUNDS (2), BATCH (4096).
#   SKINS="0.03 0.15" bash perf/gpu/skin_scan.sh build/cuda out/gpu/skin
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
gpu_input SHEARED400
gpu_line name,clocks.max.sm,driver_version
: > "$OUT/skin_scan.txt"
for round in $(seq 1 "${ROUNDS:-2}"); do
  for prec in ${PRECISIONS:-fp64}; do
    for skin in ${SKINS:-0.02 0.03 0.05 0.1 0.15}; do
      echo "round $round skin $skin $prec: $(bench_sheared "$femxdem" "$prec" --skin "$skin")" |
        tee -a "$OUT/skin_scan.txt"
    done
  done
done
