// Not built by CMake: the translation unit perf/gpu/sass_offline.sh compiles to look at the
// DEM kernel's machine code without a GPU. It instantiates the Cuda DemAdvanceKernel in
// fp64 and fp32-contact form with the default launch bounds (128 threads, 4 blocks per SM).
#include "batch/DemAdvanceKernel.hpp"

namespace {
template <class K> void launch(K& k, int revs) {
  Kokkos::TeamPolicy<Kokkos::Cuda, Kokkos::LaunchBounds<128, 4>, femxdem::batch::InScratchLevel<0>>
      policy(revs, 128);
  policy = policy.set_scratch_size(0, Kokkos::PerTeam(K::scratchBytes(400)));
  Kokkos::parallel_for("dem", policy, k);
}
} // namespace

void probeFp64(femxdem::batch::DemAdvanceKernel<Kokkos::Cuda, double>& k) {
  launch(k, 16);
}
void probeFp32(femxdem::batch::DemAdvanceKernel<Kokkos::Cuda, double, float>& k) {
  launch(k, 16);
}
