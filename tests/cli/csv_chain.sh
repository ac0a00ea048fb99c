#!/usr/bin/env bash
# csv_chain.sh FEMXDEM CSV TMPDIR: prepare from CSV, inspect, deform; check what is printed.
set -euo pipefail
exe=$1 csv=$2 tmp=$3
rm -f "$tmp/csv.h5" "$tmp/csv2.h5"
"$exe" rev prepare --from-csv "$csv" --cell 12,12 --out "$tmp/csv.h5" --threads 1 | tee "$tmp/prep.log"
grep -Eq "particles +64" "$tmp/prep.log"
grep -Eq "every contact cohesive: yes" "$tmp/prep.log"
"$exe" rev info --rev "$tmp/csv.h5" | tee "$tmp/info.log"
# the stored state is at sigma0 = 1 within the preparation tolerance (1e-4; 1e-3 here)
awk '/stress \/ sigma0/ { d = $5 - 1; if (d < 0) d = -d; if (d < 1e-3) ok = 1 } END { exit !ok }' "$tmp/info.log"
"$exe" rev deform --rev "$tmp/csv.h5" --grad 0,0,0,-5e-4 --out "$tmp/csv2.h5" --threads 1 | tee "$tmp/def.log"
# vertical shortening raises sigma_yy above sigma0 = 1
awk '/stress \/ sigma0/ { if ($7 + 0 > 1.05) ok = 1 } END { exit !ok }' "$tmp/def.log"
test -f "$tmp/csv2.h5" && test ! -e "$tmp/csv2.h5.part"
