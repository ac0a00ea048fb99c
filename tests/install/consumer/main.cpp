// consumer REV.h5: reads a REV with femxdem's library, shortens it by 0.1 % in one batch
// and prints sigma_yy / sigma0 before and after.
#include "batch/RevBatch.hpp"
#include "batch/RevStateFile.hpp"

#include <Kokkos_Core.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer REV.h5\n");
    return 2;
  }
  Kokkos::initialize(argc, argv);
  int code = 0;
  {
    using Batch = femxdem::batch::RevBatch<Kokkos::DefaultExecutionSpace>;
    const auto state = femxdem::batch::readRevState(argv[1]);
    Batch::Config cfg;
    cfg.maxParticles = state.numParticles();
    cfg.params = state.params;
    Batch batch(cfg);
    batch.load(0, state);
    batch.imposeIncrement({{0, 0, 0, -1e-3}});
    const auto report = batch.advance(20000000);
    const double before = state.stress[3] / state.params.sigma0;
    const double after = batch.stresses()[0][3] / state.params.sigma0;
    std::printf("sigma_yy/sigma0 %.6f -> %.6f in %lld DEM steps\n", before, after,
                static_cast<long long>(report.maxStepsOneRev));
    code = report.notConverged == 0 && after > before ? 0 : 1;
  }
  Kokkos::finalize();
  return code;
}
