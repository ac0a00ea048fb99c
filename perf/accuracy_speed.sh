#!/usr/bin/env bash
# Accuracy against speed of the pure-DEM biaxial test (issue 7 chart): the 400-disc REV
# rev400_s1 compressed to eps1 = 3 % at sigma_xx = sigma0, for several inertial numbers
# (strain rates) and damping coefficients, on one thread. The reference is the slowest run
# (I = 1e-6, damping 0.3). Writes perf/data/accuracy_speed.csv; plot with
# /usr/bin/python3 perf/plot_accuracy_speed.py.
#   perf/accuracy_speed.sh [femxdem] [rev.h5]
# CONFIGS: inertial:damping[:precision] (precision fp64, the default, or fp32 contacts);
# APPEND=1 adds rows to the existing CSV instead of starting it again.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exe=${1:-build/release/apps/femxdem}
rev=${2:-out/prep/rev400_s1.h5}
csv=perf/data/accuracy_speed.csv
tmp=out/accuracy_speed
mkdir -p "$tmp" perf/data
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
[ -f "$rev" ] || "$exe" rev prepare --particles 400 --seed 1 --out "$rev" --threads 1 > /dev/null
[ "${APPEND:-0}" = 1 ] ||
  echo "inertial,damping,steps,seconds,s_per_million_particle_steps,peak_q,peak_eps1,q_at_3pct,max_lateral_error,end,precision" > "$csv"
for cfg in ${CONFIGS:-1e-6:0.3 3e-6:0.3 1e-5:0.3 3e-5:0.3 1e-4:0.3 3e-4:0.3 1e-3:0.3 \
                      1e-5:0.1 1e-5:0.6 1e-4:0.1 1e-4:0.6}; do
  set -- ${cfg//:/ }
  prec=${3:-fp64}
  tag=$1_$2${3:+_$3}
  log=$tmp/run_$tag.log
  "$exe" dem biaxial --rev "$rev" --strain 0.03 --point-every 5e-4 --inertial "$1" --damping "$2" \
    --precision "$prec" --csv "$tmp/curve_$tag.csv" --out "$tmp/final_$tag.h5" --threads 1 \
    > "$log" 2>&1 || true
  steps=$(sed -n 's/.* points, \([0-9]*\) DEM steps, \([0-9.]*\) s .*/\1/p' "$log")
  secs=$(sed -n 's/.* points, \([0-9]*\) DEM steps, \([0-9.]*\) s .*/\2/p' "$log")
  perm=$(sed -n 's/.*(\([0-9.]*\) s per million particle-steps).*/\1/p' "$log")
  peak=$(sed -n 's/.*peak q\/sigma0 \([0-9.]*\) at eps1 = \([0-9.]*\).*/\1,\2/p' "$log")
  # q at 3 % only from a test that got there; a stopped test (the servo lost sigma_xx, a
  # failure of too fast a loading) is recorded as such, with its strain.
  last=$(tail -n 1 "$tmp/curve_$tag.csv" | cut -d, -f1)
  q3=nan end=completed
  if grep -q "stopped at" "$log"; then end="stopped at eps1 = $last"; else q3=$(tail -n 1 "$tmp/curve_$tag.csv" | cut -d, -f2); fi
  lat=$(sed -n 's/.*max |sigma_xx - sigma0| \/ sigma0 = \([0-9.e+-]*\).*/\1/p' "$log")
  echo "$1,$2,${steps:-nan},${secs:-nan},${perm:-nan},${peak:-nan,nan},${q3:-nan},${lat:-nan},$end,$prec" | tee -a "$csv"
done
