#!/usr/bin/env bash
# Builds main and the pending kernel variants of this folder (README.md) with the cuda preset
# and packs them for a GPU machine without the CUDA toolkit, where check.sh checks and times
# them; no Cuda+MPI build (check.sh needs none). Order: main, + wrap_unit_floor,
# + motion_owner_share, + pair_discs_ahead (the new binary of the first pack, the three before
# it its baselines), + touching_first (all four), then the first three taken back
# (touching_first alone); each step builds only the programs the packs take. The source tree
# ends as it began, also when a step fails or the script is interrupted: each patch still
# applied is taken back. About 19 minutes on a fresh checkout of a 2-core machine (Kokkos'
# two builds included), 11 where build/cuda and build/release existed.
#   OUT_DIR  gets pending.tar.xz (perf/gpu/pack.sh with NO_MPI=1: bin/femxdem, the first
#            three patches, with its femxdem_dem_tests and femxdem_coupling_tests; the
#            baselines bin/femxdem_main, femxdem_wrap, femxdem_motion; lib/; the REVs
#            rev400_s1.h5, sheared400.h5 and rev.h5 at the top), pending-extra.tar.xz (to be
#            unpacked into the same folder: bin/femxdem_part, main + touching_first, and
#            bin/femxdem_all4, all four; tests/ with their part_ and all4_ DEM and coupling
#            test programs, motion_dem_tests of femxdem_motion's tree, and main's own
#            main_dem_tests and main_coupling_tests) and build.log (what the builds printed)
# REV files: REV400, SHEARED400, REV100 (perf/gpu/common.sh; unset, those in out/ of this
# checkout); one missing is made there by common.sh's command, with the release build (built
# or brought up to date first), before any patch is applied.
#   bash perf/gpu/pending/build_packs.sh out/pending
set -euo pipefail
GPU_ARGS="OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
GPU_SCRIPT=pending/build_packs.sh
case "${1:-}" in -h | --help) gpu_help ;; esac
[ $# -ge 1 ] || gpu_usage "missing OUT_DIR (the folder for the packs)"
[ $# -le 1 ] || gpu_usage "unexpected argument '$2' (the REV files come from REV400, SHEARED400 and REV100)"
gpu_out "$1"
rev_file() { # rev_file VAR DEFAULT: VAR = its file (as set, else DEFAULT), absolute
  local file=${!1:-$2}
  mkdir -p "$(dirname "$file")" 2> /dev/null || gpu_usage "$1: cannot make the folder of $file"
  printf -v "$1" %s "$(cd "$(dirname "$file")" && pwd)/$(basename "$file")"
}
rev_file REV400 "$GPU_REPO/out/prep/rev400_s1.h5"
rev_file SHEARED400 "$GPU_REPO/out/bench/sheared400.h5"
rev_file REV100 "$GPU_REPO/out/demo/rev.h5"
cd "$GPU_REPO"
P=perf/gpu/pending
for p in wrap_unit_floor motion_owner_share pair_discs_ahead touching_first; do
  git apply --check "$P/$p.patch" ||
    { echo "build_packs.sh: $P/$p.patch no longer applies to this tree; remake it against main" >&2; exit 1; }
done
git diff --quiet HEAD -- batch kernels ||
  echo "note: batch/ or kernels/ differ from HEAD: femxdem_main is this tree, not HEAD's"
log=$OUT/build.log
: > "$log"
t() { echo "[$(date -u +%T)] $*"; }
bc() { # only these targets of the cuda preset
  cmake --build --preset cuda -j "$(nproc)" --target "$@" >> "$log" 2>&1 ||
    { tail -30 "$log"; exit 1; }
}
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
trap 'exit 130' INT TERM HUP
mkdir -p "$w/base" "$w/revs" "$w/extra/bin" "$w/extra/tests"
if [ ! -x build/cuda/apps/femxdem ]; then
  t "cuda preset, whole build"
  bash scripts/build.sh cuda >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
fi
if [ ! -f "$REV400" ] || [ ! -f "$SHEARED400" ] || [ ! -f "$REV100" ]; then
  t "release build, for the REV files"
  if [ -x build/release/apps/femxdem ]; then
    cmake --build --preset release -j "$(nproc)" --target femxdem >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
  else
    bash scripts/build.sh release >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
  fi
  release=build/release/apps/femxdem
  if [ ! -f "$REV400" ]; then
    t "REV400: $REV400"
    "$release" rev prepare --particles 400 --seed 1 --out "$REV400" >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
  fi
  if [ ! -f "$SHEARED400" ]; then
    t "SHEARED400 (the bench state): $SHEARED400"
    "$release" dem biaxial --rev "$REV400" --strain 0.02 --inertial 1e-4 --csv "${SHEARED400%.h5}.csv" \
      --out "$SHEARED400" >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
  fi
  if [ ! -f "$REV100" ]; then
    t "REV100: $REV100"
    "$release" rev prepare --particles 100 --seed 1 --out "$REV100" >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
  fi
fi
# Under the names the scripts of perf/gpu/ look for at the top of a pack (common.sh).
ln -s "$REV400" "$w/revs/rev400_s1.h5"
ln -s "$SHEARED400" "$w/revs/sheared400.h5"
ln -s "$REV100" "$w/revs/rev.h5"
t main; bc femxdem femxdem_dem_tests femxdem_coupling_tests
cp build/cuda/apps/femxdem "$w/base/femxdem_main"
cp build/cuda/tests/dem/femxdem_dem_tests "$w/extra/tests/main_dem_tests"
cp build/cuda/tests/coupling/femxdem_coupling_tests "$w/extra/tests/main_coupling_tests"
t "+ wrap_unit_floor"; git apply "$P/wrap_unit_floor.patch"; bc femxdem
cp build/cuda/apps/femxdem "$w/base/femxdem_wrap"
t "+ motion_owner_share"; git apply "$P/motion_owner_share.patch"; bc femxdem femxdem_dem_tests
cp build/cuda/apps/femxdem "$w/base/femxdem_motion"
cp build/cuda/tests/dem/femxdem_dem_tests "$w/extra/tests/motion_dem_tests"
t "+ pair_discs_ahead: the new binary"; git apply "$P/pair_discs_ahead.patch"
bc femxdem femxdem_dem_tests femxdem_coupling_tests
NO_MPI=1 BASELINES="$w/base/femxdem_main $w/base/femxdem_wrap $w/base/femxdem_motion" \
  bash perf/gpu/pack.sh build/cuda "$OUT/pending.tar.xz" \
  "$w/revs/rev400_s1.h5" "$w/revs/sheared400.h5" "$w/revs/rev.h5"
build_extra() { # NAME: the touching_first variant now in the tree
  bc femxdem femxdem_dem_tests femxdem_coupling_tests
  cp build/cuda/apps/femxdem "$w/extra/bin/femxdem_$1"
  cp build/cuda/tests/dem/femxdem_dem_tests "$w/extra/tests/$1_dem_tests"
  cp build/cuda/tests/coupling/femxdem_coupling_tests "$w/extra/tests/$1_coupling_tests"
}
t "+ touching_first: all four"; git apply "$P/touching_first.patch"; build_extra all4
t "touching_first alone"
for p in pair_discs_ahead motion_owner_share wrap_unit_floor; do git apply -R "$P/$p.patch"; done
build_extra part
git apply -R "$P/touching_first.patch"
tar -cJf "$OUT/pending-extra.tar.xz" -C "$w/extra" .
du -h "$OUT/pending.tar.xz" "$OUT/pending-extra.tar.xz"
t "done. On the GPU machine, in a checkout:"
echo "  mkdir -p PACK && tar xf pending.tar.xz -C PACK && tar xf pending-extra.tar.xz -C PACK"
echo "  bash perf/gpu/pending/check.sh PACK out/gpu/pending"
