#!/usr/bin/env bash
# The mesh study of issue 6 on a GPU: the coupled biaxial test on the paper's FD64
# (--mesh 8x8), FD106 (meshes/biaxial_fd106.msh) and FD128 (--mesh 8x16) meshes, every Gauss
# point with the 400-disc REV rev400_s1 (4 Gauss points per Q8 element: 256, 416 and 512
# REVs), on the Cuda build, one mesh after the other, each under its own time limit. Several
# at once on one GPU: one detached call per mesh, watched by perf/gpu/mesh_study_status.sh
# (its header shows how), as perf/gpu/through_peak.sh does.
#   BIN_DIR  the Cuda build's programs (femxdem; perf/gpu/common.sh)
#   OUT_DIR  gets MESH.log (the run's log) and MESH/ with curve.csv, newton.csv,
#            results.h5/.xdmf (of the last checkpoint where the run stopped) and the REVs
#            of --save-revs
# Knobs: MESHES ("fd64 fd106 fd128"; a name may carry a tag, fd64_ref: a second FD64 run
# with its own EXTRA; NXxNY: that structured mesh), REV400 (the 400-disc REV, common.sh),
# REV (another REV file at every Gauss point instead of REV400, e.g. a 100-disc one),
# STRAIN (0.012), STEPS (24), INERTIAL (1e-4: the paper's quasi-static bound), TANGENT
# (auto), LIMIT (seconds per mesh, 170), EXTRA (more fem biaxial options; "--newton-tol 1e-2"
# got FD64 and FD128 past the peak, docs/validation.md, "Mesh study"), RUNS (the folder of
# the runs' --out folders, RUNS/MESH with their checkpoints; default
# $TMPDIR/femxdem_mesh_study, /tmp without TMPDIR).
# RETRY_TOL: where Newton stops at the REVs' noise floor ("however small the step"), resume
# once with --newton-tol RETRY_TOL for the time left (unset: no retry); the log says where.
# RESUME: a folder with MESH_checkpoint.tgz of an earlier, unfinished run, which
# perf/gpu/mesh_study_status.sh packs: that mesh goes on from it (fem biaxial --resume, the
# run's own settings; RESUME_EXTRA: Newton's controls that may change, e.g. "--newton-tol
# 1e-2"). The Cuda runs are not bitwise repeatable, so a study longer than one machine's
# time can only be continued this way, not redone.
#   TANGENT=frozen STEPS=12 EXTRA="--newton-tol 1e-2" \
#     bash perf/gpu/mesh_study.sh build/cuda out/gpu/meshes
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
if [ -n "${REV:-}" ]; then
  [ -f "$REV" ] || gpu_usage "REV: no file $REV (a REV of femxdem rev prepare)"
  rev=$(cd "$(dirname "$REV")" && pwd)/$(basename "$REV")
else
  gpu_input REV400
  rev=$REV400
fi
meshes=${MESHES:-fd64 fd106 fd128}
for m in $meshes; do
  case ${m%%_*} in
    fd64 | fd106 | fd128 | [1-9]*x[1-9]*) ;;
    *) gpu_usage "MESHES: unknown mesh $m (fd64, fd106, fd128 or NXxNY, each with an optional _TAG)" ;;
  esac
done
[ -z "${RESUME:-}" ] || [ -d "$RESUME" ] || gpu_usage "RESUME: no folder $RESUME"
runs=${RUNS:-${TMPDIR:-/tmp}/femxdem_mesh_study}
mkdir -p "$runs" || gpu_usage "RUNS: cannot make the folder $runs"
gpu_line name | head -1
for m in $meshes; do
  case ${m%%_*} in
    fd64) geo=(--mesh 8x8) ;;
    fd106) geo=(--msh "$GPU_REPO/meshes/biaxial_fd106.msh") ;;
    fd128) geo=(--mesh 8x16) ;;
    *) geo=(--mesh "${m%%_*}") ;;
  esac
  run=$runs/$m
  rm -rf "$run"
  SECONDS=0
  if [ -n "${RESUME:-}" ] && [ -f "$RESUME/${m}_checkpoint.tgz" ]; then
    # An earlier run's last checkpoint (mesh_study_status.sh packs it): go on from there
    # with the run's own settings; only Newton's controls may change (RESUME_EXTRA).
    mkdir -p "$run/checkpoint" && tar xzf "$RESUME/${m}_checkpoint.tgz" -C "$run/checkpoint"
    echo "=== $m: resuming from $(ls "$run/checkpoint") of an earlier run ===" > "$OUT/$m.log"
    timeout "${LIMIT:-170}" "$femxdem" fem biaxial --resume "$run" ${RESUME_EXTRA:-} >> "$OUT/$m.log" 2>&1
  else
    timeout "${LIMIT:-170}" "$femxdem" fem biaxial "${geo[@]}" --rev "$rev" \
      --tangent "${TANGENT:-auto}" --strain "${STRAIN:-0.012}" --steps "${STEPS:-24}" \
      --inertial "${INERTIAL:-1e-4}" ${EXTRA:-} --out "$run" > "$OUT/$m.log" 2>&1
  fi
  rc=$?
  left=$(( ${LIMIT:-170} - SECONDS ))
  if [ "$rc" != 0 ] && [ -n "${RETRY_TOL:-}" ] && [ "$left" -gt 30 ] &&
     grep -q "however small the step" "$OUT/$m.log"; then
    echo "=== $m: noise floor above the tolerance; resuming with --newton-tol $RETRY_TOL" \
         "for ${left} s ===" | tee -a "$OUT/$m.log"
    timeout "$left" "$femxdem" fem biaxial --resume "$run" --newton-tol "$RETRY_TOL" >> "$OUT/$m.log" 2>&1
    rc=$?
  fi
  echo "$m: exit $rc after $SECONDS s; $(grep -c '^\[axial' "$OUT/$m.log") axial steps"
  tail -3 "$OUT/$m.log"
  mkdir -p "$OUT/$m"
  # A run stopped by the limit has no curve.csv yet: its last checkpoint holds the curve.
  for f in curve.csv newton.csv results.h5 results.xdmf; do
    if [ -f "$run/$f" ]; then cp "$run/$f" "$OUT/$m/"; fi
  done
  cp "$run"/rev_gp*.h5 "$OUT/$m/" 2>/dev/null # the REVs of EXTRA's --save-revs (Fig. 12-13)
  last=$(ls -d "$run"/checkpoint/step_* 2>/dev/null | grep -v '\.part$' | sort | tail -1)
  if [ ! -f "$run/curve.csv" ] && [ -n "$last" ]; then # stopped: the last checkpoint's copies
    for f in curve.csv newton.csv results.h5 results.xdmf; do
      [ -f "$last/$f" ] && cp "$last/$f" "$OUT/$m/"
    done
    echo "$m: stopped; results up to $(basename "$last")"
  fi
done
