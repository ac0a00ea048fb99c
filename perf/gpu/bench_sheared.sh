# Sourced by the device scripts (kernel_profile.sh, skin_scan.sh, session_scan.sh): the one
# benchmark they all time, 4096 (BATCH) sheared 400-disc REVs, 500 steps, median of 3 runs
# after a warm-up, on one line: "particle_steps_per_s=..." or the error.
#   bench_sheared BINARY PRECISION [more femxdem bench rev options, e.g. --skin 0.1]
bench_sheared() {
  local bin=$1 prec=$2
  shift 2
  timeout 60 "$bin" bench rev --rev .carry/sheared400.h5 --batch "${BATCH:-4096}" --steps 500 \
    --repeats 3 --precision "$prec" "$@" 2>&1 | grep -E "particle_steps|rror" | tr '\n' ' '
}
