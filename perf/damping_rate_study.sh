#!/usr/bin/env bash
# Effect of the loading rate (inertial number I) and of the local damping on one REV
# increment: the 400-disc REV of seed 1 shortened by 0.1% vertically, then relaxed to the
# default equilibrium tolerances. Reference: I = 1e-6, damping 0.3.
#   perf/damping_rate_study.sh [femxdem] [out.csv]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exe=${1:-build/release/apps/femxdem}
csv=${2:-perf/data/damping_rate_study.csv}
rev=out/prep/rev400_s1.h5
mkdir -p out/prep "$(dirname "$csv")"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
[ -f "$rev" ] || "$exe" rev prepare --particles 400 --seed 1 --out "$rev" --threads 1 >/dev/null
echo "inertial,damping,steps,seconds,sxx,syy,sxy" > "$csv"
run() {
  { "$exe" rev deform --rev "$rev" --grad 0,0,0,-1e-3 --inertial "$1" --damping "$2" \
    --out out/prep/study.h5 --threads 1 --max-steps 1500000 ||
    printf 'increment not converged in >1500000 DEM steps (nan s)\n  stress / sigma0 xx nan yy nan xy nan\n'; } |
    awk -v I="$1" -v d="$2" '/increment/ { for (k = 1; k <= NF; ++k) { if ($k == "DEM") s = $(k-1); if ($k ~ /^\(/) t = substr($k, 2) } }
         /stress \/ sigma0/ { print I "," d "," s "," t "," $5 "," $7 "," $9 }' | tee -a "$csv"
}
run 1e-6 0.3
for I in 1e-3 1e-4 1e-5; do for d in 0.0 0.1 0.3 0.6 0.9; do run "$I" "$d"; done; done
