#!/usr/bin/env bash
# tangent_chain.sh FEMXDEM CSV TMPDIR: prepare a REV, print its three tangents; check that
# each prints a 4x4 matrix whose d sigma_xx / d h_xx is negative (compression positive).
set -euo pipefail
exe=$1 csv=$2 tmp=$3
rm -f "$tmp/tan.h5"
"$exe" rev prepare --from-csv "$csv" --cell 12,12 --out "$tmp/tan.h5" --threads 1 > /dev/null
for m in numerical initial frozen; do
  rm -f "$tmp/tan_$m.csv"
  "$exe" rev tangent --rev "$tmp/tan.h5" --method $m --fem --threads 1 --csv "$tmp/tan_$m.csv" |
    tee "$tmp/tan_$m.log"
  test "$(grep -c '^  s_' "$tmp/tan_$m.log")" -eq 8 # REV and FEM matrices, 4 rows each
  awk '/^  s_xx/ { n++; if (n == 1 && $2 + 0 < 0) ok = 1; if (n == 2 && $2 + 0 <= 0) ok = 0 }
       END { exit !ok }' "$tmp/tan_$m.log"
  # --csv holds the printed REV matrix: its first entry, to the printed digits.
  printed=$(awk '/^  s_xx/ { print $2; exit }' "$tmp/tan_$m.log")
  written=$(awk -F, '$1 == "xx" { print $2 }' "$tmp/tan_$m.csv")
  # printed with 4 decimals (%.4f): they agree to half the last printed digit
  awk -v p="$printed" -v w="$written" 'BEGIN { d = p - w; if (d < 0) d = -d; exit !(d <= 5e-5) }' 
done
grep -q "cost: .* REV-steps" "$tmp/tan_numerical.log"
grep -q "CG .* iterations" "$tmp/tan_frozen.log"
