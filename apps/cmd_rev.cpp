// `femxdem rev ...`: make, load, deform and inspect single REVs.
#include "apps/Commands.hpp"
#include "apps/DemOptions.hpp"
#include "apps/InputChecks.hpp"
#include "apps/KokkosSession.hpp"
#include "batch/RevBatch.hpp"
#include "batch/RevPreparation.hpp"
#include "batch/RevStateFile.hpp"
#include "io/OutputFiles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

namespace femxdem::apps {
namespace {

using Exec = Kokkos::DefaultExecutionSpace;
using Batch = batch::RevBatch<Exec>;

void printSummary(const batch::RevSummary& s, const batch::RevParams& p, const char* title) {
  std::printf("%s\n", title);
  std::printf("  particles          %d\n", s.particles);
  std::printf("  packing fraction   %.4f\n", s.packingFraction);
  std::printf("  contacts           %d (cohesive %d, tensile f_n<0 %d)\n", s.contacts,
              s.cohesiveContacts, s.tensileContacts);
  std::printf("  coordination       z = %.3f without %d rattlers (%.3f with)\n", s.coordination,
              s.rattlers, s.coordinationAll);
  std::printf("  f_n / (a sigma0)   min %.4f  mean %.4f  max %.4f\n",
              s.minFn / (p.meanDiameter * p.sigma0), s.meanFn / (p.meanDiameter * p.sigma0),
              s.maxFn / (p.meanDiameter * p.sigma0));
  std::printf("  stress / sigma0    xx %.5f  yy %.5f  xy %.5f  (compression positive)\n",
              s.stress[0] / p.sigma0, s.stress[3] / p.sigma0,
              0.5 * (s.stress[1] + s.stress[2]) / p.sigma0);
  std::printf("  F                  [%.6f %.6f; %.6f %.6f]\n", s.F[0], s.F[1], s.F[2], s.F[3]);
  if (s.unbalanced >= 0) std::printf("  unbalanced force   %.3e\n", s.unbalanced);
}

// CSV of x,y,r (a header line of names optional; fields separated by ',', ';', tabs or
// blanks), positions absolute in [0,LX)x[0,LY). Every other line holds exactly three numbers.
batch::RevState readCsvPacking(const std::string& path, double lx, double ly,
                               const batch::RevParams& params) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open --from-csv file '" + path + "'");
  batch::RevState s;
  s.params = params;
  std::string line;
  int lineNo = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++lineNo;
    if (trimmed(line).empty() || trimmed(line)[0] == '#') continue;
    for (char& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t') ch = ' ';
    std::vector<std::string> fields;
    std::istringstream ls(line);
    for (std::string f; ls >> f;)
      fields.push_back(f);
    // The first line is a header only if none of its fields is a number: a data row with a
    // typo is an error, not a header.
    if (first) {
      first = false;
      double v = 0;
      bool anyNumber = false;
      for (const auto& f : fields)
        anyNumber = anyNumber || parseFiniteNumber(f, v);
      if (!anyNumber) continue;
    }
    if (fields.size() != 3)
      throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": " +
                               std::to_string(fields.size()) +
                               " fields; --from-csv expects three per line: x,y,r");
    s.x.push_back(numberAt(fields[0], path, lineNo, "x"));
    s.y.push_back(numberAt(fields[1], path, lineNo, "y"));
    s.r.push_back(numberAt(fields[2], path, lineNo, "r"));
  }
  if (s.r.empty()) throw std::runtime_error("--from-csv " + path + " holds no discs");
  if (!(lx > 0) || !(ly > 0) || !std::isfinite(lx) || !std::isfinite(ly))
    throw std::runtime_error("--cell LX,LY must be two positive numbers");
  s.H = {lx, 0, 0, ly};
  s.H0 = s.H;
  batch::setMeanDiameterFromRadii(s);
  try {
    batch::validatePacking(s);
  } catch (const std::exception& e) {
    throw std::runtime_error("--from-csv " + path + ": " + e.what());
  }
  s.vx.assign(s.r.size(), 0), s.vy.assign(s.r.size(), 0), s.omega.assign(s.r.size(), 0);
  return s;
}

struct PrepareOptions {
  int particles = 400;
  unsigned long long seed = 1;
  std::string out;
  std::string csv;
  std::vector<double> cell;
  batch::RevParams params;
  double initialPacking = 0.5;
  std::string bonds = "dense";
  DemOptions dem;
};

batch::BondStage bondStageFromName(const std::string& name) {
  if (name == "dense") return batch::BondStage::Dense;
  if (name == "loose") return batch::BondStage::Loose;
  if (name == "dense-contacts") return batch::BondStage::DenseContacts;
  if (name == "frictionless") return batch::BondStage::Frictionless;
  throw std::runtime_error("--bonds must be dense, loose, dense-contacts or frictionless, not '" +
                           name + "'");
}

void runPrepare(const PrepareOptions& o) {
  io::checkOutputs({{"--from-csv", o.csv}}, {{"--out", o.out}});
  if (o.csv.empty() && !o.cell.empty())
    throw std::invalid_argument("--cell sizes the cell of a --from-csv packing; a generated "
                                "packing (no --from-csv) makes its own: leave --cell out");
  checkLoadingRate(o.dem.controls);
  const auto bonds = bondStageFromName(o.bonds);
  KokkosSession kokkos(o.dem.threads);
  batch::RevState start;
  if (!o.csv.empty()) {
    if (o.cell.size() != 2) throw std::runtime_error("--from-csv needs --cell LX,LY");
    start = readCsvPacking(o.csv, o.cell[0], o.cell[1], o.params);
  } else {
    start = batch::generateLoosePacking(o.params, o.particles, o.seed, o.initialPacking);
    batch::setMeanDiameterFromRadii(start);
  }
  start.seed = o.seed;
  Batch::Config cfg;
  cfg.numRevs = 1;
  cfg.maxParticles = start.numParticles();
  cfg.params = start.params;
  cfg.controls = o.dem.controls;
  cfg.controls.bonds = bonds;
  Batch batch(cfg);
  batch.load(0, start);
  std::printf("femxdem rev prepare: %d discs, R_max/R_min %.2f, kappa %.0f, kn/kt %.2f, mu %.2f, "
              "p* %.2f, sigma0 %g, dt %.4g, damping %.2f, backend %s\n",
              start.numParticles(), cfg.params.radiusRatio, cfg.params.kappa, cfg.params.knOverKt,
              cfg.params.mu, cfg.params.pstar, cfg.params.sigma0, batch.timeStep(),
              cfg.controls.localDamping, Exec::name());
  const auto rep = batch::prepareIsotropic(batch, o.dem.maxSteps);
  const char* bonded = bonds == batch::BondStage::Loose ? ", bonds" : "";
  std::printf("  stage 1a (mu = 0%s, compaction to 0.9 sigma0): %lld steps, %.2f s\n", bonded,
              static_cast<long long>(rep.compaction.maxStepsOneRev), rep.compaction.seconds);
  std::printf("  stage 1b (mu = 0%s, relaxation at sigma0)   : %lld steps, %.2f s\n", bonded,
              static_cast<long long>(rep.relaxation.maxStepsOneRev), rep.relaxation.seconds);
  std::printf("  stage 2  (mu, %s, relaxation)       : %lld steps, %.2f s\n",
              bonds == batch::BondStage::Dense || bonds == batch::BondStage::Loose
                  ? "cohesion"
                  : "bonds of stage 1b only",
              static_cast<long long>(rep.cohesion.maxStepsOneRev), rep.cohesion.seconds);
  if (rep.notConverged)
    throw std::runtime_error("preparation did not reach equilibrium within --max-steps " +
                             std::to_string(o.dem.maxSteps) +
                             "; raise it or loosen --tol-unbalanced/--tol-stress");
  auto state = batch.extract(0);
  state.seed = o.seed;
  state.prepared = true;
  auto summary = batch.summary(0);
  printSummary(summary, cfg.params, "prepared REV:");
  const bool allCohesive = summary.cohesiveContacts == summary.contacts;
  std::printf("  Fig. 5 checks      every contact cohesive: %s; every f_n > 0: %s (%d tensile)\n",
              allCohesive ? "yes" : "NO", summary.tensileContacts == 0 ? "yes" : "no",
              summary.tensileContacts);
  batch::writeRevState(o.out, state);
  std::printf("wrote %s\n", o.out.c_str());
}

struct DeformOptions {
  std::string rev, out;
  std::vector<double> grad;
  DemOptions dem;
};

void runDeform(const DeformOptions& o) {
  if (o.grad.size() != 4) throw std::runtime_error("--grad needs four numbers HXX,HXY,HYX,HYY");
  for (double g : o.grad)
    checkFinite("--grad", g);
  io::checkOutputs({{"--rev", o.rev}}, {{"--out", o.out}});
  checkLoadingRate(o.dem.controls);
  KokkosSession kokkos(o.dem.threads);
  auto state = batch::readRevState(o.rev);
  Batch::Config cfg;
  cfg.maxParticles = state.numParticles();
  cfg.params = state.params;
  cfg.controls = o.dem.controls;
  Batch batch(cfg);
  batch.load(0, state);
  checkIncrement(state.F, o.grad, batch.strainRate() * batch.timeStep(), o.dem.maxSteps,
                 o.dem.controls.inertialNumber);
  batch.imposeIncrement({{o.grad[0], o.grad[1], o.grad[2], o.grad[3]}});
  const auto rep = batch.advance(o.dem.maxSteps);
  if (rep.notConverged)
    throw std::runtime_error("the REV did not reach equilibrium within --max-steps; the result "
                             "was not written");
  std::printf("femxdem rev deform: increment [%g %g; %g %g] in %lld DEM steps (%.2f s), "
              "inertial number %.1e\n",
              o.grad[0], o.grad[1], o.grad[2], o.grad[3],
              static_cast<long long>(rep.maxStepsOneRev), rep.seconds, batch.inertialNumber());
  printSummary(batch.summary(0), cfg.params, "deformed REV:");
  auto out = batch.extract(0);
  out.seed = state.seed;
  out.prepared = state.prepared;
  batch::writeRevState(o.out, out);
  std::printf("wrote %s\n", o.out.c_str());
}

struct InfoOptions {
  std::string rev;
};

void runInfo(const InfoOptions& o) {
  auto s = batch::readRevState(o.rev);
  auto sum = batch::summarize(s);
  printSummary(sum, s.params, (o.rev + ":").c_str());
}

} // namespace

void addRevCommands(CLI::App& root) {
  auto* rev = root.add_subcommand("rev", "single REVs: prepare, deform, inspect");
  rev->require_subcommand(1);

  auto prep = std::make_shared<PrepareOptions>();
  auto* p = rev->add_subcommand("prepare", "make an isotropic REV at sigma0 (paper §3, Fig. 5)");
  p->add_option("--particles", prep->particles, "number of discs")->capture_default_str();
  p->add_option("--seed", prep->seed, "random seed")
      ->capture_default_str()
      ->check(finiteIn(0, 9e18));
  p->add_option("--out", prep->out, "REV file to write (HDF5)")->required();
  p->add_option("--kappa", prep->params.kappa, "k_n / sigma0")
      ->capture_default_str()
      ->check(positive());
  p->add_option("--kn-kt,--kn_kt", prep->params.knOverKt, "k_n / k_t")
      ->capture_default_str()
      ->check(positive());
  p->add_option("--mu", prep->params.mu, "friction coefficient")
      ->capture_default_str()
      ->check(nonNegative());
  p->add_option("--pstar", prep->params.pstar, "cohesion number |f_c|/(a sigma0)")
      ->capture_default_str()
      ->check(nonNegative());
  p->add_option("--sigma0", prep->params.sigma0, "confining pressure")
      ->capture_default_str()
      ->check(positive());
  p->add_option("--radius-ratio", prep->params.radiusRatio, "R_max / R_min")
      ->capture_default_str()
      ->check(finiteIn(1, 100));
  p->add_option("--initial-packing", prep->initialPacking,
                "packing fraction of the loose random start")
      ->capture_default_str()
      ->check(finiteIn(0, 0.9, true, false));
  p->add_option("--from-csv", prep->csv, "start from discs x,y,r in a CSV file");
  p->add_option("--cell", prep->cell, "cell size LX,LY for --from-csv")
      ->delimiter(',')
      ->check(positive());
  p->add_option("--compaction-band", prep->dem.controls.compactionBand,
                "compaction at the I = 1e-2 cap until |sigma - sigma0| < band sigma0, then "
                "proportional servo (0: servo gain tied to the cell's wave transit)")
      ->capture_default_str()
      ->check(finiteIn(0, 1));
  p->add_option("--compaction-tol", prep->dem.controls.compactionTol,
                "equilibrium tolerance (unbalanced force, stress/sigma0) ending the frictionless "
                "relaxation; the frictional stage then meets --tol-unbalanced/--tol-stress "
                "(0: those already in the frictionless stage)")
      ->capture_default_str()
      ->check(finiteIn(0, 1, false, true));
  p->add_option("--bonds", prep->bonds,
                "when contacts get their cohesive bonds: dense (once the frictionless packing "
                "is dense at sigma0, to its contacts and those made while friction settles "
                "it), loose (from the loose gas on: the attraction acts while the packing is "
                "made), dense-contacts (the dense frictionless packing's contacts only) or "
                "frictionless (those contacts, settled before friction is switched on)")
      ->capture_default_str()
      ->check(CLI::IsMember({"dense", "loose", "dense-contacts", "frictionless"}));
  addDemOptions(p, prep->dem);
  p->callback(guarded([prep]() { runPrepare(*prep); }));

  auto def = std::make_shared<DeformOptions>();
  auto* d = rev->add_subcommand("deform", "impose a displacement-gradient increment");
  d->add_option("--rev", def->rev, "REV file to start from")->required();
  d->add_option("--grad", def->grad, "increment HXX,HXY,HYX,HYY")->required()->delimiter(',');
  d->add_option("--out", def->out, "REV file to write")->required();
  addDemOptions(d, def->dem);
  d->callback(guarded([def]() { runDeform(*def); }));

  auto info = std::make_shared<InfoOptions>();
  auto* i = rev->add_subcommand("info", "print what a REV file holds");
  i->add_option("--rev", info->rev, "REV file")->required();
  i->callback(guarded([info]() { runInfo(*info); }));
}

} // namespace femxdem::apps
