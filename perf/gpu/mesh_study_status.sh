#!/usr/bin/env bash
# The mesh study on the device machine while it runs detached (issue 6): started by
#   for m in fd64 fd106 fd128; do (MESHES=$m OUT=/tmp/ms_out setsid nohup bash perf/gpu/mesh_study.sh > /tmp/ms_$m.drv 2>&1 &); done
# it goes on between device-tool calls while the machine stays warm. This prints where each
# mesh stands and packs what it has so far into $OUT/<mesh>.tgz (run log, curve.csv,
# newton.csv, results.h5/.xdmf: of the finished run, or else of its last checkpoint).
# Knobs: MESHES ("fd64 fd106 fd128"), WAIT (seconds to watch before packing, 0),
# EVERY (seconds between progress prints and packs, 60), PACK (1), CHECKPOINT (1: also
# $OUT/<mesh>_checkpoint.tgz, the last checkpoint of an unfinished run).
set -u
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
meshes=${MESHES:-fd64 fd106 fd128}
end=$((SECONDS + ${WAIT:-0}))
pack() {
  [ "${PACK:-1}" = 1 ] || return 0
  for m in $meshes; do
    run=/tmp/mesh_study_$m
    [ -d "$run" ] || continue
    src=$run
    if [ ! -f "$run/curve.csv" ]; then
      last=$(ls -d "$run"/checkpoint/step_* 2>/dev/null | grep -v '\.part$' | sort | tail -1)
      [ -n "$last" ] && src=$last
    fi
    files=()
    for f in curve.csv newton.csv results.h5 results.xdmf; do [ -f "$src/$f" ] && files+=("$src/$f"); done
    for f in "$run"/rev_gp*.h5; do [ -f "$f" ] && files+=("$f"); done # --save-revs (Fig. 12-13)
    tar czf "$OUT/$m.tgz" --transform 's,.*/,,' "${files[@]}" /tmp/ms_out/$m.log 2>/dev/null
    echo "$m: packed $(basename "$src") ($(du -h "$OUT/$m.tgz" | cut -f1))"
    # The unfinished run's last checkpoint, for a later session to resume (mesh_study.sh
    # RESUME); a few MB gzipped (the HDF5 files hold padded, mostly empty slot arrays).
    if [ "$src" != "$run" ] && [ "${CHECKPOINT:-1}" = 1 ]; then
      tar czf "$OUT/${m}_checkpoint.tgz" -C "$run/checkpoint" "$(basename "$src")"
      echo "$m: checkpoint $(basename "$src") ($(du -h "$OUT/${m}_checkpoint.tgz" | cut -f1))"
    fi
  done
}
while :; do
  date +%T
  for m in $meshes; do
    log=/tmp/ms_out/$m.log
    if [ -f "$log" ]; then
      echo "$m: $(grep -c '^\[axial' "$log") axial steps; $(grep '^\[' "$log" | tail -1 | cut -c1-150)"
    else
      echo "$m: no log yet"
    fi
  done
  nvidia-smi --query-gpu=utilization.gpu,memory.used --format=csv,noheader
  pack # $OUT holds the latest, should the call be cut short
  running=$(pgrep -fc 'femxdem fem biaxial' || true)
  [ "$running" = 0 ] && { echo "no run in progress"; break; }
  [ $SECONDS -ge $end ] && break
  sleep $(( ${EVERY:-60} < end - SECONDS ? ${EVERY:-60} : end - SECONDS ))
done
