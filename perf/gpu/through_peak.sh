#!/usr/bin/env bash
# The paper's section 4 on one GPU: FD106 (meshes/biaxial_fd106.msh) and FD128 (--mesh 8x16)
# with the 400-disc REV rev400_s1 at every Gauss point to eps1 = 3 % with the defaults of
# `femxdem fem biaxial --rev` (docs/validation.md, "Not run yet"), and FD64 (--mesh 8x8)
# with the settings of the 100-disc reference there (I = 5e-5, REV equilibrium 3e-5; a
# tighter Newton fails at the REVs' floor) as the reference of the defaults' band, for the
# CPU run of docs/validation.md, "FD64 with the 400-disc REV": the three at once on the one
# GPU, each a detached perf/gpu/mesh_study.sh under LIMIT seconds, while the coupling tests
# check this GPU against the host; then perf/gpu/mesh_study_status.sh watches them and packs
# what each has. Two more runs to name in MESHES: fd64 (FD64 with the defaults and the
# 400-disc REV, the run that fd64_ref is the reference of) and fd106_s2 (FD106 with the
# defaults and the 100-disc REV of seed 2, REV100_S2 of common.sh, from zero: the run of
# docs/validation.md that needed the acceptance of unjammed REVs).
#   BIN_DIR  the Cuda build's programs (femxdem, femxdem_coupling_tests; perf/gpu/common.sh)
#   OUT_DIR  gets, per mesh, MESH.log (the run's log), MESH/ (mesh_study.sh's copies),
#            MESH.driver.log (mesh_study.sh's own output), MESH.tgz (log, curve, newton.csv,
#            results, the REVs of --save-revs) and, for an unfinished run,
#            MESH_checkpoint.tgz, which RESUME=FOLDER (a folder holding them) continues
#            later with the run's own settings; coupling_tests.log
# Knobs: REV400 (the 400-disc REV, common.sh), REV100_S2 (for fd106_s2), LIMIT (seconds per
# run, 480), MESHES ("fd106 fd128 fd64_ref"; also fd64, fd106_s2), EXTRA (more fem biaxial
# options for every run, e.g. "--predictor extrapolate"), SERIAL (1: one run after the other,
# each alone on the GPU, the wall times to quote, then the coupling tests; else all at once,
# the coupling tests beside them), RESUME, RUNS (the runs' folders, as mesh_study.sh's).
#   LIMIT=480 bash perf/gpu/through_peak.sh build/cuda out/gpu/peak
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem
gpu_program coupling_tests femxdem_coupling_tests
gpu_input REV400
lim=${LIMIT:-480}
meshes=${MESHES:-fd106 fd128 fd64_ref}
for m in $meshes; do
  case $m in
    fd106 | fd128 | fd64_ref | fd64) ;;
    fd106_s2) gpu_input REV100_S2 ;;
    *) gpu_usage "MESHES: unknown mesh $m (fd106, fd128, fd64_ref, fd64, fd106_s2)" ;;
  esac
done
[ -z "${RESUME:-}" ] || [ -d "$RESUME" ] || gpu_usage "RESUME: no folder $RESUME"
gpu_line name,memory.total
serial=${SERIAL:-0}
coupling() { # this GPU against the host: the coupling tests (Cuda REVs against host)
  timeout 120 "$coupling_tests" > "$OUT/coupling_tests.log" 2>&1
  echo "coupling tests rc=$?: $(grep -E 'test cases' "$OUT/coupling_tests.log")"
}
for m in $meshes; do
  case $m in
    fd106 | fd106_s2) g=$(seq -s, 0 28 415) x="" i=1e-4 ;; # every 7th element's first REV
    fd128) g=$(seq -s, 0 36 511) x="" i=1e-4 ;;
    fd64) g=0,244 x="" i=1e-4 ;;
    fd64_ref) g=0,244 x="--tol-unbalanced 3e-5 --tol-stress 3e-5" i=5e-5 ;; # as the CPU FD64 run
  esac
  r=""
  [ "$m" != fd106_s2 ] || r=$REV100_S2
  study() {
    REV=$r TANGENT=frozen STRAIN=0.03 STEPS=50 INERTIAL=$i MESHES=$m LIMIT=$lim \
      EXTRA="${EXTRA:-} $x --save-revs $g" RESUME=${RESUME:-} \
      bash "$GPU_HERE/mesh_study.sh" "$BIN_DIR" "$OUT" > "$OUT/$m.driver.log" 2>&1
  }
  if [ "$serial" = 1 ]; then
    study
    grep -E "^$m: exit" "$OUT/$m.driver.log"
  else
    (study &)
  fi
done
if [ "$serial" = 1 ]; then
  MESHES="$meshes" WAIT=0 bash "$GPU_HERE/mesh_study_status.sh" "$OUT" "$OUT"
  coupling
else
  coupling # while the runs go
  sleep 5
  MESHES="$meshes" WAIT=$((lim + 15)) EVERY=60 bash "$GPU_HERE/mesh_study_status.sh" "$OUT" "$OUT"
fi
for m in $meshes; do cat "$OUT/$m.driver.log"; done
