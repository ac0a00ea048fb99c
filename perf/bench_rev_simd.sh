#!/usr/bin/env bash
# perf/ benchmark 1 on the CPU, sheared state (issue 7): particle-steps per second of
# batches of the 400-disc REV after a biaxial compression to 2 % (bench rev --state
# sheared), for the scalar loop (--kernel host_simd=0) and the SIMD host pass on 1 and 2
# threads, fp64 and fp32 contacts.
# Each row is the median of 3 timed runs after a warm-up; the configurations alternate
# within a batch size.
#   perf/bench_rev_simd.sh [femxdem] [out.csv]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exe=${1:-build/release/apps/femxdem}
csv=${2:-perf/data/bench_rev_cpu_sheared.csv}
rev=out/bench/rev400.h5
mkdir -p out/bench "$(dirname "$csv")"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
[ -f "$rev" ] || "$exe" rev prepare --particles 400 --seed 1 --out "$rev" --threads 1 >/dev/null
sheared=out/bench/sheared400.h5
[ -f "$sheared" ] || "$exe" dem biaxial --rev "$rev" --strain 0.02 --inertial 1e-4 \
  --csv out/bench/sheared400.csv --out "$sheared" --threads 1 >/dev/null
# RUNS=k (default 1): the whole sweep k times, one configuration after another within each
# pass, then each row's median over the passes with every pass's value in `runs` (this
# machine is shared: its single-core speed moves between passes).
machine="$(nproc) cores $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //; s/,/ /g')"
raw=$(mktemp)
for run in $(seq 1 "${RUNS:-1}"); do
  for batch in ${BATCHES:-1 8 64}; do
    steps=$(( batch >= 64 ? 1000 : 2000 ))
    for cfg in "1 fp64 1 simd" "1 fp64 0 scalar" "2 fp64 1 simd" "1 fp32 1 simd" "1 fp32 0 scalar" \
      "2 fp32 1 simd"; do
      set -- $cfg
      rate=$(OMP_NUM_THREADS=$1 "$exe" bench rev --rev "$sheared" --kernel host_simd="$3" \
               --batch "$batch" --steps "$steps" --repeats 3 --threads "$1" --precision "$2" |
             sed -n 's/^particle_steps_per_s=//p')
      echo "pass $run: threads $1, batch $batch, $2 $4: $rate"
      echo "$1,$batch,$steps,$2,$4,$rate" >> "$raw"
    done
  done
done
/usr/bin/python3 - "$raw" "$csv" "$machine" <<'PY'
import statistics, sys
raw, out, machine = sys.argv[1:]
rows = {}
for line in open(raw):
    threads, batch, steps, precision, path, rate = line.strip().split(",")
    rows.setdefault((threads, batch, steps, precision, path), []).append(rate)
with open(out, "w") as f:
    f.write("backend,threads,batch,particles,steps,state,precision,path,particle_steps_per_s,machine,runs\n")
    for (threads, batch, steps, precision, path), rates in rows.items():
        values = [float(r) for r in rates if r]
        median = f"{statistics.median(values):.4e}" if values else ""
        f.write(f"OpenMP,{threads},{batch},400,{steps},sheared,{precision},{path},{median},{machine},"
                + ";".join(f"{float(r):.3e}" if r else "" for r in rates) + "\n")
PY
rm -f "$raw"
cat "$csv"
