#!/usr/bin/env bash
# Here (the build machine): the recipe of README.md in one command, without the Cuda+MPI
# build (check.sh needs none): builds main and the pending variants for sm_90 and writes the
# three packs .gpu/pack.tar.xz, .gpu/extra.tar.xz, .gpu/head.tar.xz and
# .gpu/femxdem_motion_dem_tests (about 46 MB in all). Order: main, +wrap_unit_floor,
# +motion_owner_share, +pair_discs_ahead (the first pack), +touching_first (all four), then the
# first three reversed (touching_first alone); each step builds only the programs the packs
# take. The source tree ends as it began. 19 minutes on a fresh checkout (08:11-08:30,
# Kokkos' two builds included), 11 once build/cuda and build/release exist (10:56-11:08).
#   bash perf/gpu/pending/build_packs.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../../.."
P=perf/gpu/pending
for p in wrap_unit_floor motion_owner_share pair_discs_ahead touching_first; do
  git apply --check "$P/$p.patch" || { echo "build_packs.sh: $P/$p.patch no longer applies to this tree; remake it against main" >&2; exit 1; }
done
t() { echo "[$(date -u +%T)] $*"; }
bc() { # only these targets of the cuda preset
  cmake --build --preset cuda -j "$(nproc)" --target "$@" >> build/cuda/packs.log 2>&1 ||
    { tail -30 build/cuda/packs.log; exit 1; }
}
[ -x build/cuda/apps/femxdem ] || bash scripts/build.sh cuda
[ -x build/release/apps/femxdem ] || bash scripts/build.sh release
: > build/cuda/packs.log
w=$(mktemp -d)
# A failed step leaves the tree as it began too: each patch still applied is taken back (they
# touch separate lines, so each reverses alone whatever else is applied).
restore_tree() {
  for p in touching_first pair_discs_ahead motion_owner_share wrap_unit_floor; do
    git apply -R --check "$P/$p.patch" 2> /dev/null && git apply -R "$P/$p.patch"
  done
  rm -rf "$w"
}
trap restore_tree EXIT
mkdir -p "$w/var" "$w/extra/bin" "$w/extra/tests" "$w/head/tests" .gpu
t main; bc femxdem femxdem_dem_tests femxdem_coupling_tests
cp build/cuda/apps/femxdem "$w/var/femxdem_main"
cp build/cuda/tests/dem/femxdem_dem_tests "$w/head/tests/head_dem_tests"
cp build/cuda/tests/coupling/femxdem_coupling_tests "$w/head/tests/head_coupling_tests"
t "bench state"; bash perf/gpu/stage_carry.sh > /dev/null
[ -f .carry/sheared400.h5 ] || build/release/apps/femxdem dem biaxial --rev .carry/rev400_s1.h5 \
  --strain 0.02 --inertial 1e-4 --csv "$w/c.csv" --out .carry/sheared400.h5 > /dev/null
t wrap; git apply $P/wrap_unit_floor.patch; bc femxdem; cp build/cuda/apps/femxdem "$w/var/femxdem_wrap"
t motion; git apply $P/motion_owner_share.patch; bc femxdem femxdem_dem_tests
cp build/cuda/apps/femxdem "$w/var/femxdem_motion"
cp build/cuda/tests/dem/femxdem_dem_tests .gpu/femxdem_motion_dem_tests
t "three patches"; git apply $P/pair_discs_ahead.patch; bc femxdem femxdem_dem_tests femxdem_coupling_tests
NO_MPI=1 BASELINE=$w/var/femxdem_main BASELINE2=$w/var/femxdem_wrap BASELINE3=$w/var/femxdem_motion \
  bash perf/gpu/stage_pack.sh
build_extra() { # name: the touching_first variant now in the tree
  bc femxdem femxdem_dem_tests femxdem_coupling_tests
  cp build/cuda/apps/femxdem "$w/extra/bin/femxdem_$1"
  cp build/cuda/tests/dem/femxdem_dem_tests "$w/extra/tests/$1_dem_tests"
  cp build/cuda/tests/coupling/femxdem_coupling_tests "$w/extra/tests/$1_coupling_tests"
}
t "all four"; git apply $P/touching_first.patch; build_extra all4
t "touching_first alone"
for p in pair_discs_ahead motion_owner_share wrap_unit_floor; do git apply -R "$P/$p.patch"; done
build_extra part
git apply -R $P/touching_first.patch
tar cJf .gpu/extra.tar.xz -C "$w/extra" .
tar cJf .gpu/head.tar.xz -C "$w/head" .
du -sh .gpu
t "done; device tool, carry [\".gpu\"]: bash perf/gpu/pending/check.sh"
