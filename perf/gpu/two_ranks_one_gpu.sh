#!/usr/bin/env bash
# Issue 9 on a machine of one GPU: the coupled biaxial test on 1 rank and on 2 MPI ranks that
# share the GPU (deviceOfRank: local rank % 1 GPU = device 0 for both), with the Cuda+MPI
# build (preset cuda-mpi). The device machine has no MPI: Debian 12's OpenMPI 4.1 travels in
# the pack (perf/gpu/stage_pack.sh) and runs from there.
# Here:  bash scripts/build.sh cuda && bash scripts/build.sh cuda-mpi && bash perf/gpu/stage_pack.sh
# There: mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry && bash perf/gpu/two_ranks_one_gpu.sh
# Knobs: MESH (4x8), STRAIN (0.002), STEPS (2), REV (.carry/rev.h5: the demo's 100-disc REV).
# Writes $OUT/ranks1.log, $OUT/ranks2.log and $OUT/ranks{1,2}_curve.csv, newton.csv.
set -u
P=$PWD/.carry
OUT=${OUT:-/tmp/out}
mkdir -p "$OUT"
# Our OpenMPI under a private prefix (the device machine has parts of another OpenMPI/PMIx
# in /usr: copying ours beside them mixed Ubuntu's plugins with Debian's libpmix, "undefined
# symbol: PMIx_Info_create"). OPAL_PREFIX relocates OpenMPI; PMIx still loads
# its plugins from its compiled-in /usr/lib/x86_64-linux-gnu/pmix2, so where that directory
# exists a private mount namespace puts ours over it.
R=$P/root/usr
export OPAL_PREFIX=$R OMPI_MCA_mca_base_component_path=$R/lib/x86_64-linux-gnu/openmpi/lib/openmpi3
export LD_LIBRARY_PATH=$R/lib/x86_64-linux-gnu/openmpi/lib:$R/lib/x86_64-linux-gnu/pmix2/lib:$R/lib/x86_64-linux-gnu:$P/lib
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=self,vader OMPI_MCA_pml=ob1 OMPI_MCA_mtl=^ofi,psm,psm2 OMPI_MCA_osc=^ucx
mpirun=$R/bin/orterun
wrap=()
if [ -d /usr/lib/x86_64-linux-gnu/pmix2 ] && [ -z "${IN_NS:-}" ] && [ "${NS:-1}" = 1 ]; then
  if unshare -m true 2>/dev/null; then
    exec unshare -m bash -c "mount --bind '$R/lib/x86_64-linux-gnu/pmix2' /usr/lib/x86_64-linux-gnu/pmix2 && IN_NS=1 exec bash '$0'"
  fi
  echo "note: no private mount namespace here; PMIx plugins of the machine may be used"
fi
"$mpirun" --oversubscribe -np 2 hostname || { echo "OpenMPI does not start here"; exit 1; }
for R in 1 2; do
  SECONDS=0
  "$mpirun" --oversubscribe -np $R -x LD_LIBRARY_PATH "$P/bin/femxdem-mpi" fem biaxial \
    --mesh "${MESH:-4x8}" --rev "${REV:-$P/rev.h5}" --tangent frozen --strain "${STRAIN:-0.002}" \
    --steps "${STEPS:-2}" --inertial 1e-4 --out /tmp/ranks$R --overwrite > "$OUT/ranks$R.log" 2>&1
  echo "ranks $R: exit $? after $SECONDS s"
  grep -E '^\[|^DEM work|^exchange' "$OUT/ranks$R.log" | cut -c1-230
  cp /tmp/ranks$R/curve.csv "$OUT/ranks${R}_curve.csv" 2>/dev/null
  cp /tmp/ranks$R/newton.csv "$OUT/ranks${R}_newton.csv" 2>/dev/null
done
# Largest |q/sigma0| difference, 2 ranks against 1 (Cuda atomics: round-off, not bits).
paste -d, "$OUT/ranks1_curve.csv" "$OUT/ranks2_curve.csv" | awk -F, 'NR > 1 {
  n = NF / 2; d = $2 - $(n + 2); if (d < 0) d = -d; if (d > m) m = d }
  END { printf "max |q/sigma0 (2 ranks) - q/sigma0 (1 rank)| = %.3g\n", m }'
