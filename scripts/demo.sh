#!/usr/bin/env bash
# The demo: builds femxdem, prepares a small cohesive REV at sigma0 (paper Table 1,
# Fig. 5), runs the pure-DEM biaxial test of that REV, then the coupled FEM x DEM biaxial
# test of the paper's Fig. 6 on a 2x4 Q8 mesh with that REV at each of its 32 Gauss
# points, past the peak with the defaults, and draws Fig. 7 (both curves), Fig. 8 (eps_D on the mesh),
# Fig. 10-11 (principal stresses in two elements) and Fig. 12-13 (two Gauss points' REVs).
# About a minute on 2 cores once built; results in out/demo/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh release
exe=build/release/apps/femxdem
out=out/demo
mkdir -p "$out"
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
# A 100-disc REV and a 10x faster loading than the default (I = 1e-4, still the paper's
# quasi-static bound) keep the demo short; docs/validation.md uses 400 discs.
"$exe" rev prepare --particles 100 --seed 1 --out "$out/rev.h5"
"$exe" rev info --rev "$out/rev.h5"
"$exe" dem biaxial --rev "$out/rev.h5" --mode compression --strain 0.02 --inertial 1e-4 \
  --csv "$out/dem_curve.csv" --out "$out/dem_final.h5"
# The coupled run with its defaults (frozen tangent, REVs that go on from the last iterate,
# I = 1e-4, acceptance at the measured noise floor) through the peak to 2 %.
"$exe" fem biaxial --mesh 2x4 --rev "$out/rev.h5" --strain 0.02 --steps 20 \
  --save-revs 0,28 --out "$out/fem" --overwrite --threads 2
/usr/bin/python3 scripts/fem_dem_figures.py "$out/fem" --dem "$out/dem_curve.csv"
# Fig. 12-13: the REVs of two Gauss points (bottom-left element, top-right element) at
# the end, discs and contact forces.
for g in 0 28; do
  /usr/bin/python3 scripts/biaxial_figures.py rev "$out/fem/fig12_rev_gp$g.png" "$out/fem/rev_gp$g.h5"
done
echo "demo results in $out/ (fem/curve.csv, fem/results.xdmf for ParaView, fem/*.png)"
