#!/usr/bin/env bash
# The large-mesh run of issue 8 on one GPU: the paper's biaxial test on 100x200 Q8 elements,
# 80,000 Gauss points, each with a REV of 400 discs (all from one REV file), frozen tangent,
# on the Cuda build, one rank. Runs and their numbers: docs/parallel.md, "The large mesh".
#   BIN_DIR  the Cuda build's programs (femxdem; perf/gpu/common.sh)
#   OUT_DIR  gets large_mesh.txt (the summary it prints), large_mesh.log (the run's own
#            lines) and memory_mib.log (the GPU memory used, every 0.5 s)
# Knobs: REV400 (the 400-disc REV, common.sh), MESH (100x200), STEPS (1 axial step),
# ISO_STEPS (4, the isotropic stage's steps), STRAIN (5e-4 in all), INERTIAL (1e-4, the
# paper's quasi-static bound, as the demo), TANGENT (frozen), LIMIT (540 s; whatever
# converged by then is reported), EXTRA (more fem biaxial options, e.g. "--linear-solver
# umfpack": SuiteSparse, docs/performance.md), RUN_DIR (the run's --out folder: results and
# checkpoints, large at this size; default $TMPDIR/femxdem_large_mesh, /tmp without TMPDIR).
# Why these defaults: on the CPU a 400-disc REV took 2.1e4 DEM steps per evaluation at
# I = 1e-5 and 1e-3 strain steps (perf/data/rev_iteration.csv); 80,000 of them at an H100's
# 4.8e9 particle-steps/s would be ~140 s per Newton iteration, ~7 min per step. I = 1e-4 and
# half the strain step cut the DEM steps per evaluation several times (relaxation to
# equilibrium stays).
#
# The summary: GPU memory per REV (peak device memory used minus that before the run,
# sampled by nvidia-smi every 0.5 s, over the REV count; not measured without nvidia-smi),
# time per load step and per Newton iteration (the REV part and the linear solve apart),
# and the communication volume per Newton iteration that R ranks would exchange (20
# doubles per Gauss point: Cauchy stress and tangent; what each rank sends is its slice,
# what it receives is every point's).
#   EXTRA="--linear-solver umfpack" LIMIT=540 bash perf/gpu/large_mesh.sh build/cuda out/gpu/large
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
gpu_input REV400
mesh=${MESH:-100x200}; steps=${STEPS:-1}; strain=${STRAIN:-5e-4}; tangent=${TANGENT:-frozen}
inertial=${INERTIAL:-1e-4}; iso=${ISO_STEPS:-4}
limit=${LIMIT:-540}
rev=$REV400
run=${RUN_DIR:-${TMPDIR:-/tmp}/femxdem_large_mesh}
rm -rf "$run"
gpu=$(gpu_line name | head -1)
sampler=
if command -v nvidia-smi > /dev/null; then
  base=$(nvidia-smi --query-gpu=memory.used --format=csv,noheader,nounits | head -1)
  nvidia-smi --query-gpu=memory.used --format=csv,noheader,nounits -lms 500 > "$OUT/memory_mib.log" &
  sampler=$!
fi
log=$OUT/large_mesh.log
SECONDS=0
timeout "$limit" "$femxdem" fem biaxial --mesh "$mesh" --rev "$rev" --tangent "$tangent" \
  --strain "$strain" --steps "$steps" --iso-steps "$iso" --inertial "$inertial" --out "$run" \
  --overwrite ${EXTRA:-} 2>&1 |
  tee "$log"
rc=${PIPESTATUS[0]}
wall=$SECONDS
[ -n "$sampler" ] && kill "$sampler" 2> /dev/null
points=$(sed -n 's/.* \([0-9]*\) Gauss points.*/\1/p' "$log" | head -1)
{
  echo "large mesh run: $mesh Q8, $points Gauss points, REV $rev, tangent $tangent, inertial $inertial, $gpu, exit $rc, wall ${wall} s"
  if [ -n "$sampler" ]; then
    peak=$(sort -n "$OUT/memory_mib.log" | tail -1)
    awk -v base="$base" -v peak="$peak" -v n="$points" 'BEGIN {
      printf "GPU memory: %d MiB before, peak %d MiB: %.1f KiB per REV\n", base, peak, (peak - base) * 1024 / n }'
  else
    echo "GPU memory: not measured (no nvidia-smi)"
  fi
  # progress lines: "[axial     step   1 ...] ... newton N (res ...)  [cuts C]  T s  (REVs X s, linear solve Y s, output Z s)"
  awk '/^\[/ { step = $0; sub(/\].*/, "]", step)
         for (i = 1; i <= NF; ++i) { if ($i == "newton") it = $(i + 1); if ($i == "(REVs") revs = $(i + 1); if ($i == "solve") lin = $(i + 1); if ($i == "output") outp = $(i + 1) }
         t = $0; sub(/s  \(REVs.*/, "", t); n = split(t, w, " "); el = w[n]
         gsub(/[s,)]/, "", revs); gsub(/[s,)]/, "", lin); gsub(/[s,)]/, "", outp)
         printf "%s  %d Newton iterations  step %.1f s (REVs %.1f s, linear solve %.2f s, results and checkpoint %.1f s, rest %.1f s)  per iteration: REVs %.2f s, linear solve %.3f s\n",
                step, it, el - prev, revs, lin, outp, el - prev - revs - lin - outp, revs / (it + 1), (it > 0 ? lin / it : 0)
         prev = el }' "$log"
  echo "(per iteration: a step of N iterations evaluates the REVs N + 1 times, the last to check convergence)"
  grep -E "^DEM work|^exchange" "$log"
  awk -v n="$points" 'BEGIN {
    b = 20 * 8 * n
    printf "communication per Newton iteration: %.1f MB gathered by every rank (20 doubles per Gauss point)\n", b / 1e6
    for (r = 8; r <= 64; r *= 8)
      printf "  R = %d ranks: each sends %.2f MB, receives %.1f MB; allgather of %.1f MB in all\n", r, b / r / 1e6, b * (r - 1) / r / 1e6, b / 1e6 }'
} | tee "$OUT/large_mesh.txt"
