#!/usr/bin/env bash
# Device machine: correctness of the current Cuda build, then a scan of the kernel's tuning
# knobs (team size, register budget) against earlier binaries: .carry/bin/femxdem_v0 is the
# cuda build of commit ae9715f (first working kernel), femxdem_v1 that of e2d6ac0 (before
# the loading matrices left the registers); build them with `git worktree add` + the cuda
# preset and copy them in by hand.
export LD_LIBRARY_PATH=$PWD/.carry/lib OMP_WAIT_POLICY=passive
b=.carry/bin
OUT=${OUT:-/tmp/out}
ls /usr/local/cuda/bin | tr '\n' ' '; echo
timeout 100 $b/femxdem_dem_tests -tc="*Cuda*,*replicat*,*tangent*" > $OUT/dem.log 2>&1
echo "dem rc=$?"; grep -E "MESSAGE|ERROR|test cases" $OUT/dem.log
timeout 60 $b/femxdem_coupling_tests > $OUT/coup.log 2>&1
echo "coupling rc=$?"; grep -E "ERROR|test cases" $OUT/coup.log
$b/femxdem rev deform --rev .carry/rev400_s1.h5 --grad 0.0002,0.0001,0,-0.001 --out $OUT/d.h5 | grep -E "DEM steps|stress|unbal"
bench() { # exe team minblocks revfile
  FEMXDEM_CUDA_TEAM_SIZE=$2 FEMXDEM_CUDA_MIN_BLOCKS=$3 timeout 60 $b/$1 bench rev --rev $4 \
    --batch ${BATCH:-4096} --steps 500 --repeats 3 2>&1 | grep -E "particle_steps|error" | tr '\n' ' '
}
rev=.carry/sheared400.h5
echo "v1 team 128 min blocks 4: $(bench femxdem_v1 128 4 $rev)"
for cfg in ${SCAN:-"128 4" "128 5" "64 6" "256 2"}; do
  set -- $cfg
  echo "v2 team $1 min blocks $2: $(bench femxdem $1 $2 $rev)"
done
