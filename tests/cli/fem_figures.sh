#!/usr/bin/env bash
# fem_figures.sh FEMXDEM TMPDIR PYTHON SCRIPTS: the figure scripts of a coupled run work on
# what `fem biaxial` writes (Fig. 7, 8, 10-11 from the run directory, Fig. 12-13 from a
# saved Gauss-point REV), the load-displacement curve of a boundary group, and refuse bad
# element or group choices with a message.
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
# results.xdmf as a reader of XDMF time series sees it (Debian's python3-meshio, which reads
# the last temporal collection of the file: the mesh with its cell fields), and the Gauss
# points' collection before it, with the REVs' own fields.
"$py" - run/results.xdmf > xdmf.log 2>&1 <<'PY' || fail "results.xdmf as meshio reads it: $(cat xdmf.log)"
import re, sys
import meshio
path = sys.argv[1]
with meshio.xdmf.TimeSeriesReader(path) as r:
    points, cells = r.read_points_cells()
    assert [c.type for c in cells] == ["quad8"] and len(points) == 13, (len(points), cells)
    t, point_data, cell_data = r.read_data(r.num_steps - 1)
    assert r.num_steps == 4, r.num_steps
    for n in ["sigma_1 (compression +)", "sigma_xx (tension +)", "eps_D"]:
        assert n in cell_data, sorted(cell_data)
text = open(path).read()
gauss = re.sub(r'  <Grid Name="steps".*?\n  </Grid>\n', "", text, flags=re.S)
assert gauss != text, "no mesh collection to take away"
open(path + ".gauss.xdmf", "w").write(gauss) # beside results.h5, which it names
with meshio.xdmf.TimeSeriesReader(path + ".gauss.xdmf") as r:
    points, cells = r.read_points_cells()
    assert [c.type for c in cells] == ["vertex"] and len(points) == 8, (len(points), cells)
    t, point_data, cell_data = r.read_data(r.num_steps - 1)
    z, c = point_data["coordination"], point_data["cohesive_fraction"]
    assert len(z) == 8 and min(z) > 2 and 0 < min(c) <= max(c) <= 1, (z, c)
    s1, s2 = point_data["sigma_1 (compression +)"], point_data["sigma_2 (compression +)"]
    assert (s1 >= s2).all() and s1.min() > 0.9, (s1, s2)
print("ok")
PY
# The platen's load-displacement curve from groups.csv; a group the mesh lacks is named.
"$py" "$scripts/load_displacement.py" run --group top > ld.log 2>&1 || fail "load_displacement: $(cat ld.log)"
[ -s run/load_displacement_top.png ] || fail "run/load_displacement_top.png not written"
grep -q "top: largest load" ld.log || fail "no largest load reported: $(cat ld.log)"
"$py" "$scripts/load_displacement.py" run --group footing > ld2.log 2>&1 && fail "--group footing accepted on a biaxial mesh"
grep -q "no such group (groups: bottom, left, right, top)" ld2.log || fail "no clear message for a missing group: $(cat ld2.log)"
# Fig. 8 on several runs at one strain: the step nearest 0.1 % (the run's last), refused
# beyond where the run got.
"$py" "$scripts/epsd_maps.py" A=run B=run --at 0.1 --out maps.png > maps.log 2>&1 || fail "epsd_maps: $(cat maps.log)"
[ -s maps.png ] && grep -q "A: step_00003, eps1 0.100 %" maps.log || fail "epsd_maps: $(cat maps.log)"
"$py" "$scripts/epsd_maps.py" A=run --at 3.0 > maps2.log 2>&1 && fail "epsd_maps drew 3 % of a run that reached 0.1 %"
grep -q "reached eps1 = 0.100 %, not 3.000 %" maps2.log || fail "epsd_maps: no clear refusal: $(cat maps2.log)"
# The band needs a mesh that can hold one: on 1x2 band.py refuses, saying why.
"$py" "$scripts/band.py" run > band.log 2>&1 && fail "band.py placed a band on a 1x2 mesh: $(cat band.log)"
grep -q "too coarse to place a band" band.log || fail "no clear message for a coarse mesh: $(cat band.log)"
echo ok
