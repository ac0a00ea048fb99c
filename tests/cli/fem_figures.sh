#!/usr/bin/env bash
# fem_figures.sh FEMXDEM TMPDIR PYTHON SCRIPTS: the figure scripts of a coupled run work on
# what `fem biaxial` writes (Fig. 7, 8, 10-11 from the run directory, Fig. 12-13 from a
# saved Gauss-point REV) and refuse bad element choices with a message.
set -u
exe=$1; tmp=$2/fem_figures; py=$3; scripts=$4
rm -rf "$tmp"; mkdir -p "$tmp"; cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
"$exe" rev prepare --particles 30 --seed 2 --out rev.h5 --threads 1 > prep.log 2>&1 || fail "prepare: $(cat prep.log)"
"$exe" fem biaxial --mesh 1x2 --rev rev.h5 --tangent frozen --inertial 1e-4 --strain 0.001 \
  --steps 2 --save-revs 0,5 --threads 2 --out run > run.log 2>&1 || fail "run: $(cat run.log)"
"$py" "$scripts/fem_dem_figures.py" run > fig.log 2>&1 || fail "fem_dem_figures: $(cat fig.log)"
for f in fig7_curve fig8_mesh_epsD fig10_principal; do
  [ -s "run/$f.png" ] || fail "run/$f.png not written"
done
"$py" "$scripts/fem_dem_figures.py" run --elements 0,1 > fig2.log 2>&1 || fail "--elements 0,1: $(cat fig2.log)"
grep -q "elements 0, 1" fig2.log || fail "the chosen elements are not reported: $(cat fig2.log)"
"$py" "$scripts/fem_dem_figures.py" run --elements 0,7 > bad.log 2>&1 && fail "--elements 0,7 on a 2-element mesh was accepted"
grep -q "two indices in \[0, 1\]" bad.log || fail "no clear message for a bad element: $(cat bad.log)"
"$py" "$scripts/biaxial_figures.py" rev gp5.png run/rev_gp5.h5 > rev.log 2>&1 || fail "REV picture: $(cat rev.log)"
[ -s gp5.png ] || fail "gp5.png not written"
# The band needs a mesh that can hold one: on 1x2 band.py refuses, saying why.
"$py" "$scripts/band.py" run > band.log 2>&1 && fail "band.py placed a band on a 1x2 mesh: $(cat band.log)"
grep -q "too coarse to place a band" band.log || fail "no clear message for a coarse mesh: $(cat band.log)"
echo ok
