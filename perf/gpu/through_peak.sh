#!/usr/bin/env bash
# The paper's section 4 on one GPU: FD106 (meshes/biaxial_fd106.msh) and FD128 (--mesh 8x16)
# with the 400-disc REV rev400_s1 at every Gauss point to eps1 = 3 % with the defaults of
# `femxdem fem biaxial --rev` (docs/validation.md, "FD106 and FD128 with the 400-disc REV"),
# and FD64 (--mesh 8x8) with tighter settings (I = 5e-5, --newton-tol 3e-3, --max-floor
# 1e-2) as the reference of the defaults' band: the three at once on one GPU, each under
# LIMIT seconds (perf/gpu/mesh_study.sh), watched and packed by mesh_study_status.sh into
# $OUT/<mesh>.tgz (log, curve, newton.csv, results, the REVs of --save-revs) and, for an
# unfinished run, $OUT/<mesh>_checkpoint.tgz, which RESUME=<folder holding them> continues
# in a later call (with the run's own settings).
# Here: bash scripts/build.sh cuda && NO_MPI=1 bash perf/gpu/stage_pack.sh
# There (carry [".gpu"]): mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry &&
#   LIMIT=480 bash perf/gpu/through_peak.sh
set -u
export LD_LIBRARY_PATH=$PWD/.carry/lib:${LD_LIBRARY_PATH:-}
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT" /tmp/ms_out
lim=${LIMIT:-480}
meshes=${MESHES:-fd106 fd128 fd64_ref}
nvidia-smi --query-gpu=name,memory.total --format=csv,noheader
for m in $meshes; do
  case $m in
    fd106) g=$(seq -s, 0 28 415) x="" i=1e-4 ;; # every 7th element's first REV
    fd128) g=$(seq -s, 0 36 511) x="" i=1e-4 ;;
    fd64_ref) g=0,244 x="--newton-tol 3e-3 --max-floor 1e-2" i=5e-5 ;; # as the CPU FD64 run
    *) echo "unknown mesh $m"; exit 2 ;;
  esac
  (TANGENT=frozen STRAIN=0.03 STEPS=50 INERTIAL=$i MESHES=$m LIMIT=$lim OUT=/tmp/ms_out \
    EXTRA="$x --save-revs $g" RESUME=${RESUME:-} bash perf/gpu/mesh_study.sh > "/tmp/ms_$m.drv" 2>&1 &)
done
# This GPU against the host while the runs go: the coupling tests (Cuda REVs against host).
timeout 120 .carry/bin/femxdem_coupling_tests > "$OUT/coupling_tests.log" 2>&1
echo "coupling tests rc=$?: $(grep -E 'test cases' "$OUT/coupling_tests.log")"
sleep 5
MESHES="$meshes" WAIT=$((lim + 15)) EVERY=60 OUT=$OUT bash perf/gpu/mesh_study_status.sh
cat /tmp/ms_*.drv
