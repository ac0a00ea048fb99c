#!/usr/bin/env bash
# Issue 9 on a machine of one GPU: the coupled biaxial test on 1 rank and on 2 MPI ranks that
# share the GPU (deviceOfRank: local rank % 1 GPU = device 0 for both), with the Cuda+MPI
# build (preset cuda-mpi), and the largest difference of the two curves. The MPI is the
# OpenMPI runtime of a packed build (its root/, which perf/gpu/pack.sh packs for a GPU
# machine without a working MPI) where BIN_DIR is a packed build's bin/ with one, else
# MPIRUN. The pack's OpenMPI runs under its own prefix: where the machine has parts of
# another OpenMPI/PMIx in /usr, copying ours beside them mixed its plugins with ours
# ("undefined symbol: PMIx_Info_create"). OPAL_PREFIX relocates OpenMPI; PMIx still loads
# its plugins from its compiled-in /usr/lib/x86_64-linux-gnu/pmix2, so where that folder
# exists a private mount namespace (unshare -m, as root) puts ours over it.
#   BIN_DIR  the Cuda+MPI build's femxdem: femxdem-mpi of a packed build's bin/, or femxdem
#            of a build tree (build/cuda-mpi; perf/gpu/common.sh)
#   OUT_DIR  gets ranks1.log, ranks2.log and ranks{1,2}_curve.csv, ranks{1,2}_newton.csv
# Knobs: REV100 (the demo's 100-disc REV, common.sh), MESH (4x8), STRAIN (0.002), STEPS (2),
# EXTRA (more fem biaxial options), RUN_DIR (the runs' --out folders RUN_DIR/ranksR; default
# $TMPDIR/femxdem_two_ranks, /tmp without TMPDIR), MPIRUN (an OpenMPI mpirun, where the pack
# has none; default mpirun on PATH), NS (1: the private mount namespace; 0: none).
#   bash perf/gpu/two_ranks_one_gpu.sh build/cuda-mpi out/gpu/ranks
set -u
GPU_ARGS="BIN_DIR OUT_DIR"
. "$(dirname "${BASH_SOURCE[0]}")/common.sh"
gpu_args "$@"
gpu_program femxdem femxdem-mpi femxdem
ldd "$femxdem" | grep -q 'libmpi\.' ||
  gpu_usage "BIN_DIR: $femxdem is not an MPI build (femxdem-mpi of a packed build, or the cuda-mpi preset's build/cuda-mpi)"
gpu_input REV100
R=$(dirname "$BIN_DIR")/root/usr
if [ -x "$R/bin/orterun" ]; then
  export OPAL_PREFIX=$R OMPI_MCA_mca_base_component_path=$R/lib/x86_64-linux-gnu/openmpi/lib/openmpi3
  export LD_LIBRARY_PATH=$R/lib/x86_64-linux-gnu/openmpi/lib:$R/lib/x86_64-linux-gnu/pmix2/lib:$R/lib/x86_64-linux-gnu:${LD_LIBRARY_PATH:-}
  mpirun=$R/bin/orterun
  if [ -d /usr/lib/x86_64-linux-gnu/pmix2 ] && [ -z "${IN_NS:-}" ] && [ "${NS:-1}" = 1 ]; then
    if unshare -m true 2> /dev/null; then
      exec unshare -m bash -c 'mount --bind "$1" /usr/lib/x86_64-linux-gnu/pmix2 && IN_NS=1 exec bash "$2" "$3" "$4"' \
        _ "$R/lib/x86_64-linux-gnu/pmix2" "$GPU_HERE/$GPU_SCRIPT" "$BIN_DIR" "$OUT"
    fi
    echo "note: no private mount namespace here; PMIx plugins of the machine may be used"
  fi
else
  mpirun=${MPIRUN:-$(command -v mpirun)}
  [ -n "$mpirun" ] || gpu_usage "no mpirun: set MPIRUN, or pack an OpenMPI runtime with perf/gpu/pack.sh"
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=${OMPI_MCA_btl:-self,vader} OMPI_MCA_pml=${OMPI_MCA_pml:-ob1}
export OMPI_MCA_mtl=${OMPI_MCA_mtl:-^ofi,psm,psm2} OMPI_MCA_osc=${OMPI_MCA_osc:-^ucx}
gpu_line name
echo "mpirun: $mpirun; femxdem: $femxdem"
"$mpirun" --oversubscribe -np 2 hostname || { echo "OpenMPI does not start here"; exit 1; }
runs=${RUN_DIR:-${TMPDIR:-/tmp}/femxdem_two_ranks}
mkdir -p "$runs" || gpu_usage "RUN_DIR: cannot make the folder $runs"
rm -f "$OUT"/ranks[12]_curve.csv "$OUT"/ranks[12]_newton.csv
for n in 1 2; do
  SECONDS=0
  "$mpirun" --oversubscribe -np $n ${LD_LIBRARY_PATH:+-x LD_LIBRARY_PATH} "$femxdem" fem biaxial \
    --mesh "${MESH:-4x8}" --rev "$REV100" --tangent frozen --strain "${STRAIN:-0.002}" \
    --steps "${STEPS:-2}" --inertial 1e-4 ${EXTRA:-} --out "$runs/ranks$n" --overwrite > "$OUT/ranks$n.log" 2>&1
  echo "ranks $n: exit $? after $SECONDS s"
  grep -E '^\[|^DEM work|^exchange|^MPI' "$OUT/ranks$n.log" | cut -c1-230
  cp "$runs/ranks$n/curve.csv" "$OUT/ranks${n}_curve.csv" 2> /dev/null
  cp "$runs/ranks$n/newton.csv" "$OUT/ranks${n}_newton.csv" 2> /dev/null
done
# Largest |q/sigma0| difference, 2 ranks against 1 (Cuda atomics: round-off, not bits).
for n in 1 2; do
  [ -f "$OUT/ranks${n}_curve.csv" ] || { echo "no curve of the run on $n rank(s): see $OUT/ranks$n.log"; exit 1; }
done
paste -d, "$OUT/ranks1_curve.csv" "$OUT/ranks2_curve.csv" | awk -F, 'NR > 1 {
  n = NF / 2; d = $2 - $(n + 2); if (d < 0) d = -d; if (d > m) m = d }
  END { printf "max |q/sigma0 (2 ranks) - q/sigma0 (1 rank)| = %.3g\n", m }'
