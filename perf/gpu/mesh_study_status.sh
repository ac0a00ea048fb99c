#!/usr/bin/env bash
# Where a running mesh study stands (issue 6), and what it has so far packed: started
# detached, one call of perf/gpu/mesh_study.sh per mesh, e.g.
#   mkdir -p out/gpu/meshes && for m in fd64 fd106 fd128; do (MESHES=$m setsid nohup \
#     bash perf/gpu/mesh_study.sh build/cuda out/gpu/meshes > out/gpu/meshes/$m.driver.log \
#     2>&1 &); done
# the runs go on while this prints each mesh's progress every EVERY seconds and packs its
# results into OUT_DIR/MESH.tgz (run log, curve.csv, newton.csv, results.h5/.xdmf: of the
# finished run, else of its last checkpoint; the REVs of --save-revs), until no run is left
# or WAIT seconds have passed.
#   STUDY_DIR  mesh_study.sh's OUT_DIR (its MESH.log files)
#   OUT_DIR    gets MESH.tgz and, for an unfinished run, MESH_checkpoint.tgz, its last
#              checkpoint, from which mesh_study.sh RESUME=OUT_DIR goes on; may be STUDY_DIR
# Knobs: MESHES ("fd64 fd106 fd128"), RUNS (mesh_study.sh's; default
# $TMPDIR/femxdem_mesh_study, /tmp without TMPDIR), WAIT (seconds to watch before packing
# for the last time, 0), EVERY (seconds between progress prints and packs, 60), PACK (1),
# CHECKPOINT (1: also MESH_checkpoint.tgz).
#   WAIT=600 bash perf/gpu/mesh_study_status.sh out/gpu/meshes out/gpu/meshes
set -u
GPU_ARGS="STUDY_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
case "${1:-}" in -h | --help) gpu_help ;; esac
[ $# -ge 1 ] || gpu_usage "missing STUDY_DIR (mesh_study.sh's OUT_DIR)"
[ $# -ge 2 ] || gpu_usage "missing OUT_DIR (the folder for the packs)"
[ $# -le 2 ] || gpu_usage "unexpected argument '$3' (the knobs are environment variables)"
gpu_folder study "$1" STUDY_DIR
gpu_out "$2"
meshes=${MESHES:-fd64 fd106 fd128}
runs=${RUNS:-${TMPDIR:-/tmp}/femxdem_mesh_study}
end=$((SECONDS + ${WAIT:-0}))
pack() {
  [ "${PACK:-1}" = 1 ] || return 0
  for m in $meshes; do
    run=$runs/$m
    [ -d "$run" ] || continue
    src=$run
    if [ ! -f "$run/curve.csv" ]; then
      last=$(ls -d "$run"/checkpoint/step_* 2>/dev/null | grep -v '\.part$' | sort | tail -1)
      [ -n "$last" ] && src=$last
    fi
    files=()
    for f in curve.csv newton.csv results.h5 results.xdmf; do [ -f "$src/$f" ] && files+=("$src/$f"); done
    for f in "$run"/rev_gp*.h5; do [ -f "$f" ] && files+=("$f"); done # --save-revs (Fig. 12-13)
    tar czf "$OUT/$m.tgz" --transform 's,.*/,,' "${files[@]}" "$study/$m.log" 2> /dev/null
    echo "$m: packed $(basename "$src") ($(du -h "$OUT/$m.tgz" | cut -f1))"
    # The unfinished run's last checkpoint, for a later run to resume (mesh_study.sh
    # RESUME); a few MB gzipped (the HDF5 files hold padded, mostly empty slot arrays).
    if [ "$src" != "$run" ] && [ "${CHECKPOINT:-1}" = 1 ]; then
      tar czf "$OUT/${m}_checkpoint.tgz" -C "$run/checkpoint" "$(basename "$src")"
      echo "$m: checkpoint $(basename "$src") ($(du -h "$OUT/${m}_checkpoint.tgz" | cut -f1))"
    elif [ -f "$run/curve.csv" ]; then
      rm -f "$OUT/${m}_checkpoint.tgz" # finished: nothing to resume
    fi
  done
}
while :; do
  date +%T
  for m in $meshes; do
    log=$study/$m.log
    if [ -f "$log" ]; then
      echo "$m: $(grep -c '^\[axial' "$log") axial steps; $(grep '^\[' "$log" | tail -1 | cut -c1-150)"
    else
      echo "$m: no log yet"
    fi
  done
  gpu_line utilization.gpu,memory.used
  pack # OUT_DIR holds the latest, should this be cut short
  running=$(pgrep -fc -- "fem biaxial.* $runs/" || true)
  [ "$running" = 0 ] && { echo "no run in progress"; break; }
  [ $SECONDS -ge $end ] && break
  sleep $(( ${EVERY:-60} < end - SECONDS ? ${EVERY:-60} : end - SECONDS ))
done
