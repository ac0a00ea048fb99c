// `femxdem bench rev`: particle-steps per second of the batched DEM (perf/ benchmark 1).
// `femxdem bench fem`: the same for the REV evaluations of coupled steps, and where their
// time goes.
#include "apps/Commands.hpp"
#include "apps/DemOptions.hpp"
#include "apps/KokkosSession.hpp"
#include "batch/BiaxialTest.hpp"
#include "batch/RevBatch.hpp"
#include "batch/RevPreparation.hpp"
#include "batch/RevStateFile.hpp"
#include "coupling/DemMaterial.hpp"
#include "fem/Material.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::apps {
namespace {

// The REV a bench replicates: a file (--rev), else one prepared from --particles, --seed.
struct BenchRev {
  std::string rev;
  int particles = 400;
  unsigned long long seed = 1;
};

void addBenchRevOptions(CLI::App* app, BenchRev& o, const std::string& revHelp) {
  app->add_option("--rev", o.rev, revHelp);
  app->add_option("--particles", o.particles, "discs of the prepared REV (without --rev)")
      ->capture_default_str()
      ->check(finiteIn(16, batch::kMaxParticlesPerRev));
  app->add_option("--seed", o.seed, "seed of the prepared REV")
      ->capture_default_str()
      ->check(finiteIn(0, 9e18));
}

batch::RevState benchRev(const BenchRev& o) {
  if (!o.rev.empty()) return batch::readRevState(o.rev);
  return batch::prepareFromSeeds<Kokkos::DefaultHostExecutionSpace>(
      batch::RevParams{}, o.particles, {o.seed}, batch::DemControls{}, 20000000)[0];
}

struct BenchOptions {
  int batchSize = 16;
  long long steps = 2000;
  int repeats = 5;
  int threads = 0;
  std::string backend = "default";
  BenchRev source;
  std::string state = "isotropic";
  double shearStrain = 0.02;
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
  batch::RevState base = benchRev(o.source);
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

struct FemBenchOptions {
  int points = 256; // FD64's Gauss points
  BenchRev source;
  int steps = 5;
  int iterations = 8;
  double strainStep = 6e-4; // fem biaxial's default step: 3 % in 50
  double inertial = 1e-4;
  std::string tangent = "frozen";
  // fem biaxial's --tangent-update: "attempt" (its default with REVs), a tangent with a
  // step's first evaluation only; "iteration", with all but its last.
  std::string tangentUpdate = "attempt";
  double frozenTol = 1e-6; // fem biaxial's --frozen-tol
  int threads = 0;
};

// The REV work of coupled steps without the macro solve: `points` REVs (a mesh's Gauss
// points), each step `iterations` evaluations as Newton makes them with the REVs going on
// from the last iterate (the default of fem biaxial --rev): the first imposes the step's
// axial strain increment (and half of it laterally, the sample's dilation), each next one
// a correction of -0.5 times the last (a linearly converging Newton, as with the frozen
// tangent), the first with a tangent (all but the last with --tangent-update iteration);
// then the step is committed. Every point gets
// the same F, so the REVs of one file come to rest alike: the pre-peak workload of a
// homogeneous sample, the best case of a batch's equilibrium exits.
void benchFem(const FemBenchOptions& o) {
  if (o.tangent != "frozen" && o.tangent != "initial")
    throw std::invalid_argument("--tangent " + o.tangent +
                                ": the bench's REVs have no numerical tangent's copies; use "
                                "frozen or initial");
  if (o.tangentUpdate != "attempt" && o.tangentUpdate != "iteration")
    throw std::invalid_argument("--tangent-update " + o.tangentUpdate +
                                ": use attempt (a tangent per step) or iteration");
  KokkosSession kokkos(o.threads);
  using Exec = Kokkos::DefaultExecutionSpace;
  const batch::RevState base = benchRev(o.source);
  if (!base.prepared)
    throw std::invalid_argument("--rev " + o.source.rev + " is not a prepared REV (rev prepare)");
  coupling::DemMaterialOptions mo;
  mo.controls.inertialNumber = o.inertial;
  mo.numericalCopies = false;
  mo.continueIterates = true;
  mo.frozen.tolerance = o.frozenTol;
  const auto tb = std::chrono::steady_clock::now();
  coupling::DemMaterial<Exec> m(std::vector<batch::RevState>(o.points, base), mo);
  const double buildS =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
  const int tangent = fem::tangentIndex(m, o.tangent);
  const std::size_t n = static_cast<std::size_t>(o.points);
  std::vector<double> F(4 * n), cauchy, dC;
  for (std::size_t g = 0; g < n; ++g)
    F[4 * g] = F[4 * g + 3] = 1.0;
  const auto before = m.stats();
  double commitS = 0, wallS = 0;
  std::vector<double> stepRates;
  for (int s = 0; s < o.steps; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto ps0 = m.stats().particleSteps;
    double d = o.strainStep;
    for (int k = 0; k < o.iterations; ++k, d *= -0.5) {
      for (std::size_t g = 0; g < n; ++g)
        F[4 * g] += 0.5 * d, F[4 * g + 3] -= d; // compression: eps_yy < 0
      const bool withTangent =
          o.tangentUpdate == "attempt" ? k == 0 && o.iterations > 1 : k + 1 < o.iterations;
      m.evaluate(F, cauchy, withTangent ? &dC : nullptr, tangent);
    }
    const auto tc = std::chrono::steady_clock::now();
    m.commit();
    const auto t1 = std::chrono::steady_clock::now();
    commitS += std::chrono::duration<double>(t1 - tc).count();
    const double stepS = std::chrono::duration<double>(t1 - t0).count();
    wallS += stepS;
    stepRates.push_back(double(m.stats().particleSteps - ps0) / stepS);
  }
  const auto& st = m.stats();
  const double evalS = st.seconds - before.seconds;
  const double advS = st.advanceSeconds - before.advanceSeconds;
  const double tanS = st.tangentSeconds - before.tangentSeconds;
  const double ps = double(st.particleSteps - before.particleSteps);
  const double revSteps = double(st.revSteps - before.revSteps);
  const long long evals = static_cast<long long>(st.evaluations - before.evaluations);
  std::sort(stepRates.begin(), stepRates.end());
  std::printf("femxdem bench fem: backend %s (concurrency %d), %d REVs of %d discs, %d steps of "
              "%d evaluations (axial strain step %g, I %g, tangent %s per %s, CG %g); built in "
              "%.2f s\n",
              Exec::name(), Exec::concurrency(), o.points, base.numParticles(), o.steps,
              o.iterations, o.strainStep, o.inertial, o.tangent.c_str(),
              o.tangentUpdate == "attempt" ? "step" : "iteration", o.frozenTol, buildS);
  std::printf("  %lld evaluations, %.3g REV-steps (%.0f per REV per evaluation), %.3f s: "
              "advancing the REVs %.3f s (%.1f %%), frozen tangents %.3f s (%.1f %%), host "
              "copies %.3f s (%.1f %%), commits %.3f s (%.1f %%)\n",
              evals, revSteps, revSteps / double(n) / double(std::max(evals, 1LL)), wallS, advS,
              100 * advS / wallS, tanS, 100 * tanS / wallS, evalS - advS - tanS,
              100 * (evalS - advS - tanS) / wallS, commitS, 100 * commitS / wallS);
  std::printf("  particle-steps/s: %.3e while advancing, %.3e over the steps (median step "
              "%.3e)\n",
              advS > 0 ? ps / advS : 0.0, ps / wallS, stepRates[stepRates.size() / 2]);
  std::printf("advance_particle_steps_per_s=%.6e\n", advS > 0 ? ps / advS : 0.0);
  std::printf("particle_steps_per_s=%.6e\n", ps / wallS);
  std::printf("fixed_fraction=%.4f\n", 1.0 - advS / wallS);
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
  r->add_option("--steps", o->steps, "DEM steps per timed run")
      ->capture_default_str()
      ->check(finiteIn(1, 1e9));
  r->add_option("--repeats", o->repeats, "timed runs (median reported)")
      ->capture_default_str()
      ->check(finiteIn(1, 1000));
  r->add_option("--threads", o->threads, "OpenMP threads")->check(finiteIn(0, 4096));
  r->add_option("--backend", o->backend, "default | serial")->capture_default_str();
  addBenchRevOptions(r, o->source, "prepared REV file to replicate (else one is prepared)");
  r->add_option("--state", o->state,
                "isotropic (as prepared) | sheared (after a biaxial compression to "
                "--shear-strain)")
      ->capture_default_str();
  r->add_option("--shear-strain", o->shearStrain, "axial strain of the sheared state")
      ->capture_default_str();
  r->add_option("--skin", o->skin,
                skinHelp() + "; a speed knob: it changes which pairs are listed and how often, "
                             "not the contact forces")
      ->capture_default_str();
  addPrecisionOption(r, o->precision);
  addKernelOption(r, o->kernel);
  r->callback(guarded([o]() { bench(*o); }));

  auto f = std::make_shared<FemBenchOptions>();
  auto* fm = b->add_subcommand(
      "fem", "particle-steps per second of the REV evaluations of coupled steps, and their "
             "split (advance, frozen tangent, host copies, commit)");
  fm->add_option("--points", f->points,
                 "REVs, one per Gauss point (FD64 256, FD106 416, FD128 512)")
      ->capture_default_str()
      ->check(finiteIn(1, 1e6));
  addBenchRevOptions(fm, f->source, "prepared REV file at every point (else one is prepared)");
  fm->add_option("--steps", f->steps, "coupled steps timed")
      ->capture_default_str()
      ->check(finiteIn(1, 1e6));
  fm->add_option("--iterations", f->iterations, "evaluations per step (Newton iterations)")
      ->capture_default_str()
      ->check(finiteIn(1, 1000));
  fm->add_option("--strain-step", f->strainStep, "axial strain imposed per step")
      ->capture_default_str()
      ->check(finiteIn(1e-8, 0.05));
  fm->add_option("--inertial", f->inertial, "inertial number of the imposed increments")
      ->capture_default_str()
      ->check(finiteIn(1e-7, 1e-1));
  fm->add_option("--tangent", f->tangent, "frozen | initial")->capture_default_str();
  fm->add_option("--tangent-update", f->tangentUpdate,
                 "attempt: a tangent with each step's first evaluation (fem biaxial's default "
                 "with --rev); iteration: with all but its last")
      ->capture_default_str();
  fm->add_option("--frozen-tol", f->frozenTol,
                 "relative residual of the frozen tangent's CG (fem biaxial's default)")
      ->capture_default_str()
      ->check(finiteIn(1e-14, 1e-1));
  fm->add_option("--threads", f->threads, "OpenMP threads")->check(finiteIn(0, 4096));
  fm->callback(guarded([f]() { benchFem(*f); }));
}

} // namespace femxdem::apps
