// `femxdem rev tangent`: the tangent operators of one REV (issue 5, batch/RevTangent.hpp).
#include "apps/Commands.hpp"
#include "apps/DemOptions.hpp"
#include "apps/KokkosSession.hpp"
#include "batch/RevStateFile.hpp"
#include "batch/RevTangent.hpp"
#include "io/OutputFiles.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::apps {
namespace {

using Exec = Kokkos::DefaultExecutionSpace;
using Batch = batch::RevBatch<Exec>;

struct TangentOptions {
  std::string rev;
  std::string method = "numerical";
  std::vector<double> grad{0, 0, 0, 0};
  double eps = 0;
  bool central = false;
  bool fem = false;
  std::string csv;
  DemOptions dem;
};

// The tangent as a 4 x 4 CSV table: row a, column b holds d sigma_a / d h_b / sigma0 (REV
// stress, compression positive; order xx xy yx yy), what the printed matrix shows.
std::string tangentCsv(const batch::Tangent& T, double sigma0) {
  static const char* names[4] = {"xx", "xy", "yx", "yy"};
  std::string text = "sigma,d_hxx,d_hxy,d_hyx,d_hyy\n";
  char buf[64];
  for (int a = 0; a < 4; ++a) {
    text += names[a];
    for (int b = 0; b < 4; ++b) {
      std::snprintf(buf, sizeof buf, ",%.17g", T[4 * a + b] / sigma0);
      text += buf;
    }
    text += "\n";
  }
  return text;
}

void runTangent(const TangentOptions& o) {
  if (o.grad.size() != 4) throw std::runtime_error("--grad needs four numbers HXX,HXY,HYX,HYY");
  for (double g : o.grad)
    if (!std::isfinite(g)) throw std::runtime_error("--grad must be finite numbers");
  if (!(o.eps >= 0) || !std::isfinite(o.eps))
    throw std::runtime_error("--eps must be a finite number >= 0 (0: the default rule)");
  io::checkOutputs({{"--rev", o.rev}}, {{"--csv", o.csv, true}});
  checkLoadingRate(o.dem.controls);
  KokkosSession kokkos(o.dem.threads);
  const auto state = batch::readRevState(o.rev);
  const auto& p = state.params;
  batch::TangentLayout layout;
  layout.differences = o.central ? batch::Differences::Central : batch::Differences::Forward;
  Batch::Config cfg;
  cfg.numRevs = o.method == "numerical" ? layout.numRevs() : 1;
  cfg.maxParticles = state.numParticles();
  cfg.params = p;
  cfg.controls = o.dem.controls;
  Batch b(cfg);
  b.load(0, state);
  // The base increment and, for the numerical tangent, each perturbed copy of it.
  std::vector<double> reach = o.grad;
  if (o.method == "numerical")
    for (double& g : reach)
      g += (g < 0 ? -1 : 1) * (o.eps > 0 ? o.eps : 0.0);
  checkIncrement(state.F, reach, b.strainRate() * b.timeStep(), o.dem.maxSteps,
                 o.dem.controls.inertialNumber);
  const std::array<double, 4> h{o.grad[0], o.grad[1], o.grad[2], o.grad[3]};
  batch::Tangent T{};
  std::printf("femxdem rev tangent: %s, method %s, %d discs, backend %s\n", o.rev.c_str(),
              o.method.c_str(), state.numParticles(), Exec::name());
  if (o.method == "numerical") {
    batch::NumericalTangentOptions opt;
    opt.differences = layout.differences;
    opt.epsilon = o.eps;
    opt.maxStepsPerRev = o.dem.maxSteps;
    const auto res = batch::numericalTangent(b, layout, {h}, opt);
    T = res.tangent[0];
    std::printf("  %s differences, eps %.3g, base increment h = [%g %g; %g %g]\n",
                o.central ? "central" : "forward", res.epsilon[0], h[0], h[1], h[2], h[3]);
    std::printf("  cost: %lld REV-steps in %lld launches (%d REVs, %.2f s)\n",
                static_cast<long long>(res.report.revSteps),
                static_cast<long long>(res.report.launches), layout.numRevs(), res.report.seconds);
  } else if (o.method == "frozen" || o.method == "initial") {
    if (h != std::array<double, 4>{0, 0, 0, 0}) {
      b.imposeIncrement({h});
      if (b.advance(o.dem.maxSteps).notConverged)
        throw std::runtime_error("the REV did not reach equilibrium under --grad");
    }
    if (o.method == "initial" &&
        (state.F != std::array<double, 4>{1, 0, 0, 1} || h != std::array<double, 4>{0, 0, 0, 0}))
      std::printf("  note: this REV is not a prepared one (F != I or --grad given): 'initial' "
                  "is the frozen-contact tangent of the state, the tangent a computation "
                  "starting from it would keep\n");
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = batch::frozenTangent(b, {0});
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    T = res.tangent[0];
    std::printf("  frozen contacts: %d springs between %d non-rattler discs, CG %d iterations "
                "(largest of 4 solves), residual %.1e, %.3f s\n",
                res.contacts[0], res.particles[0], res.iterations[0], res.residual[0], sec);
  } else {
    throw std::runtime_error("--method must be numerical, initial or frozen");
  }
  std::printf("d sigma_a / d h_b / sigma0 (REV stress, compression positive; rows a, columns b, "
              "order xx xy yx yy):\n%s",
              batch::formatTangent(T, p.sigma0).c_str());
  if (o.fem)
    std::printf("FEM material tangent d sigma_a / d F_b / sigma0 (tension positive, "
                "fem/Material.hpp) = minus the above:\n%s",
                batch::formatTangent(batch::materialTangent(T), p.sigma0).c_str());
  if (!o.csv.empty()) {
    io::writeTextAtomically(o.csv, tangentCsv(T, p.sigma0));
    std::printf("wrote %s\n", o.csv.c_str());
  }
}

} // namespace

void addTangentCommands(CLI::App& root) {
  auto* rev = root.get_subcommand("rev");
  auto opt = std::make_shared<TangentOptions>();
  auto* t = rev->add_subcommand("tangent", "tangent operator d sigma / d h of a REV (issue 5)");
  t->add_option("--rev", opt->rev, "REV file")->required();
  t->add_option("--method", opt->method, "numerical | initial | frozen")
      ->check(CLI::IsMember({"numerical", "initial", "frozen"}))
      ->capture_default_str();
  t->add_option("--grad", opt->grad,
                "base increment HXX,HXY,HYX,HYY (numerical: the increment differentiated; "
                "frozen: applied before freezing)")
      ->delimiter(',');
  t->add_option("--eps", opt->eps, "numerical: perturbation (0: max(0.01 max|h|, 1e-5))")
      ->capture_default_str()
      ->check(finiteIn(0, 0.01));
  t->add_flag("--central", opt->central, "numerical: central differences (8 copies)");
  t->add_flag("--fem", opt->fem, "also print the FEM-facing tangent (tension positive)");
  t->add_option("--csv", opt->csv, "also write the printed matrix (/ sigma0) as a 4 x 4 table");
  addDemOptions(t, opt->dem);
  t->callback(guarded([opt]() { runTangent(*opt); }));
}

} // namespace femxdem::apps
