# shellcheck shell=bash
# The part the scripts of perf/gpu/ share: sourced by them, not run. A script sets GPU_ARGS
# (its arguments, for the usage line), sources this file, then calls what it needs:
#   gpu_args "$@"          BIN_DIR OUT_DIR: checks both, makes OUT_DIR, sets BIN_DIR and OUT
#                          (absolute) and LD_LIBRARY_PATH; -h or --help prints the header
#   gpu_program VAR NAME.. VAR = the path of the first program NAME found for BIN_DIR
#   gpu_input VAR          VAR = the REV file that REV400, SHEARED400, REV100 or REV100_S2 names, checked
#   gpu_folder VAR DIR NAME  VAR = DIR made absolute; the usage line naming NAME if no folder
#   gpu_usage [MESSAGE]    the usage line and MESSAGE on stderr, exit 2
#   gpu_line [FIELDS]      nvidia-smi's line on the GPUs (FIELDS of --query-gpu), or "no nvidia-smi"
#   gpu_tool NAME          the path of a CUDA tool (ncu, compute-sanitizer, cuobjdump, nvdisasm)
#                          on PATH, in CUDA_HOME/bin or in /usr/local/cuda*/bin; empty if none
#   bench_sheared BINARY PRECISION [more femxdem bench rev options, e.g. --skin 0.1]
#                          the benchmark the timing scripts share: BATCH (4096) sheared 400-disc
#                          REVs (SHEARED400), 500 steps, median of 3 runs after a warm-up, on
#                          one line: "particle_steps_per_s=..." or the error
#
# BIN_DIR holds a Cuda build's programs: femxdem, femxdem_dem_tests, femxdem_coupling_tests
# (and femxdem-mpi, the Cuda+MPI build, in a packed build). Each program is looked for in
# BIN_DIR, then where a build tree keeps it: BIN_DIR/apps, BIN_DIR/tests/dem,
# BIN_DIR/tests/coupling (BIN_DIR = build/cuda), and the same folders beside BIN_DIR
# (BIN_DIR = build/cuda/apps). A packed build (perf/gpu/pack.sh) has its programs in bin/,
# their libraries in lib/ beside it, which goes first on LD_LIBRARY_PATH, and its REV files
# at its top.
#
# REV files, from environment variables; unset, the file of that name at the top of a packed
# build (beside BIN_DIR), else the one in out/ of this checkout:
#   REV400      the 400-disc REV rev400_s1 (rev400_s1.h5, out/prep/rev400_s1.h5):
#                 femxdem rev prepare --particles 400 --seed 1 --out out/prep/rev400_s1.h5
#   SHEARED400  the sheared bench state: rev400_s1 after a biaxial compression to 2 %
#               (sheared400.h5, out/bench/sheared400.h5; docs/performance.md):
#                 femxdem dem biaxial --rev out/prep/rev400_s1.h5 --strain 0.02 --inertial 1e-4 \
#                   --csv out/bench/sheared400.csv --out out/bench/sheared400.h5
#   REV100      the demo's 100-disc REV (rev.h5, out/demo/rev.h5):
#                 femxdem rev prepare --particles 100 --seed 1 --out out/demo/rev.h5
#   REV100_S2   the 100-disc REV of seed 2, the brittle one (rev100_s2.h5, out/prep/rev100_s2.h5):
#                 femxdem rev prepare --particles 100 --seed 2 --out out/prep/rev100_s2.h5
# OpenMP: OMP_PROC_BIND=false and OMP_WAIT_POLICY=passive unless they are set.

GPU_HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
GPU_REPO=$(cd "$GPU_HERE/../.." && pwd)
GPU_SCRIPT=$(basename "$0")
export OMP_PROC_BIND=${OMP_PROC_BIND:-false} OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}

gpu_usage() {
  echo "usage: bash perf/gpu/$GPU_SCRIPT ${GPU_ARGS:-BIN_DIR OUT_DIR}   (-h: what it does, its knobs)" >&2
  [ $# -eq 0 ] || echo "$GPU_SCRIPT: $*" >&2
  exit 2
}

gpu_help() { # the calling script's header comment
  sed -n '2,/^[^#]/ { /^#/ { s/^# \{0,1\}//; p } }' "$0"
  exit 0
}

gpu_out() { # gpu_out DIR: OUT = DIR, made, absolute
  [ -n "$1" ] || gpu_usage "missing OUT_DIR"
  mkdir -p "$1" 2> /dev/null || gpu_usage "OUT_DIR: cannot make the folder $1"
  OUT=$(cd "$1" && pwd)
}

gpu_folder() { # gpu_folder VAR DIR NAME: VAR = DIR, absolute; NAME in the error if none
  [ -d "$2" ] || gpu_usage "$3: no folder $2"
  printf -v "$1" %s "$(cd "$2" && pwd)"
}

gpu_args() {
  case "${1:-}" in -h | --help) gpu_help ;; esac
  [ $# -ge 1 ] || gpu_usage "missing BIN_DIR (the Cuda build's programs: a packed build's bin/, or a build tree such as build/cuda)"
  [ $# -ge 2 ] || gpu_usage "missing OUT_DIR (the folder for what it writes)"
  [ $# -le 2 ] || gpu_usage "unexpected argument '$3' (the knobs are environment variables)"
  gpu_folder BIN_DIR "$1" BIN_DIR
  gpu_out "$2"
  if [ -d "$(dirname "$BIN_DIR")/lib" ]; then
    export LD_LIBRARY_PATH=$(dirname "$BIN_DIR")/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
  fi
}

gpu_program() { # gpu_program VAR NAME...: the first NAME found, in the order of the NAMEs
  local var=$1 name dir names
  shift
  for name in "$@"; do
    for dir in "$BIN_DIR" "$BIN_DIR/apps" "$BIN_DIR/tests/dem" "$BIN_DIR/tests/coupling" \
      "$BIN_DIR/../apps" "$BIN_DIR/../tests/dem" "$BIN_DIR/../tests/coupling"; do
      if [ -f "$dir/$name" ] && [ -x "$dir/$name" ]; then
        printf -v "$var" %s "$(cd "$dir" && pwd)/$name"
        return 0
      fi
    done
  done
  names=$*
  gpu_usage "BIN_DIR: no program ${names// / or } in $BIN_DIR, nor in its apps/, tests/dem/, tests/coupling/ or those beside it"
}

gpu_input() { # gpu_input VAR (REV400, SHEARED400, REV100 or REV100_S2)
  local var=$1 name fallback how file
  case "$var" in
    REV400) name=rev400_s1.h5 fallback=out/prep/rev400_s1.h5
      how="femxdem rev prepare --particles 400 --seed 1 --out FILE" ;;
    SHEARED400) name=sheared400.h5 fallback=out/bench/sheared400.h5
      how="femxdem dem biaxial --rev REV400 --strain 0.02 --inertial 1e-4 --csv C.csv --out FILE" ;;
    REV100) name=rev.h5 fallback=out/demo/rev.h5
      how="femxdem rev prepare --particles 100 --seed 1 --out FILE" ;;
    REV100_S2) name=rev100_s2.h5 fallback=out/prep/rev100_s2.h5
      how="femxdem rev prepare --particles 100 --seed 2 --out FILE" ;;
    *) echo "gpu_input: unknown input $var" >&2; exit 2 ;;
  esac
  file=${!var:-}
  if [ -z "$file" ]; then
    file=$GPU_REPO/$fallback
    [ -f "$(dirname "$BIN_DIR")/$name" ] && file=$(dirname "$BIN_DIR")/$name
  fi
  [ -f "$file" ] || gpu_usage "$var: no file $file (set $var=FILE; make it by $how)"
  printf -v "$var" %s "$(cd "$(dirname "$file")" && pwd)/$(basename "$file")"
  export "${var?}"
}

gpu_line() {
  if command -v nvidia-smi > /dev/null; then
    nvidia-smi --query-gpu="${1:-name,driver_version,memory.total,clocks.max.sm}" --format=csv,noheader ||
      echo "nvidia-smi failed"
  else
    echo "no nvidia-smi"
  fi
}

gpu_tool() {
  local t
  for t in "$(command -v "$1")" ${CUDA_HOME:+"$CUDA_HOME/bin/$1"} /usr/local/cuda/bin/"$1" \
    /usr/local/cuda*/bin/"$1" /opt/nvidia/nsight-compute/*/"$1"; do
    if [ -n "$t" ] && [ -x "$t" ]; then
      echo "$t"
      return 0
    fi
  done
}

bench_sheared() {
  local bin=$1 prec=$2
  shift 2
  timeout 60 "$bin" bench rev --rev "$SHEARED400" --batch "${BATCH:-4096}" --steps 500 \
    --repeats 3 --precision "$prec" "$@" 2>&1 | grep -E "particle_steps|rror" | tr '\n' ' '
}
