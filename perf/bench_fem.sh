#!/usr/bin/env bash
# perf/ benchmark 2 on the CPU: the REV evaluations of coupled steps (femxdem bench fem),
# particle-steps per second while advancing and over the steps, and the share of the frozen
# tangents, for REVs of 100 and 400 discs (rev prepare --seed 1) on 1 and 2 threads.
# RUNS passes (default 3) of the whole sweep, the configurations alternating within a
# pass; each row the median of its passes, every pass in the CSV's `runs`.
#   perf/bench_fem.sh [femxdem] [out.csv]
# Knobs: POINTS (REVs, default 64), STEPS (2), ITERATIONS (8: a pre-peak step's Newton
# iterations with the defaults, docs/validation.md), TANGENT_UPDATE (iteration: a tangent
# with every evaluation but a step's last, the table of docs/performance.md; attempt: with
# its first only, fem biaxial's default with --rev), RUNS.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exe=${1:-build/release/apps/femxdem}
csv=${2:-perf/data/bench_fem_cpu.csv}
mkdir -p out/bench "$(dirname "$csv")"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
for n in 100 400; do
  [ -f out/bench/rev$n.h5 ] ||
    "$exe" rev prepare --particles $n --seed 1 --out out/bench/rev$n.h5 --threads 1 > /dev/null
done
machine="$(nproc) cores $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //; s/,/ /g')"
raw=$(mktemp)
for run in $(seq 1 "${RUNS:-3}"); do
  for cfg in "100 1" "400 1" "100 2" "400 2"; do
    set -- $cfg
    out=$(OMP_NUM_THREADS=$2 "$exe" bench fem --rev out/bench/rev$1.h5 --points "${POINTS:-64}" \
            --steps "${STEPS:-2}" --iterations "${ITERATIONS:-8}" \
            --tangent-update "${TANGENT_UPDATE:-iteration}" --threads "$2")
    adv=$(sed -n 's/^advance_particle_steps_per_s=//p' <<< "$out")
    all=$(sed -n 's/^particle_steps_per_s=//p' <<< "$out")
    fixed=$(sed -n 's/^fixed_fraction=//p' <<< "$out")
    echo "pass $run: $1 discs, $2 threads: advancing $adv, over the steps $all, fixed $fixed"
    echo "$1,$2,$adv,$all,$fixed" >> "$raw"
  done
done
/usr/bin/python3 - "$raw" "$csv" "$machine" "${POINTS:-64}" <<'PY'
import statistics, sys
raw, csv, machine, points = sys.argv[1:]
rows = {}
for line in open(raw):
    n, t, adv, allr, fixed = line.strip().split(",")
    rows.setdefault((int(n), int(t)), []).append((float(adv), float(allr), float(fixed)))
with open(csv, "w") as f:
    f.write(f"# femxdem bench fem, {points} REVs, {machine}; medians of the passes in runs\n")
    f.write("discs,threads,advance_particle_steps_per_s,particle_steps_per_s,fixed_fraction,runs\n")
    for (n, t), v in sorted(rows.items()):
        med = [statistics.median(x[i] for x in v) for i in range(3)]
        runs = " ".join(f"{x[1]:.3e}" for x in v)
        f.write(f"{n},{t},{med[0]:.4e},{med[1]:.4e},{med[2]:.3f},{runs}\n")
        print(f"{n} discs, {t} threads: {med[0]:.3e} advancing, {med[1]:.3e} over the steps, "
              f"fixed part {100 * med[2]:.0f} %")
print(f"wrote {csv}")
PY
rm -f "$raw"
