#!/usr/bin/env bash
# Device machine (issue 7): particle-steps/s of the Cuda build against the Verlet skin
# (`femxdem bench rev --skin`), 4096 sheared 400-disc REVs, 500 steps, median of 3 per
# run, the skins alternated ROUNDS times (default 2). A larger skin lists more pairs that
# do not touch (pair-loop work) and rebuilds less often (rebuild work); the contact forces
# are the same either way. SKINS (default "0.08 0.1 0.15 0.2 0.25 0.3 0.4"), PRECISIONS
# (default fp64), BIN (default .carry/bin/femxdem).
# There (device tool, carry [".gpu"]):
#   mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry && bash perf/gpu/skin_scan.sh
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib OMP_WAIT_POLICY=passive
bin=${BIN:-.carry/bin/femxdem}
for round in $(seq 1 "${ROUNDS:-2}"); do
  for prec in ${PRECISIONS:-fp64}; do
    for skin in ${SKINS:-0.08 0.1 0.15 0.2 0.25 0.3 0.4}; do
      r=$(timeout 60 "$bin" bench rev --rev .carry/sheared400.h5 --batch ${BATCH:-4096} \
        --steps 500 --repeats 3 --precision "$prec" --skin "$skin" 2>&1 |
        grep -E "particle_steps|rror" | tr '\n' ' ')
      echo "round $round skin $skin $prec: $r"
    done
  done
done
