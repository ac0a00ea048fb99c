#!/usr/bin/env bash
# The mesh study of issue 6 on the device machine: the coupled biaxial test on the paper's
# FD64 (--mesh 8x8), FD106 (meshes/biaxial_fd106.msh) and FD128 (--mesh 8x16) meshes, every
# Gauss point with the 400-disc REV rev400_s1 (4 Gauss points per Q8 element: 256, 416 and
# 512 REVs), on the Cuda build, one after the other, each under its own time limit.
# Here: bash scripts/build.sh cuda && bash scripts/build.sh cuda-mpi && bash perf/gpu/stage_pack.sh
# There (device tool, carry [".gpu"]): mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry &&
#   bash perf/gpu/mesh_study.sh   (or detached, watched by perf/gpu/mesh_study_status.sh)
# Knobs: MESHES ("fd64 fd106 fd128"), STRAIN (0.012), STEPS (24), INERTIAL (1e-4: the
# paper's quasi-static bound), TANGENT (auto), LIMIT (seconds per mesh, 170).
# REV (.carry/rev400_s1.h5), BIN (.carry/bin/femxdem).
# EXTRA: more fem biaxial options; "--newton-tol 1e-2" got FD64 and FD128 past the peak
# (docs/validation.md, "Mesh study"), the default 1e-3 stops at the REVs' noise floor before it.
# RETRY_TOL: where Newton stops at the REVs' noise floor ("however small the step"), resume
# once with --newton-tol RETRY_TOL for the time left (unset: no retry); the log says where.
# RESUME: a folder (carried) with <mesh>_checkpoint.tgz of an earlier session, packed by
# perf/gpu/mesh_study_status.sh: that mesh goes on from it (fem biaxial --resume, the run's
# own settings; RESUME_EXTRA: Newton's controls that may change, e.g. "--newton-tol 1e-2").
# The Cuda runs are not bitwise repeatable, so a study longer than one session can only
# be continued this way, not redone.
# Writes $OUT/<mesh>/curve.csv, newton.csv and the run log $OUT/<mesh>.log.
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib:${LD_LIBRARY_PATH:-} OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
bin=${BIN:-.carry/bin/femxdem}
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
nvidia-smi --query-gpu=name --format=csv,noheader | head -1
for m in ${MESHES:-fd64 fd106 fd128}; do
  case ${m%%_*} in # a name may carry a tag: fd64_ref is a second FD64 run (its own EXTRA)
    fd64) geo=(--mesh 8x8) ;;
    fd106) geo=(--msh meshes/biaxial_fd106.msh) ;;
    fd128) geo=(--mesh 8x16) ;;
  esac
  run=/tmp/mesh_study_$m
  rm -rf "$run"
  SECONDS=0
  if [ -n "${RESUME:-}" ] && [ -f "$RESUME/${m}_checkpoint.tgz" ]; then
    # An earlier session's last checkpoint (mesh_study_status.sh packs it): go on from there
    # with the run's own settings; only Newton's controls may change (RESUME_EXTRA).
    mkdir -p "$run/checkpoint" && tar xzf "$RESUME/${m}_checkpoint.tgz" -C "$run/checkpoint"
    echo "=== $m: resuming from $(ls "$run/checkpoint") of an earlier session ===" > "$OUT/$m.log"
    timeout "${LIMIT:-170}" "$bin" fem biaxial --resume "$run" ${RESUME_EXTRA:-} >> "$OUT/$m.log" 2>&1
  else
    timeout "${LIMIT:-170}" "$bin" fem biaxial "${geo[@]}" --rev "${REV:-.carry/rev400_s1.h5}" \
      --tangent "${TANGENT:-auto}" --strain "${STRAIN:-0.012}" --steps "${STEPS:-24}" \
      --inertial "${INERTIAL:-1e-4}" ${EXTRA:-} --out "$run" > "$OUT/$m.log" 2>&1
  fi
  rc=$?
  left=$(( ${LIMIT:-170} - SECONDS ))
  if [ "$rc" != 0 ] && [ -n "${RETRY_TOL:-}" ] && [ "$left" -gt 30 ] &&
     grep -q "however small the step" "$OUT/$m.log"; then
    echo "=== $m: noise floor above the tolerance; resuming with --newton-tol $RETRY_TOL" \
         "for ${left} s ===" | tee -a "$OUT/$m.log"
    timeout "$left" "$bin" fem biaxial --resume "$run" --newton-tol "$RETRY_TOL" >> "$OUT/$m.log" 2>&1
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
