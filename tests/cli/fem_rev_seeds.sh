#!/usr/bin/env bash
# fem_rev_seeds.sh FEMXDEM TMPDIR: --rev-seeds gives the Gauss points their own REVs,
# prepared from the listed seeds with the --rev file's parameters; point g takes the
# (g mod k)-th. Two points of different seeds hold different discs, two of the same seed
# the same ones; compared on the disc radii of the saved states, which deformation never
# changes (positions do, differently per element).
set -u
exe=$1; tmp=$2/fem_rev_seeds
rm -rf "$tmp"; mkdir -p "$tmp"; cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
"$exe" rev prepare --particles 30 --seed 1 --out rev.h5 --threads 1 > prep.log 2>&1 || fail "prepare: $(cat prep.log)"
"$exe" fem biaxial --mesh 1x2 --rev rev.h5 --rev-seeds 5,6 --save-revs 0,1,2 --tangent frozen \
  --inertial 1e-4 --strain 0.0005 --steps 1 --threads 2 --out run > run.log 2>&1 || fail "run: $(cat run.log)"
grep -q "prepared 2 REVs of 30 discs (seeds 5 6)" run.log || fail "no preparation line: $(cat run.log)"
radii() { /usr/bin/python3 -c "import h5py,sys; print(list(h5py.File(sys.argv[1])['particles/r'][()]))" "$1"; }
if /usr/bin/python3 -c "import h5py" 2> /dev/null; then
  [ "$(radii run/rev_gp0.h5)" != "$(radii run/rev_gp1.h5)" ] || fail "points 0 and 1 (seeds 5, 6) hold the same discs"
  [ "$(radii run/rev_gp0.h5)" = "$(radii run/rev_gp2.h5)" ] || fail "points 0 and 2 (both seed 5) hold different discs"
fi
echo "ok"
