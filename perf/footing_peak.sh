#!/usr/bin/env bash
# The footing of examples/footing.toml on a finer mesh, pushed further: examples/footing.geo
# with NF 6, NS 8, ND 8 (112 elements, 448 REVs of 100 discs, four times the example's) and
# the footing pushed down by 0.10 B in 50 steps, to see whether the load-settlement curve
# peaks (docs/problems.md, "The footing on REVs against Prandtl").
#   bash perf/footing_peak.sh OUT [more fem solve options, e.g. --threads 2]
# OUT gets footing_fine.msh, footing_fine.toml and the run's folder run/; run it again with
# the same OUT to go on from run/'s last checkpoint. Needs gmsh (Debian's gmsh package).
# Then: /usr/bin/python3 scripts/load_displacement.py OUT/run --group footing --map
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
[ $# -ge 1 ] || { echo "usage: bash perf/footing_peak.sh OUT [fem solve options]" >&2; exit 2; }
out=$1
shift
femxdem=${FEMXDEM:-$here/build/release/apps/femxdem}
[ -x "$femxdem" ] || { echo "no $femxdem: build first (scripts/build.sh release) or set FEMXDEM" >&2; exit 2; }
mkdir -p "$out"
if [ -d "$out/run/checkpoint" ]; then
  exec "$femxdem" fem solve --resume "$out/run" "$@"
fi
command -v gmsh > /dev/null || { echo "needs gmsh: apt-get install gmsh" >&2; exit 2; }
gmsh -2 -format msh41 -setnumber NF 6 -setnumber NS 8 -setnumber ND 8 \
  "$here/examples/footing.geo" -o "$out/footing_fine.msh" > "$out/gmsh.log"
# The example's problem with this mesh, its REV by absolute path, and the longer push.
sed -e 's|^file = "footing.msh"|file = "footing_fine.msh"|' \
  -e "s|^rev = \"rev100_s1.h5\"|rev = \"$here/examples/rev100_s1.h5\"|" \
  -e 's|^steps = 20$|steps = 50|' \
  -e 's|footing = { ux = 0.0, uy = -0.04 }|footing = { ux = 0.0, uy = -0.10 }|' \
  "$here/examples/footing.toml" > "$out/footing_fine.toml"
for want in 'footing_fine.msh' 'steps = 50' 'uy = -0.10' "$here/examples/rev100_s1.h5"; do
  grep -qF "$want" "$out/footing_fine.toml" ||
    { echo "examples/footing.toml changed: $want not set in $out/footing_fine.toml" >&2; exit 1; }
done
exec "$femxdem" fem solve "$out/footing_fine.toml" --out "$out/run" "$@"
