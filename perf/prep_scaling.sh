#!/usr/bin/env bash
# Cost of `femxdem rev prepare` and of `femxdem dem biaxial` against the number of discs N
# (issue 3: "preparation and the test must scale near linearly in N; show it").
# Usage: perf/prep_scaling.sh FEMXDEM [OUTDIR]   (OUTDIR, for the REVs and logs: default out/prep_scaling)
# Environment: SIZES (default "400 1600 6400"), SEEDS (default "1 2 3"; sizes above 1600 use
# the first seed only unless BIG_SEEDS says otherwise), LEGACY=1 also prepares with the old
# protocol (--compaction-band 0 --compaction-tol 0: servo gain tied to the wave transit of
# the cell, frictionless relaxation to the final tolerances) for the
# sizes in LEGACY_SIZES (default "400 1600"; 6400 takes ~12 min that way).
# Writes perf/data/prep_scaling.csv: N,seed,protocol,stage,steps,seconds,particle_steps_per_s
# (stage: compaction, relaxation, cohesion, prepare = their sum, biaxial = compression to
# eps1 = 0.2 %), then draws perf/prep_scaling.png with perf/plot_prep_scaling.py. One thread
# (a single REV is one team); DEM steps are deterministic for a seed, seconds are not.
set -euo pipefail
exe=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
out=${2:-$here/../out/prep_scaling}
csv=$here/data/prep_scaling.csv
sizes=${SIZES:-400 1600 6400}
seeds=${SEEDS:-1 2 3}
big_seeds=${BIG_SEEDS:-${seeds%% *}}
protocols="new"
[ "${LEGACY:-0}" = 1 ] && protocols="new legacy"
mkdir -p "$out"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
# APPEND=1 adds rows to an existing CSV (e.g. SIZES=22500 APPEND=1 after a first run).
[ "${APPEND:-0}" = 1 ] && [ -f "$csv" ] ||
  echo "N,seed,protocol,stage,steps,seconds,particle_steps_per_s" > "$csv"
row() { # N seed protocol stage steps seconds
  awk -v n="$1" -v s="$2" -v p="$3" -v st="$4" -v k="$5" -v t="$6" \
    'BEGIN { printf "%d,%d,%s,%s,%d,%.3f,%.4g\n", n, s, p, st, k, t, (t > 0 ? n * k / t : 0) }' >> "$csv"
}
for n in $sizes; do
  ss=$seeds; [ "$n" -gt 1600 ] && ss=$big_seeds
  for s in $ss; do
    for proto in $protocols; do
      [ "$proto" = legacy ] && [[ " ${LEGACY_SIZES:-400 1600} " != *" $n "* ]] && continue
      band=(); [ "$proto" = legacy ] && band=(--compaction-band 0 --compaction-tol 0)
      tag=p${n}_s${s}_$proto
      echo "+ rev prepare --particles $n --seed $s ${band[*]:-}" >&2
      "$exe" rev prepare --particles "$n" --seed "$s" "${band[@]}" --threads 1 \
        --out "$out/$tag.h5" > "$out/$tag.log"
      tot_k=0; tot_t=0
      for st in compaction relaxation cohesion; do
        case $st in compaction) pat="stage 1a";; relaxation) pat="stage 1b";; cohesion) pat="stage 2 ";; esac
        line=$(grep "$pat" "$out/$tag.log")
        k=$(sed -E 's/.*: ([0-9]+) steps, ([0-9.]+) s/\1/' <<< "$line")
        t=$(sed -E 's/.*: ([0-9]+) steps, ([0-9.]+) s/\2/' <<< "$line")
        row "$n" "$s" "$proto" "$st" "$k" "$t"
        tot_k=$((tot_k + k)); tot_t=$(awk -v a="$tot_t" -v b="$t" 'BEGIN { print a + b }')
      done
      row "$n" "$s" "$proto" prepare "$tot_k" "$tot_t"
    done
    # The test: constant strain rate, so its steps per unit strain should not depend on N.
    echo "+ dem biaxial --rev $out/p${n}_s${s}_new.h5 --strain 0.002" >&2
    "$exe" dem biaxial --rev "$out/p${n}_s${s}_new.h5" --mode compression --strain 0.002 \
      --point-every 2e-4 --threads 1 --csv "$out/b${n}_s$s.csv" --out "$out/b${n}_s$s.h5" \
      > "$out/b${n}_s$s.log"
    line=$(grep "DEM steps" "$out/b${n}_s$s.log")
    k=$(sed -E 's/.* ([0-9]+) DEM steps, ([0-9.]+) s .*/\1/' <<< "$line")
    t=$(sed -E 's/.* ([0-9]+) DEM steps, ([0-9.]+) s .*/\2/' <<< "$line")
    row "$n" "$s" new biaxial "$k" "$t"
  done
done
echo "wrote $csv" >&2
/usr/bin/python3 "$here/plot_prep_scaling.py" "$csv" "$here/prep_scaling.png"
