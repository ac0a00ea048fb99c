// `femxdem bench rev`: particle-steps per second of the batched DEM (perf/ benchmark 1).
#include "apps/Commands.hpp"
#include "apps/DemOptions.hpp"
#include "apps/KokkosSession.hpp"
#include "batch/BiaxialTest.hpp"
#include "batch/RevBatch.hpp"
#include "batch/RevPreparation.hpp"
#include "batch/RevStateFile.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::apps {
namespace {

struct BenchOptions {
  int batchSize = 16;
  int particles = 400;
  long long steps = 2000;
  int repeats = 5;
  int threads = 0;
  std::string backend = "default";
  std::string rev;
  std::string state = "isotropic";
  double shearStrain = 0.02;
  unsigned long long seed = 1;
  batch::ContactPrecision precision = batch::ContactPrecision::fp64;
  double skin = batch::DemControls{}.skin; // Verlet skin / mean diameter
  batch::KernelOptions kernel;             // --kernel NAME=VALUE
};

// The sheared, cohesive state of a biaxial test (issue 7): the REV compressed vertically at
// sigma_xx = sigma0 to eps1 = strain (default 2 %, past the peak near 0.8 %, where contacts
// slide and part of the cohesive bonds are broken). Driven at I = 1e-4, ten times the
// default rate, since only the state's structure matters here, not its exact curve.
batch::RevState shear(const batch::RevState& isotropic, double strain) {
  batch::BiaxialOptions bo;
  bo.strain = strain;
  bo.pointEvery = strain / 4;
  batch::DemControls dc;
  dc.inertialNumber = 1e-4;
  const auto res = batch::runBiaxial<Kokkos::DefaultHostExecutionSpace>(
      isotropic, bo, dc, [](const batch::BiaxialPoint&) {});
  if (res.end != batch::BiaxialEnd::Completed)
    throw std::runtime_error("--state sheared: the biaxial test stopped: " + res.message);
  return res.final;
}

template <class Exec> void runBench(const BenchOptions& o, const batch::RevState& base) {
  typename batch::RevBatch<Exec>::Config cfg;
  cfg.numRevs = o.batchSize;
  cfg.maxParticles = base.numParticles();
  cfg.params = base.params;
  cfg.controls.contactPrecision = o.precision;
  cfg.controls.skin = o.skin;
  cfg.controls.kernel = o.kernel;
  batch::RevBatch<Exec> b(cfg);
  for (int r = 0; r < o.batchSize; ++r)
    b.load(r, base);
  b.commit();
  // An increment larger than the timed steps can apply: every REV stays in its deforming
  // phase (contacts sliding, the cell changing) for exactly `steps` steps.
  const double dF = 2.0 * o.steps * b.strainRate() * b.timeStep(0);
  std::vector<std::array<double, 4>> inc(o.batchSize, {0.5 * dF, 0, 0, -dF});
  std::vector<double> rates;
  batch::AdvanceReport last;
  for (int k = 0; k < o.repeats + 1; ++k) { // the first run warms up
    b.restore();
    b.imposeIncrement(inc);
    last = b.advance(o.steps);
    if (k > 0) rates.push_back(static_cast<double>(last.particleSteps) / last.seconds);
  }
  std::sort(rates.begin(), rates.end());
  const double median = rates[rates.size() / 2];
  std::printf("femxdem bench rev: backend %s (concurrency %d), batch %d, particles %d, steps %lld, "
              "repeats %d, state %s, precision %s\n",
              Exec::name(), Exec::concurrency(), o.batchSize, base.numParticles(), o.steps,
              o.repeats, o.state.c_str(), contactPrecisionName(o.precision));
  std::printf("  per run: %.4f s, %lld launches; rates min %.3e median %.3e max %.3e\n",
              last.seconds, static_cast<long long>(last.launches), rates.front(), median,
              rates.back());
  std::printf("rev_steps_per_s=%.6e\n", median / base.numParticles());
  std::printf("particle_steps_per_s=%.6e\n", median);
}

void bench(const BenchOptions& o) {
  if (o.batchSize < 1 || o.steps < 1 || o.repeats < 1)
    throw std::invalid_argument("--batch, --steps and --repeats must be positive");
  if (o.state != "isotropic" && o.state != "sheared")
    throw std::invalid_argument("--state must be 'isotropic' or 'sheared'");
  if (!(o.shearStrain > 0 && o.shearStrain < 0.5))
    throw std::invalid_argument("--shear-strain must be in (0, 0.5)");
  KokkosSession kokkos(o.threads);
  batch::RevState base;
  if (!o.rev.empty()) {
    base = batch::readRevState(o.rev);
  } else {
    base = batch::prepareFromSeeds<Kokkos::DefaultHostExecutionSpace>(
        batch::RevParams{}, o.particles, {o.seed}, batch::DemControls{}, 20000000)[0];
  }
  if (o.state == "sheared") base = shear(base, o.shearStrain);
  if (o.backend == "default") {
    runBench<Kokkos::DefaultExecutionSpace>(o, base);
  } else if (o.backend == "serial") {
#ifdef KOKKOS_ENABLE_SERIAL
    runBench<Kokkos::Serial>(o, base);
#else
    throw std::invalid_argument("--backend serial: this build has no Serial backend");
#endif
  } else {
    throw std::invalid_argument("--backend must be 'default' (" +
                                std::string(Kokkos::DefaultExecutionSpace::name()) +
                                ") or 'serial'");
  }
}

} // namespace

void addBenchCommands(CLI::App& root) {
  auto* b = root.add_subcommand("bench", "throughput benchmarks");
  b->require_subcommand(1);
  auto o = std::make_shared<BenchOptions>();
  auto* r = b->add_subcommand("rev", "particle-steps per second of a batch of REVs");
  // A batch of 1e5 REVs of 400 discs is about 15 GB of device memory: beyond any one GPU.
  r->add_option("--batch", o->batchSize, "number of REVs")
      ->capture_default_str()
      ->check(finiteIn(1, 1e5));
  r->add_option("--particles", o->particles, "discs per REV (ignored with --rev)")
      ->capture_default_str()
      ->check(finiteIn(16, batch::kMaxParticlesPerRev));
  r->add_option("--steps", o->steps, "DEM steps per timed run")
      ->capture_default_str()
      ->check(finiteIn(1, 1e9));
  r->add_option("--repeats", o->repeats, "timed runs (median reported)")
      ->capture_default_str()
      ->check(finiteIn(1, 1000));
  r->add_option("--threads", o->threads, "OpenMP threads")->check(finiteIn(0, 4096));
  r->add_option("--backend", o->backend, "default | serial")->capture_default_str();
  r->add_option("--rev", o->rev, "prepared REV file to replicate (else one is prepared)");
  r->add_option("--state", o->state,
                "isotropic (as prepared) | sheared (after a biaxial compression to "
                "--shear-strain)")
      ->capture_default_str();
  r->add_option("--shear-strain", o->shearStrain, "axial strain of the sheared state")
      ->capture_default_str();
  r->add_option("--seed", o->seed, "seed of the prepared REV")
      ->capture_default_str()
      ->check(finiteIn(0, 9e18));
  r->add_option("--skin", o->skin,
                skinHelp() + "; a speed knob: it changes which pairs are listed and how often, "
                             "not the contact forces")
      ->capture_default_str();
  addPrecisionOption(r, o->precision);
  addKernelOption(r, o->kernel);
  r->callback(guarded([o]() { bench(*o); }));
}

} // namespace femxdem::apps
