#!/usr/bin/env bash
# Device machine (issue 7): particle-steps/s of the Cuda build against the Verlet skin
# (`femxdem bench rev --skin`), 4096 sheared 400-disc REVs, 500 steps, median of 3 per
# run, the skins alternated ROUNDS times (default 2). A larger skin lists more pairs that
# do not touch (pair-loop work) and rebuilds less often (rebuild work); the contact forces
# are the same either way. SKINS (default "0.02 0.03 0.05 0.1 0.15"), PRECISIONS
# (default fp64), BIN (default .carry/bin/femxdem).
# There (device tool, carry [".gpu"]):
#   mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry && bash perf/gpu/skin_scan.sh
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib OMP_WAIT_POLICY=passive
bin=${BIN:-.carry/bin/femxdem}
. "$(dirname "${BASH_SOURCE[0]}")/bench_sheared.sh"
for round in $(seq 1 "${ROUNDS:-2}"); do
  for prec in ${PRECISIONS:-fp64}; do
    for skin in ${SKINS:-0.02 0.03 0.05 0.1 0.15}; do
      echo "round $round skin $skin $prec: $(bench_sheared "$bin" "$prec" --skin "$skin")"
    done
  done
done
