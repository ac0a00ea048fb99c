#!/usr/bin/env bash
# The paper's section 4 on one GPU: FD106 (meshes/biaxial_fd106.msh) and FD128 (--mesh 8x16)
# with the 400-disc REV rev400_s1 at every Gauss point to eps1 = 3 % with the defaults of
# `femxdem fem biaxial --rev` (docs/validation.md, "Not run yet"), and FD64 (--mesh 8x8)
# with the settings of the 100-disc reference there (I = 5e-5, REV equilibrium 3e-5; a
# tighter Newton fails at the REVs' floor) as the reference of the defaults' band, for the
# CPU run of docs/validation.md, "FD64 with the 400-disc REV": the three at once, each under
# LIMIT seconds (perf/gpu/mesh_study.sh), watched and packed by mesh_study_status.sh into
# $OUT/<mesh>.tgz (log, curve, newton.csv, results, the REVs of --save-revs) and, for an
# unfinished run, $OUT/<mesh>_checkpoint.tgz, which RESUME=<folder holding them> continues
# later (with the run's own settings).
#   bash scripts/build.sh cuda && LIMIT=480 OUT=DIR bash perf/gpu/through_peak.sh
# BIN: the Cuda femxdem (build/cuda/apps/femxdem), TESTS: its coupling test program
# (build/cuda/tests/coupling/femxdem_coupling_tests), REV: the 400-disc REV
# (`femxdem rev prepare --particles 400 --seed 1`, out/prep/rev400_s1.h5).
set -u
export BIN=${BIN:-build/cuda/apps/femxdem} REV=${REV:-out/prep/rev400_s1.h5}
tests=${TESTS:-build/cuda/tests/coupling/femxdem_coupling_tests}
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT" /tmp/ms_out
lim=${LIMIT:-480}
meshes=${MESHES:-fd106 fd128 fd64_ref}
nvidia-smi --query-gpu=name,memory.total --format=csv,noheader
for m in $meshes; do
  case $m in
    fd106) g=$(seq -s, 0 28 415) x="" i=1e-4 ;; # every 7th element's first REV
    fd128) g=$(seq -s, 0 36 511) x="" i=1e-4 ;;
    fd64_ref) g=0,244 x="--tol-unbalanced 3e-5 --tol-stress 3e-5" i=5e-5 ;; # as the CPU FD64 run
    *) echo "unknown mesh $m"; exit 2 ;;
  esac
  (TANGENT=frozen STRAIN=0.03 STEPS=50 INERTIAL=$i MESHES=$m LIMIT=$lim OUT=/tmp/ms_out \
    EXTRA="$x --save-revs $g" RESUME=${RESUME:-} bash perf/gpu/mesh_study.sh > "/tmp/ms_$m.drv" 2>&1 &)
done
# This GPU against the host while the runs go: the coupling tests (Cuda REVs against host).
timeout 120 "$tests" > "$OUT/coupling_tests.log" 2>&1
echo "coupling tests rc=$?: $(grep -E 'test cases' "$OUT/coupling_tests.log")"
sleep 5
MESHES="$meshes" WAIT=$((lim + 15)) EVERY=60 OUT=$OUT bash perf/gpu/mesh_study_status.sh
cat /tmp/ms_*.drv
