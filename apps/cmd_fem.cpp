// `femxdem fem ...`: the FEM layer with analytic materials. Parses options, refuses bad
// input before any work, prints one progress line per converged step.
#include "apps/Commands.hpp"
#include "apps/DemOptions.hpp"
#include "apps/KokkosSession.hpp"

#include "batch/RevStateFile.hpp"
#include "coupling/DemMaterial.hpp"

#include "fem/AnalyticMaterials.hpp"
#include "fem/Biaxial.hpp"
#include "fem/Gmsh.hpp"
#include "fem/Output.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <regex>
#include <stdexcept>
#include <string>

namespace femxdem::apps {

namespace {

struct BiaxialArgs {
  std::string material = "neo-hookean";
  double E = 1000.0;
  double nu = 0.3;
  double sigma0 = 1.0;
  std::string mesh = "8x16";
  std::string msh;
  double strain = 0.05;
  int steps = 50;
  int isotropicSteps = 4;
  std::string tangent = "exact";
  std::string out;
  bool overwrite = false;
  int maxCuts = 8;
  int maxIterations = 25;
  // FEM x DEM: a REV at every Gauss point (paper §4).
  std::string rev;
  std::vector<int> saveRevs; // Gauss points whose REV states are written
  double newtonTol = 0;      // 0: the solver's default (analytic) or 1e-3 (DEM)
  DemOptions dem;
};

fem::Mesh loadMesh(const BiaxialArgs& a) {
  if (!a.msh.empty()) return fem::readGmsh(a.msh);
  std::smatch m;
  if (!std::regex_match(a.mesh, m, std::regex(R"((\d+)x(\d+))")))
    throw std::invalid_argument("--mesh '" + a.mesh +
                                "' must be NXxNY, e.g. 8x16 (FD128) or 8x8 (FD64)");
  return fem::structuredRectangle(std::stoi(m[1]), std::stoi(m[2]), 1.0, 2.0);
}

using DemMaterial = coupling::DemMaterial<Kokkos::DefaultExecutionSpace>;

int runBiaxialCommand(const BiaxialArgs& a) {
  // Everything that can be refused is checked before the first Newton iteration.
  fem::Mesh mesh = loadMesh(a);
  const bool dem = !a.rev.empty();
  std::unique_ptr<KokkosSession> kokkos;
  std::unique_ptr<fem::BatchedMaterial> material;
  DemMaterial* demMaterial = nullptr;
  double sigma0 = a.sigma0;
  fem::BiaxialOptions o;
  if (dem) {
    const auto rev = batch::readRevState(a.rev);
    if (!rev.prepared)
      throw std::invalid_argument("--rev " + a.rev + " is not a prepared REV (rev prepare)");
    for (int g : a.saveRevs)
      if (g < 0 || g >= mesh.numGaussPoints())
        throw std::invalid_argument("--save-revs: Gauss point " + std::to_string(g) +
                                    " outside [0, " + std::to_string(mesh.numGaussPoints()) + ")");
    sigma0 = rev.params.sigma0; // the REVs are at sigma0: the isotropic state is theirs
    const std::vector<std::string> names{"numerical", "initial", "frozen"};
    if (std::find(names.begin(), names.end(), a.tangent) == names.end())
      throw std::invalid_argument("--tangent '" + a.tangent +
                                  "' with --rev: use numerical, initial or frozen");
    kokkos = std::make_unique<KokkosSession>(a.dem.threads);
    coupling::DemMaterialOptions mo;
    mo.controls = a.dem.controls;
    mo.maxStepsPerRev = a.dem.maxSteps;
    mo.numericalCopies = a.tangent == "numerical";
    std::vector<batch::RevState> revs(mesh.numGaussPoints(), rev);
    auto m = std::make_unique<DemMaterial>(revs, mo);
    demMaterial = m.get();
    material = std::move(m);
    // The REVs hold sigma0 at F = I: the pressure is applied at once, in equilibrium.
    o.isotropicSteps = 1;
    // Newton cannot converge below the REVs' equilibrium noise (~1e-4 sigma0 in stress,
    // ~1e-7 in strain): residual 1e-3 of the internal forces, increments 1e-5 of the sample
    // diagonal (1% of a 1e-3 axial strain step).
    o.solver.residualTol = a.newtonTol > 0 ? a.newtonTol : 1e-3;
    o.solver.incrementTol = 1e-5;
  } else {
    fem::ElasticConstants c{a.E, a.nu};
    material = fem::makeAnalyticMaterial(a.material, mesh.numGaussPoints(), c);
    o.isotropicSteps = a.isotropicSteps;
    if (a.newtonTol > 0) o.solver.residualTol = a.newtonTol;
  }
  o.sigma0 = sigma0;
  o.strain = a.strain;
  o.steps = a.steps;
  o.solver.tangent = fem::tangentIndex(*material, a.tangent);
  o.solver.maxCuts = a.maxCuts;
  o.solver.maxIterations = a.maxIterations;
  fem::checkBiaxial(mesh, o);
  fem::ResultWriter writer(a.out, mesh,
                           {"eps1", "q_over_sigma0", "sigma1", "sigma2", "eps_v", "time", "stage",
                            "step", "iterations", "cuts"},
                           a.overwrite);
  if (dem)
    std::printf("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s, tangent "
                "%s, sigma0=%g, strain=%g in %d steps, inertial number %.1e -> %s\n",
                mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(),
                material->name().c_str(), a.tangent.c_str(), sigma0, a.strain, a.steps,
                a.dem.controls.inertialNumber, a.out.c_str());
  else
    std::printf("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s (E=%g, "
                "nu=%g, tangent %s), sigma0=%g, strain=%g in %d steps -> %s\n",
                mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(),
                material->name().c_str(), a.E, a.nu, a.tangent.c_str(), a.sigma0, a.strain, a.steps,
                a.out.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  auto onPoint = [&](const fem::Solver& s, const fem::StepReport* r, const fem::BiaxialPoint& p) {
    writer.writeStep(s, p.time,
                     {p.eps1, p.qOverSigma0, p.sigma1, p.sigma2, p.epsV, p.time,
                      static_cast<double>(p.stage), static_cast<double>(p.step),
                      static_cast<double>(p.iterations), static_cast<double>(p.cuts)});
    if (!r) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string extra;
    if (demMaterial) {
      const auto& st = demMaterial->stats();
      extra = "  REVs active " + std::to_string(st.lastActive) + "/" +
              std::to_string(mesh.numGaussPoints()) + "  REV-steps " + std::to_string(st.revSteps);
      if (p.stage == 1 && p.eps1 > 0) {
        const double eta = el * std::max(0.0, a.strain - p.eps1) / p.eps1;
        extra += "  ETA " + std::to_string(static_cast<long long>(eta)) + "s";
      }
      for (int g : a.saveRevs)
        batch::writeRevState(a.out + "/rev_gp" + std::to_string(g) + ".h5",
                             demMaterial->revState(g));
    }
    std::printf("[%-9s step %3d  lf %.4f] eps1 %.5f  q/sigma0 %+.6f  newton %d (res %.1e)%s  "
                "%.2fs%s\n",
                r->stage.c_str(), r->step, r->loadFactor, p.eps1, p.qOverSigma0, p.iterations,
                r->residuals.back(), p.cuts ? ("  cuts " + std::to_string(p.cuts)).c_str() : "", el,
                extra.c_str());
    std::fflush(stdout);
  };
  fem::runBiaxial(mesh, *material, o, onPoint);
  writer.finish();
  std::printf("done: %s/%s, %s, %s\n", a.out.c_str(), fem::ResultWriter::kCurve,
              fem::ResultWriter::kH5, fem::ResultWriter::kXdmf);
  return 0;
}

} // namespace

void addFemCommands(CLI::App& root) {
  auto* fem = root.add_subcommand("fem", "FEM layer with analytic materials");
  fem->require_subcommand(1);
  auto args = std::make_shared<BiaxialArgs>();
  auto* b = fem->add_subcommand("biaxial", "Biaxial compression of the paper's Fig. 6 "
                                           "(width 1, height 2)");
  b->add_option("--material", args->material, "elastic | neo-hookean")
      ->check(CLI::IsMember({"elastic", "neo-hookean"}))
      ->capture_default_str();
  b->add_option("--E", args->E, "Young's modulus")->capture_default_str();
  b->add_option("--nu", args->nu, "Poisson ratio")->capture_default_str();
  b->add_option("--sigma0", args->sigma0, "lateral pressure (compression positive)")
      ->capture_default_str();
  auto* mesh = b->add_option("--mesh", args->mesh,
                             "structured NXxNY Q8 mesh (8x8 = FD64, "
                             "8x16 = FD128)")
                   ->capture_default_str();
  b->add_option("--msh", args->msh, "gmsh .msh (2.2 or 4.1) with groups bottom,right,top,left")
      ->check(CLI::ExistingFile)
      ->excludes(mesh);
  b->add_option("--strain", args->strain, "final axial strain eps1")->capture_default_str();
  b->add_option("--steps", args->steps, "steps of the axial stage")->capture_default_str();
  b->add_option("--iso-steps", args->isotropicSteps, "steps of the isotropic stage")
      ->capture_default_str();
  b->add_option("--tangent", args->tangent,
                "exact | initial (analytic); numerical | initial | frozen (with --rev)")
      ->capture_default_str();
  b->add_option("--max-cuts", args->maxCuts, "step halvings allowed per step")
      ->capture_default_str();
  b->add_option("--max-iterations", args->maxIterations, "Newton iterations before a step is cut")
      ->capture_default_str();
  b->add_option("--out", args->out, "output directory")->required();
  b->add_flag("--overwrite", args->overwrite, "replace results of an earlier run in --out");
  b->add_option("--rev", args->rev,
                "FEM x DEM: a prepared REV file; every Gauss point starts from it");
  b->add_option("--save-revs", args->saveRevs,
                "Gauss points (4 e + g) whose REV state is written to DIR/rev_gpN.h5")
      ->delimiter(',');
  b->add_option("--newton-tol", args->newtonTol,
                "relative residual of Newton (default 1e-9 analytic, 1e-3 with --rev: the "
                "REV stresses carry ~1e-4 sigma0 of equilibrium noise)");
  addDemOptions(b, args->dem);
  b->callback([args]() {
    try {
      runBiaxialCommand(*args);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "femxdem fem biaxial: error: %s\n", e.what());
      throw CLI::RuntimeError(1);
    }
  });
}

} // namespace femxdem::apps
