#!/usr/bin/env bash
# Newton strategies of a coupled run, side by side: the same fem biaxial problem once per
# variant, JOBS at a time, each under a time limit, then perf/newton_strategies.py prints the
# table of docs/validation.md ("Through the peak") and draws its charts.
#   perf/newton_strategies.sh OUTDIR "COMMON OPTIONS" NAME="OPTIONS" [NAME="OPTIONS" ...]
# e.g. perf/newton_strategies.sh runs/2x4 "--mesh 2x4 --rev rev.h5 --strain 0.03" \
#        default="" old="--rev-iterates restart --quasi-newton none --noise-factor 0"
# JOBS (default 2), THREADS per run (default 1), LIMIT seconds per run (default 3600).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exe=${FEMXDEM:-$root/build/release/apps/femxdem}
out=$1 common=$2
shift 2
mkdir -p "$out"
export OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
jobs=${JOBS:-2} threads=${THREADS:-1} limit=${LIMIT:-3600}
for spec in "$@"; do
  name=${spec%%=*} opts=${spec#*=}
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 2; done
  (
    start=$(date +%s)
    # shellcheck disable=SC2086 # the option strings are word lists
    timeout "$limit" "$exe" fem biaxial $common $opts --threads "$threads" --out "$out/$name" \
      --overwrite >"$out/$name.log" 2>&1 || echo "exit $?" >>"$out/$name.log"
    echo "wall_seconds $(($(date +%s) - start))" >>"$out/$name.log"
  ) &
done
wait
/usr/bin/python3 "$root/perf/newton_strategies.py" "$out"
