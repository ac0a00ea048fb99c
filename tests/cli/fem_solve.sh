#!/usr/bin/env bash
# fem_solve.sh FEMXDEM EXAMPLES TMPDIR [PYTHON]: `femxdem fem solve PROBLEM.toml`.
# - examples/biaxial.toml, on a coarse variant (1x2, 4 steps), gives what `fem biaxial`
#   gives for the same test bit for bit (groups.csv and every results.h5 dataset), with
#   REVs and with an analytic law;
# - killed after a checkpoint, --resume goes on to the uninterrupted result; a resume whose
#   problem file changed, or by the other fem command, is refused;
# - every example runs on a coarse variant (fewer, smaller steps) and writes the load-
#   displacement curve and the eps_D map;
# - examples/footing_geostatic.toml starts in equilibrium with the layer's weight;
# - examples/footing_on_rock.toml has REVs in one region and an elastic law in another;
#   given REVs of another friction in the rock, it runs one batch per set and resumes;
# - the flexible strip load of examples/footing_elastic.toml matches the half-space's
#   closed form (Flamant) under the axis near the surface (with a PYTHON that has h5py);
# - bad problem files are refused before any REV is advanced, naming the line or group.
set -u
exe=$1; ex=$2; tmp=$3/fem_solve; py=${4:-}
rm -rf "$tmp"; mkdir -p "$tmp"; cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
ok() { echo "ok: $*"; }
export OMP_PROC_BIND=false OMP_WAIT_POLICY=passive

# A coarse variant of an example: its files named from here, fewer and smaller steps.
coarse() { # EXAMPLE OUT [sed expressions...]
  local src=$1 out=$2; shift 2
  sed -e "s#\"rev100_s1.h5\"#\"$ex/rev100_s1.h5\"#" -e "s#\"\(footing[a-z_]*\.msh\)\"#\"$ex/\1\"#" \
    "$@" "$ex/$src" > "$out"
}

# 1. The biaxial example against fem biaxial.
coarse biaxial.toml bx.toml -e 's/"2x4"/"1x2"/' -e 's/steps = 20/steps = 4/' -e 's/-0.02,/-0.004,/'
"$exe" fem solve bx.toml --out solve --threads 1 --save-revs 0,5 > solve.log 2>&1 || fail "fem solve: $(cat solve.log)"
"$exe" fem biaxial --mesh 1x2 --rev "$ex/rev100_s1.h5" --strain 0.004 --steps 4 --threads 1 \
  --out biaxial > biaxial.log 2>&1 || fail "fem biaxial: $(cat biaxial.log)"
cmp solve/groups.csv biaxial/groups.csv || fail "groups.csv of fem solve and fem biaxial differ"
grep -q "top: ux .* Ry" solve.log || fail "the progress line does not show the platen: $(tail -3 solve.log)"
[ "$(head -1 solve/curve.csv)" = "time,stage,step,iterations,cuts" ] || fail "curve.csv header: $(head -1 solve/curve.csv)"
[ "$(wc -l < solve/curve.csv)" = "$(wc -l < biaxial/curve.csv)" ] || fail "fem solve and fem biaxial differ in steps"
ok "biaxial.toml with REVs: groups.csv bit for bit that of fem biaxial"
# The same with an analytic law and the isotropic stage in 4 steps (fem biaxial's default).
coarse biaxial.toml an.toml -e 's/"2x4"/"1x2"/' -e 's/steps = 20/steps = 4/' -e 's/steps = 1$/steps = 4/' \
  -e 's/-0.02,/-0.05,/' -e 's#^rev = .*#law = "neo-hookean"#'
"$exe" fem solve an.toml --out an_solve > an_solve.log 2>&1 || fail "fem solve (analytic): $(cat an_solve.log)"
"$exe" fem biaxial --mesh 1x2 --strain 0.05 --steps 4 --out an_biaxial > an_biaxial.log 2>&1 || fail "$(cat an_biaxial.log)"
cmp an_solve/groups.csv an_biaxial/groups.csv || fail "analytic: groups.csv of fem solve and fem biaxial differ"
ok "biaxial.toml with neo-Hookean: the same bit for bit"
# The rollers as supports in the sides' own frames (un = 0: the outward normals of the
# bottom and the left are -y and -x; the top-left corner is fixed by the left's normal and
# the platen's y), with the analytic law: the same run to 1e-9 of the largest value (the
# frames are exact quarter turns, but they number the free equations otherwise, and the
# sparse LU's ordering and round-off follow).
sed -e 's/bottom = { uy = 0.0 }/bottom = { un = 0.0 }/' -e 's/left = { ux = 0.0 }/left = { un = 0.0 }/' \
  an.toml > an_rotated.toml
"$exe" fem solve an_rotated.toml --out rotated > rotated.log 2>&1 || fail "un, ut: $(cat rotated.log)"
paste -d, rotated/groups.csv an_solve/groups.csv | awk -F, 'NR > 1 {
    n = NF / 2; for (i = 1; i <= n; i++) { d = $i - $(i + n); d = d < 0 ? -d : d
      m = $(i + n) < 0 ? -$(i + n) : $(i + n); if (d > worst) worst = d; if (m > big) big = m } }
    END { if (!(worst <= 1e-9 * big)) { print worst, big; exit 1 } }' ||
  fail "rollers held by un differ from rollers held by ux, uy: $(diff rotated/groups.csv an_solve/groups.csv | head -4)"
ok "biaxial.toml with its rollers as un = 0: the same run"
if [ -n "$py" ]; then
  "$py" - solve/results.h5 biaxial/results.h5 <<'EOF' || fail "results.h5 of fem solve and fem biaxial differ"
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
names = []
a.visit(lambda n: names.append(n) if isinstance(a[n], h5py.Dataset) else None)
assert names, "no datasets"
for n in names:
    assert np.array_equal(a[n][()], b[n][()]), n
print(f"{len(names)} datasets equal")
EOF
  # How the results were made: the build, every setting, the REV's parameters.
  "$py" - solve/results.h5 <<'EOF' || fail "results.h5 lacks its provenance"
import sys, h5py
a = h5py.File(sys.argv[1], "r")["provenance"].attrs
text = {k: (v.decode() if isinstance(v, bytes) else str(v)) for k, v in a.items()}
assert text["command"] == "fem solve", text["command"]
assert text["femxdem"].startswith("femxdem ") and "commit" in text["femxdem"], text["femxdem"]
assert text["setting --inertial"] == "0.0001", text["setting --inertial"]
assert text["setting --problem"].endswith("bx.toml"), text["setting --problem"]
assert float(text["rev_sigma0"]) == 1.0 and int(text["rev_particles"]) == 100
print(f"provenance: {len(text)} attributes")
EOF
fi

# The REV snapshots of --save-revs: a .vtp per step (the initial state and 5 steps) and
# the .pvd that lists them at the steps' times.
for g in 0 5; do
  [ "$(grep -c '<DataSet' solve/revs/gp$g.pvd)" = 6 ] || fail "revs/gp$g.pvd: $(cat solve/revs/gp$g.pvd)"
  for k in 0 1 2 3 4 5; do
    [ -s solve/revs/gp$g/step_0000$k.vtp ] || fail "revs/gp$g/step_0000$k.vtp missing"
  done
done
grep -q 'timestep="1.25" part="0" file="gp5/step_00002.vtp"' solve/revs/gp5.pvd || fail "gp5.pvd times: $(cat solve/revs/gp5.pvd)"
if [ -n "$py" ]; then
  # Each .vtp well formed, and every contact line from disc i to disc j (or its nearest
  # periodic image) as long as r_i + r_j to the overlap equilibrium allows (1 % here):
  # a wrong image or index would be off by a cell size or a disc.
  "$py" - solve/revs/gp5/step_00005.vtp <<'EOF' || fail "revs/gp5/step_00005.vtp is not the REV's state"
import sys, math, xml.etree.ElementTree as ET
piece = ET.parse(sys.argv[1]).getroot().find("PolyData/Piece")
npts, nv, nl = (int(piece.get(k)) for k in ("NumberOfPoints", "NumberOfVerts", "NumberOfLines"))
def arr(path, name=None):
    for a in piece.findall(path):
        if name is None or a.get("Name") == name:
            return [float(v) for v in a.text.split()]
    raise SystemExit(f"no {path} {name}")
pts = arr("Points/DataArray")
rad, disc = arr("PointData/DataArray", "radius"), [int(v) for v in arr("PointData/DataArray", "disc")]
assert len(pts) == 3 * npts and len(rad) == npts and len(disc) == npts
for name in ("kind", "f_n", "f_t", "cohesive"):
    assert len(arr("CellData/DataArray", name)) == nv + nl, name
conn = [int(v) for v in arr("Lines/DataArray", "connectivity")]
off = [int(v) for v in arr("Lines/DataArray", "offsets")]
assert len(off) == nl and off[-1] == len(conn) and nv == 100
images = 0
for c in range(nl - 1):
    i, j = conn[2 * c], conn[2 * c + 1]
    images += j >= nv
    gap = math.dist(pts[3 * i:3 * i + 2], pts[3 * j:3 * j + 2]) / (rad[i] + rad[disc[j]]) - 1
    assert -0.02 < gap < 0.02, (c, i, j, gap)
assert images > 0
print(f"{nl - 1} contacts, {images} across the periodic boundary, all touching")
EOF
fi
ok "--save-revs: a .vtp per step and the .pvd series"

# 2. Killed and resumed.
"$exe" fem solve bx.toml --out killed --threads 1 --save-revs 0,5 --test-kill-after-step 3 > killed.log 2>&1
[ -d killed/checkpoint/step_00003 ] || fail "no checkpoint after the kill: $(cat killed.log)"
"$exe" fem biaxial --resume killed > wrong_cmd.log 2>&1 && fail "fem biaxial resumed a fem solve run"
grep -q "fem solve --resume" wrong_cmd.log || fail "wrong command's message: $(cat wrong_cmd.log)"
sed 's/steps = 4/steps = 5/' bx.toml > bx_changed.toml
cp bx.toml bx_orig.toml; cp bx_changed.toml bx.toml
"$exe" fem solve --resume killed > changed.log 2>&1 && fail "resumed with a changed problem file"
grep -q "no longer says what it said" changed.log || fail "changed problem's message: $(cat changed.log)"
cp bx_orig.toml bx.toml
"$exe" fem solve --resume killed --threads 1 > resumed.log 2>&1 || fail "resume: $(cat resumed.log)"
cmp killed/groups.csv solve/groups.csv || fail "the resumed run's groups.csv differs from the uninterrupted one"
cmp killed/curve.csv solve/curve.csv || fail "the resumed run's curve.csv differs"
cmp killed/revs/gp5.pvd solve/revs/gp5.pvd || fail "the resumed run's REV series differs: $(cat killed/revs/gp5.pvd)"
ok "killed at step 3 and resumed: the uninterrupted result; a changed problem file refused"

# 3. Every example, coarse: the REV ones on fewer, smaller steps.
coarse footing.toml footing.toml -e 's/steps = 20/steps = 2/' -e 's/uy = -0.04/uy = -0.002/'
coarse extension.toml extension.toml -e 's/"2x4"/"1x2"/' -e 's/steps = 12/steps = 2/' -e 's/0.006,/0.001,/'
coarse footing_elastic.toml footing_elastic.toml
coarse footing_geostatic.toml footing_geostatic.toml -e 's/steps = 20/steps = 2/' -e 's/uy = -0.04/uy = -0.002/'
coarse footing_on_rock.toml footing_on_rock.toml -e 's/steps = 20/steps = 2/' -e 's/uy = -0.04/uy = -0.002/'
for p in footing extension footing_elastic footing_geostatic footing_on_rock; do
  "$exe" fem solve $p.toml --out $p --threads 1 > $p.log 2>&1 || fail "$p: $(cat $p.log)"
  [ -s $p/groups.csv ] && [ -s $p/results.xdmf ] || fail "$p: results missing"
  ok "example $p (coarse) runs"
done
# The footing's force grows with its settlement; the rough footing holds ux = 0.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
         { uy = $c["footing_uy"]; ry = $c["footing_Ry"]; ux = $c["footing_ux"] }
         NR > 2 && !(ry < prev) { bad = 1 } { prev = ry }
         ux != 0 { bad = 1 }
         END { if (bad || uy > -0.0019) exit 1 }' footing/groups.csv ||
  fail "footing: the load does not grow with the settlement: $(cat footing/groups.csv)"
# The geostatic state holds the layer's weight from the start: the surcharge stage is in
# equilibrium at once (one Newton iteration, the fewest a step takes), and the base carries
# the weight 0.5 x 2.5 x 2 = 2.5 and the surcharge 1 x 2.5 (2 on the surface, 0.5 on the
# held footing): Ry = 5 within 1e-3 (the REVs' stress tolerance, 1e-4 sigma0, over the
# base's 2.5 is 2.5e-4; a weight lumped wrongly or a REV off its depth's stress is more).
grep -q "took the REVs to the geostatic stress (sigma_v/sigma0 1.034 to 1.925, K0 0.5)" \
  footing_geostatic.log || fail "footing_geostatic: no geostatic REVs: $(head -3 footing_geostatic.log)"
grep -q "^\[surcharge step   1 .* newton 1 (" footing_geostatic.log ||
  fail "footing_geostatic: the surcharge stage needed iterations: $(grep surcharge footing_geostatic.log)"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
         NR == 3 { r = $c["base_Ry"]; if (r < 5 - 1e-3 || r > 5 + 1e-3) exit 1 }' \
  footing_geostatic/groups.csv ||
  fail "footing_geostatic: the base does not carry the weight: $(head -2 footing_geostatic/groups.csv)"
ok "footing_geostatic: REVs at the geostatic stress, in equilibrium with gravity at once"
# A material per region: REVs in the sand (84 of the 140 Gauss points), the elastic law in
# the rock; a REV of the sand is saved, one of the rock refused.
grep -q "material sand: DEM REVs (100 discs.*; rock: elastic, from the geostatic stress" \
  footing_on_rock.log || fail "footing_on_rock: not two materials: $(head -2 footing_on_rock.log)"
grep -q "REVs active 84/84" footing_on_rock.log ||
  fail "footing_on_rock: not the sand's 84 REVs: $(grep active footing_on_rock.log | head -1)"
"$exe" fem solve footing_on_rock.toml --out rock_revs --threads 1 --save-revs 60 > rock_revs.log 2>&1 ||
  fail "footing_on_rock --save-revs 60: $(cat rock_revs.log)"
[ -s rock_revs/rev_gp60.h5 ] && [ -s rock_revs/revs/gp60/step_00003.vtp ] ||
  fail "footing_on_rock: the REV of Gauss point 60 not saved: $(ls rock_revs rock_revs/revs/gp60)"
cmp rock_revs/groups.csv footing_on_rock/groups.csv || fail "footing_on_rock: --save-revs changed the run"
"$exe" fem solve footing_on_rock.toml --out rock_gp0 --save-revs 0 > rock_gp0.log 2>&1 &&
  fail "footing_on_rock: a REV of the rock was saved"
grep -q "Gauss point 0 (element .*) has an analytic law, no REV" rock_gp0.log ||
  fail "footing_on_rock --save-revs 0: $(cat rock_gp0.log)"
ok "footing_on_rock: REVs in the sand, an elastic rock, the sand's REVs saved"
# Two sets of contact parameters, one batch each: the rock given REVs of another friction
# (40 discs, mu = 0.3). Killed after a checkpoint and resumed, both batches go on from it.
"$exe" rev prepare --particles 40 --seed 1 --mu 0.3 --threads 1 --out mu03.h5 > mu03.log 2>&1 ||
  fail "rev prepare --mu 0.3: $(cat mu03.log)"
sed -e 's#^law = "elastic"#rev = "mu03.h5"#' -e '/^E = /d' -e '/^nu = /d' footing_on_rock.toml > two_sets.toml
"$exe" fem solve two_sets.toml --out two_sets --threads 1 --save-revs 0,60 > two_sets.log 2>&1 ||
  fail "two REV sets: $(cat two_sets.log)"
grep -q "material sand: DEM REVs (100 discs, kappa 1000, mu 0.5, p\* 1); rock: DEM REVs (40 discs, kappa 1000, mu 0.3, p\* 1)" \
  two_sets.log || fail "two REV sets: not the two materials: $(head -1 two_sets.log)"
grep -q "REVs active 140/140" two_sets.log ||
  fail "two REV sets: not the 140 REVs: $(grep active two_sets.log | head -1)"
"$exe" rev info --rev two_sets/rev_gp0.h5 | grep -Eq "particles +40$" &&
  "$exe" rev info --rev two_sets/rev_gp60.h5 | grep -Eq "particles +100$" ||
  fail "two REV sets: the rock's REV (Gauss point 0) or the sand's (60) is not its own"
"$exe" fem solve two_sets.toml --out two_killed --threads 1 --save-revs 0,60 --test-kill-after-step 2 \
  > two_killed.log 2>&1
"$exe" fem solve --resume two_killed --threads 1 > two_resumed.log 2>&1 ||
  fail "two REV sets resume: $(cat two_resumed.log)"
cmp two_killed/groups.csv two_sets/groups.csv && cmp two_killed/revs/gp0/step_00003.vtp two_sets/revs/gp0/step_00003.vtp ||
  fail "two REV sets: the resumed run differs from the uninterrupted one"
ok "two REV sets (mu 0.5 in the sand, 0.3 in the rock): one batch each, killed and resumed"
# A resume takes the REVs to the geostatic stress again and goes on bit for bit.
"$exe" fem solve footing_geostatic.toml --out geo_killed --threads 1 --test-kill-after-step 2 \
  > geo_killed.log 2>&1
"$exe" fem solve --resume geo_killed --threads 1 > geo_resumed.log 2>&1 ||
  fail "footing_geostatic resume: $(cat geo_resumed.log)"
cmp geo_killed/groups.csv footing_geostatic/groups.csv ||
  fail "footing_geostatic: the resumed run's groups.csv differs from the uninterrupted one"
ok "footing_geostatic killed and resumed: the uninterrupted result"
if [ -n "$py" ]; then
  "$py" "$ex/../scripts/load_displacement.py" footing --group footing --map > fig.log 2>&1 ||
    fail "figures: $(cat fig.log)"
  [ -s footing/load_displacement_footing.png ] && [ -s footing/epsD_map.png ] || fail "figures missing"
  ok "load-displacement curve and eps_D map drawn"
  # Flamant's strip load on a half-space: sigma_yy(0, z) = p/pi (a + sin a), a = 2 atan(b/z).
  # Near the surface (z < 0.9 b) the layer's rigid base (depth 4 b) and the coarse mesh
  # move it by at most 0.82 % (docs/problems.md; 0.05 % on the large fine mesh there): 2 %
  # fails a load on the wrong group, a wrong sign or a pressure not followed, never that.
  "$py" "$ex/../scripts/flamant.py" footing_elastic --check 0.02 --zmax 0.9 > flamant.log 2>&1 ||
    fail "footing_elastic: not Flamant's stresses: $(cat flamant.log)"
  ok "footing_elastic: Flamant's stresses under the axis"
fi

# 4. Bad problem files: refused before any REV is advanced, nothing written.
bad() { # NAME REGEX (the file is NAME.toml here)
  "$exe" fem solve "$1.toml" --out "out_$1" > "$1.log" 2>&1 && fail "$1: accepted"
  grep -Eq "$2" "$1.log" || fail "$1: message does not match '$2': $(cat "$1.log")"
  grep -q "REV-steps" "$1.log" && fail "$1: REVs were advanced before the refusal"
  [ -e "out_$1/results.xdmf" ] && fail "$1: wrote results"
  ok "refused $1"
}
base='[mesh]\nstructured = "1x2"\nwidth = 1.0\nheight = 2.0\n'
stage='[[stage]]\nname = "load"\nsteps = 2\nbottom = { uy = 0.0 }\nleft = { ux = 0.0 }\n'
printf "$base[material]\nrev = \"$ex/rev100_s1.h5\"\n$stage""top = { uy = -0.01, pressure = 1.0 }\n" > imposed_and_loaded.toml
bad imposed_and_loaded "group 'top': has a pressure and an imposed displacement"
printf "$base[material]\nrev = \"$ex/rev100_s1.h5\"\n$stage""footing = { uy = -0.01 }\n" > missing_group.toml
bad missing_group "stage 1 \('load'\).*footing.*present: 'bottom' 'left' 'right' 'top'"
printf "$base[[stage]]\nname = \"load\"\nsteps = 2\nbottom = { uy = 0.0 }\ntop = { uy = -0.01 }\n" > rigid_mode.toml
bad rigid_mode "leave the translation in x .* free"
printf "$base$stage""top = { uy = -0.01, uz = 0 }\n" > unknown_key.toml
bad unknown_key "unknown_key.toml line 10: group 'top': unknown key 'uz'"
printf "$base[boundary]\n$stage" > unknown_table.toml
bad unknown_table "line 5: \[boundary\]: unknown table"
printf "$base$stage""top = { uy = -1e-2.5 }\n" > bad_number.toml
bad bad_number "line 10: '-1e-2.5' is not a value"
printf "$base" > no_stage.toml
bad no_stage "no \[\[stage\]\]"
printf "$base$stage""top = { un = 0.0, uy = -0.01 }\n" > rotated_and_xy.toml
bad rotated_and_xy "group 'top': un, ut and ux, uy together"
printf "$base$stage""top = { un = 0.0, ut = 0.0 }\n" > rotated_corner.toml
bad rotated_corner "node [0-9]+ is held by group 'top' \(un, ut\) and by group 'left' in a way that does not fix it"
printf "$base$stage""top = { ux = 0.1, uy = -0.01 }\n" > conflict.toml
bad conflict "groups 'left' and 'top' impose different displacements on node"
rev="[material]\nrev = \"$ex/rev100_s1.h5\"\n"
printf "$base$rev[initial]\nk_0 = 0.5\n$stage" > initial_key.toml
bad initial_key "initial_key.toml line 8: \[initial\]: unknown key 'k_0'"
printf "$base$rev[initial]\nstress = \"K0\"\nk0 = 0.5\n$stage" > initial_stress.toml
bad initial_stress "line 7: \[initial\] stress = 'K0': the only initial stress to give is \"geostatic\""
printf "$base$rev[initial]\nunit_weight = 1.0\nk0 = 0.5\n$stage" > initial_k0_alone.toml
bad initial_k0_alone "k0, surcharge and surface describe a geostatic stress; add stress = \"geostatic\""
printf "$base$rev[initial]\nunit_weight = 1.0\nstress = \"geostatic\"\n$stage" > initial_no_k0.toml
bad initial_no_k0 "stress = \"geostatic\" needs k0"
printf "$base$rev[initial]\nunit_weight = 1.0\nstress = \"geostatic\"\nk0 = -0.5\n$stage" > initial_k0.toml
bad initial_k0 "\[initial\] k0 = -0.5: the ratio sigma_h / sigma_v"
printf "$base$rev[initial]\nunit_weight = 1.0\nstress = \"geostatic\"\nk0 = 0.5\nsurface = 1.0\n$stage" > initial_surface.toml
bad initial_surface "sigma_v is -[0-9.]+ at Gauss point [0-9]+ of element .* not a compression: give a surcharge > 0, or a surface at or above the mesh's top \(y = 2\)"
rock="[mesh]\nfile = \"$ex/footing_on_rock.msh\"\n"
rstage='[[stage]]\nname = "load"\nsteps = 2\naxis = { ux = 0.0 }\nside = { ux = 0.0 }\nbase = { uy = 0.0 }\nfooting = { uy = -0.01 }\n'
sand="[material.sand]\nrev = \"$ex/rev100_s1.h5\"\n"
printf "$rock$sand[material.clay]\nlaw = \"elastic\"\nE = 1.0\nnu = 0.3\n$rstage" > region_unknown.toml
bad region_unknown "line 5: \[material.clay\]: the mesh .*footing_on_rock.msh has no region 'clay' \(regions present: 'rock' 'sand'\)"
printf "$base$rev[material.top]\nlaw = \"elastic\"\nE = 1.0\nnu = 0.3\n$stage" > region_structured.toml
bad region_structured "has no region 'top' \(it has none: mark them in gmsh with Physical Surface"
printf "$rock$sand[material.rock]\nlaw = \"elastic\"\nnu = 0.3\n$rstage" > region_no_E.toml
bad region_no_E "\[material.rock\]: elastic needs E > 0 and nu in \(-1, 0.5\), both given \(E = nan"
printf "$rock$sand$rstage" > region_gap.toml
bad region_gap "14 elements \(the first element [0-9]+ of .*\) are in no region with a material: give \[material\]"
# REVs prepared at another sigma0 in the rock: one problem starts from one isotropic state.
"$exe" rev prepare --particles 20 --seed 1 --sigma0 2 --threads 1 --out sigma2.h5 > sigma2.log 2>&1 ||
  fail "rev prepare --sigma0 2: $(cat sigma2.log)"
printf "$rock$sand[material.rock]\nrev = \"sigma2.h5\"\n$rstage" > region_sigma0.toml
bad region_sigma0 "the REVs of .*sigma2.h5 were prepared at sigma0 = 2 and those of .*rev100_s1.h5 at 1: the problem starts from one isotropic state"
printf "$rock[material.]\nlaw = \"elastic\"\n$rstage" > region_empty.toml
bad region_empty "line 3: \[material.\]: a region's material is \[material.REGION\]"
printf "$base[material]\nlaw = \"elastic\"\n$stage""top = { uy = -0.01 }\n" > material_twice.toml
"$exe" fem solve material_twice.toml --rev "$ex/rev100_s1.h5" --out out_twice > twice.log 2>&1 && fail "material twice: accepted"
grep -q "both name the material" twice.log || fail "material twice: $(cat twice.log)"
ok "refused material_twice"
"$exe" fem solve --out nothing > none.log 2>&1 && fail "fem solve without a problem file: accepted"
grep -q "no problem file" none.log || fail "no problem file: $(cat none.log)"
ok "refused a fem solve without a problem file"
echo "fem solve: all passed"
