// The set-up of a `femxdem fem biaxial` run (apps/FemRun.hpp): options checked, mesh read,
// material built (the REVs of this rank), the checkpoint of --resume read back.
#include "apps/BuildInfo.hpp"
#include "apps/FemRun.hpp"
#include "apps/FemRunOutput.hpp"
#include "apps/Say.hpp"

#include "batch/RevPreparation.hpp"
#include "batch/RevStateFile.hpp"
#include "coupling/DemMaterial.hpp"

#include "fem/AnalyticMaterials.hpp"
#include "fem/Checkpoint.hpp"
#include "fem/CompositeMaterial.hpp"
#include "fem/Gmsh.hpp"
#include "fem/InitialStress.hpp"
#include "io/OutputFiles.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace femxdem::apps {

std::string rankFileName(int rank) {
  return "rank" + std::to_string(rank) + ".h5";
}

std::string revSetSuffix(std::size_t set) {
  return set == 0 ? std::string() : "_" + std::to_string(set);
}

std::size_t FemRun::numRevs() const {
  std::size_t n = 0;
  for (const auto& set : revSets)
    n += set.material->numPoints();
  return n;
}

coupling::DemMaterialStats FemRun::revStats() const {
  coupling::DemMaterialStats t;
  for (const auto& set : revSets) {
    const auto& s = set.material->stats();
    t.evaluations = std::max(t.evaluations, s.evaluations); // every set in every evaluation
    t.revSteps += s.revSteps, t.lockstepRevSteps += s.lockstepRevSteps;
    t.particleSteps += s.particleSteps, t.lastActive += s.lastActive;
    t.lastFallbacks += s.lastFallbacks, t.fallbacks += s.fallbacks;
    t.tangentEvaluations += s.tangentEvaluations;
    t.lastUnjammed += s.lastUnjammed, t.unjammed += s.unjammed;
    t.seconds += s.seconds, t.advanceSeconds += s.advanceSeconds;
    t.tangentSeconds += s.tangentSeconds;
  }
  return t;
}

coupling::ExchangeStats FemRun::revExchange() const {
  coupling::ExchangeStats t;
  for (const auto& set : revSets) {
    const auto& x = set.material->exchange();
    t.evaluations += x.evaluations; // each set's collectives are calls of their own
    t.lastBytesSent += x.lastBytesSent, t.lastBytesReceived += x.lastBytesReceived;
    t.localSeconds += x.localSeconds, t.exchangeSeconds += x.exchangeSeconds;
  }
  return t;
}

const std::vector<std::string>& curveColumns() {
  static const std::vector<std::string> columns{"eps1",       "q_over_sigma0", "sigma1", "sigma2",
                                                "eps_v",      "time",          "stage",  "step",
                                                "iterations", "cuts"};
  return columns;
}

const std::vector<std::string>& solveCurveColumns() {
  static const std::vector<std::string> columns{"time", "stage", "step", "iterations", "cuts"};
  return columns;
}

namespace {

fem::Mesh loadMesh(const BiaxialArgs& a, const FemRun& run) {
  if (run.problemFile) {
    const ProblemFile& p = *run.problemFile;
    if (p.meshFile.empty()) return fem::structuredRectangle(p.nx, p.ny, p.width, p.height);
    if (!std::filesystem::is_regular_file(p.meshFile))
      throw std::invalid_argument(a.problem + ": [mesh] file " + p.meshFile +
                                  " does not exist (or is not a file); it is read relative "
                                  "to the problem file's folder");
    return fem::readGmsh(p.meshFile);
  }
  if (!a.msh.empty()) {
    if (!std::filesystem::is_regular_file(a.msh))
      throw std::invalid_argument("--msh " + a.msh + " does not exist (or is not a file)");
    return fem::readGmsh(a.msh);
  }
  std::smatch m;
  if (!std::regex_match(a.mesh, m, std::regex(R"(([1-9]\d{0,3})x([1-9]\d{0,3}))")))
    throw std::invalid_argument("--mesh '" + a.mesh +
                                "' must be NXxNY with 1 to 9999 elements a side, e.g. 8x16 "
                                "(FD128) or 8x8 (FD64)");
  return fem::structuredRectangle(std::stoi(m[1]), std::stoi(m[2]), 1.0, 2.0);
}

// The GPU of this rank: one rank per GPU, local rank modulo the GPUs of the node
// (docs/parallel.md); -1 on host backends.
int deviceOfRank(const coupling::Communicator& comm) {
#ifdef KOKKOS_ENABLE_CUDA
  const int gpus = Kokkos::Cuda::detect_device_count();
  if (gpus < 1) throw std::runtime_error("this Cuda build of femxdem found no GPU");
  return comm.localRank() % gpus;
#else
  (void)comm;
  return -1;
#endif
}

// The problem file's [material] as the options it stands for; refused where the command line
// names the material too.
void applyProblemMaterial(BiaxialArgs& a, const CLI::App& cmd, const ProblemFile& p) {
  if (!p.hasMaterial) return;
  for (const char* o : {"--material", "--E", "--nu", "--rev", "--rev-seeds"})
    if (givenOption(cmd, o))
      throw std::invalid_argument(std::string(o) + " and the [material] of " + a.problem +
                                  " both name the material: give it in one place");
  if (!p.rev.empty()) {
    a.rev = p.rev;
    a.revSeeds = p.revSeeds;
    return;
  }
  if (p.law != "elastic" && p.law != "neo-hookean")
    throw std::invalid_argument(a.problem + ": [material] law = '" + p.law +
                                "': use elastic or neo-hookean (or rev = \"REV.h5\")");
  a.material = p.law;
  if (!std::isnan(p.E)) a.E = p.E;
  if (!std::isnan(p.nu)) a.nu = p.nu;
  if (!(a.E > 0 && std::isfinite(a.E)))
    throw std::invalid_argument(a.problem + ": [material] E = " + formatted("%g", a.E) +
                                " must be a positive modulus");
  if (!(a.nu > -1 && a.nu < 0.5))
    throw std::invalid_argument(a.problem + ": [material] nu = " + formatted("%g", a.nu) +
                                " must lie in (-1, 0.5)");
}

// Whether a region of the problem has REVs ([material.REGION] rev = ...).
bool regionalRevs(const FemRun& run) {
  if (!run.problemFile) return false;
  for (const auto& [region, spec] : run.problemFile->regionMaterials)
    if (!spec.rev.empty()) return true;
  return false;
}

// Options that the material makes meaningless are refused, not ignored: the DEM's with an
// analytic law, the analytic law's and the isotropic state's with REVs.
void checkMaterialOptions(const BiaxialArgs& a, const CLI::App& cmd, bool dem) {
  const std::string from = a.problem.empty() ? "--rev " + a.rev : "the REVs of " + a.problem;
  if (dem) {
    for (const char* o : {"--material", "--E", "--nu"})
      if (givenOption(cmd, o))
        throw std::invalid_argument(std::string(o) + " with " + from +
                                    ": the REVs are the material; leave " + o + " out");
    if (givenOption(cmd, "--sigma0"))
      throw std::invalid_argument("--sigma0 with " + from +
                                  ": the REVs hold the sigma0 they were prepared at (rev info "
                                  "shows it); prepare REVs at another with rev prepare --sigma0");
    if (givenOption(cmd, "--iso-steps"))
      throw std::invalid_argument("--iso-steps with " + from +
                                  ": the REVs hold sigma0 at F = I, so the isotropic stage is "
                                  "one step in equilibrium; leave --iso-steps out");
    return;
  }
  for (const char* o :
       {"--inertial", "--dt-factor", "--damping", "--tol-unbalanced", "--tol-stress", "--skin",
        "--max-steps", "--precision", "--kernel", "--save-revs", "--rev-iterates", "--frozen-tol"})
    if (givenOption(cmd, o))
      throw std::invalid_argument(std::string(o) + " sets the REVs (--rev); the analytic " +
                                  a.material + " law has none: leave " + o +
                                  " out, or give the REVs");
}

// What results.h5 records of how it was made (fem::ResultWriter::writeProvenance).
std::vector<std::pair<std::string, std::string>> provenance(BiaxialArgs a, const FemRun& run) {
  std::vector<std::pair<std::string, std::string>> p{
      {"femxdem", buildDescription()},    {"version", buildVersion()},
      {"git_commit", buildCommit()},      {"build", buildConfig()},
      {"command", run.command()},         {"mesh", run.mesh.source},
      {"mesh_fingerprint", run.meshPrint}};
  // Not the number of MPI ranks nor the threads: neither changes a result
  // (coupling/DistributedMaterial.hpp), and the results of 1 and 2 ranks are the same file.
  visitRunSettings(a, [&](const char* key, auto& field) {
    p.emplace_back(std::string("setting ") + key, settingText(field));
  });
  if (run.dem()) p.emplace_back("rev_fingerprint", run.revPrint);
  // Each set of REVs: rev_* for the first, rev1_*, rev2_*, ... for the others.
  for (std::size_t k = 0; k < run.revSets.size(); ++k) {
    const auto& rev = run.revSets[k].rev;
    const auto& q = rev.params;
    const std::string pre = k == 0 ? "rev_" : "rev" + std::to_string(k) + "_";
    if (k > 0) p.emplace_back(pre + "regions", run.revSets[k].regions);
    p.emplace_back(pre + "particles", std::to_string(rev.numParticles()));
    for (const auto& [name, value] : {std::pair<const char*, double>{"sigma0", q.sigma0},
                                      {"kn", q.kn()},
                                      {"kt", q.kt()},
                                      {"mu", q.mu},
                                      {"fc", q.fc()},
                                      {"density", q.density},
                                      {"mean_diameter", q.meanDiameter}})
      p.emplace_back(pre + name, settingText(value));
  }
  if (run.solve()) p.emplace_back("problem_fingerprint", run.problemPrint);
  return p;
}

// The options that need no file: refused before anything is read. Sets the defaults that
// depend on the material (a REV at every point or an analytic law).
void checkOptions(BiaxialArgs& a, const CLI::App& cmd, FemRun& run) {
  std::string& checkpoint = run.checkpoint;
  const bool solve = cmd.get_name() == "solve";
  if (solve && a.resume.empty() && a.problem.empty())
    throw std::invalid_argument("no problem file: femxdem fem solve PROBLEM.toml --out DIR "
                                "(examples/ has some; docs/problems.md), or --resume DIR");
  // Recorded as an absolute path: a resume from another folder finds it.
  if (!a.problem.empty())
    a.problem = std::filesystem::absolute(a.problem).lexically_normal().string();
  checkpoint = a.resume.empty() ? "" : resumeSettings(a, cmd);
  if (solve != !a.problem.empty())
    throw std::invalid_argument("--resume " + a.resume + ": the run there is a fem " +
                                (solve ? "biaxial" : "solve") +
                                " run; go on with it with femxdem fem " +
                                (solve ? "biaxial" : "solve") + " --resume " + a.resume);
  if (solve) {
    run.problemFile = readProblemFile(a.problem);
    if (checkpoint.empty()) applyProblemMaterial(a, cmd, *run.problemFile);
  }
  const bool dem = !a.rev.empty() || regionalRevs(run);
  checkMaterialOptions(a, cmd, dem);
  // A coupled run imposes its REVs' increments at the paper's quasi-static bound I = 1e-4
  // unless told otherwise (docs/validation.md, "Through the peak", measures its error
  // against 2.5e-5); rev and dem commands keep DemControls' 1e-5.
  if (checkpoint.empty() && dem && cmd.get_option("--inertial")->count() == 0)
    a.dem.controls.inertialNumber = 1e-4;
  if (dem && gRoot) checkLoadingRate(a.dem.controls);
  if (a.tangent.empty()) a.tangent = dem ? "frozen" : "exact";
  if (a.quasiNewton != "secant" && a.quasiNewton != "none" && a.quasiNewton != "anderson")
    throw std::invalid_argument("--quasi-newton '" + a.quasiNewton +
                                "': use anderson, secant or none");
  // docs/design.md, "What an iteration's tangent costs": with REVs the frozen tangent of the
  // committed state steers a step's iterations as well as a new one each iteration, and
  // computing it is most of a GPU's REV time.
  if (a.tangentUpdate.empty())
    a.tangentUpdate =
        dem && (a.tangent == "frozen" || a.tangent == "initial") ? "attempt" : "iteration";
  if (a.tangentUpdate != "iteration" && a.tangentUpdate != "attempt")
    throw std::invalid_argument("--tangent-update '" + a.tangentUpdate +
                                "': use iteration or attempt");
  if (a.noiseFactor < 0) a.noiseFactor = dem ? 2.0 : 0.0;
  if (!(a.noiseFactor == 0 || (a.noiseFactor >= 1 && a.noiseFactor <= 100)))
    throw std::invalid_argument("--noise-factor " + formatted("%g", a.noiseFactor) +
                                ": accept a step at this many times the residual's measured "
                                "noise, 0 (off) or in [1, 100] (default 2 with --rev)");
  // docs/design.md, "Newton through the noise of the REVs": where a 100-disc REV's band
  // keeps the residual at 1.3e-2 of the reactions on FD106 however small the step.
  if (a.maxFloor < 0) a.maxFloor = dem ? 3e-2 : 0.0;
  // docs/design.md, "When the iterations show the floor": past the peak the frozen tangent
  // converges linearly, a few per cent an iteration.
  if (a.extraIterations < 0) a.extraIterations = dem ? 15 : 0;
  if (a.out.empty()) throw std::invalid_argument("--out DIR (or --resume DIR) is required");
  if (gRoot) // rank 0 alone writes the results
    io::checkOutputFolder(
        {checkpoint.empty() ? "--out" : "--resume", a.out},
        {{"--rev", a.rev},
         {"--msh", a.msh},
         {"the problem file", a.problem},
         {"the problem's mesh", run.problemFile ? run.problemFile->meshFile : std::string()}});
  if (!(a.frozenTol > 0 && a.frozenTol < 1))
    throw std::invalid_argument("--frozen-tol " + formatted("%g", a.frozenTol) +
                                ": the relative residual of the frozen tangent's CG, in "
                                "(0, 1) (e.g. 1e-6)");
  if (a.checkpointEvery < 1)
    throw std::invalid_argument("--checkpoint-every " + std::to_string(a.checkpointEvery) +
                                ": a number of steps, at least 1");
  if (checkpoint.empty() && !a.overwrite && !fem::CheckpointDir(a.out).latest().empty())
    throw std::invalid_argument("--out " + a.out +
                                " holds the checkpoint of an unfinished run: go on with it "
                                "with --resume " +
                                a.out + ", or pass --overwrite to start again");
  if (checkpoint.empty() && !a.overwrite)
    for (const char* f :
         {fem::ResultWriter::kXdmf, fem::ResultWriter::kH5, fem::ResultWriter::kCurve})
      if (std::filesystem::exists(std::filesystem::path(a.out) / f))
        throw std::invalid_argument("--out " + a.out + " holds " + f +
                                    " of an earlier run: choose another folder, or pass "
                                    "--overwrite to replace its results when this run ends");
}

// [material.REGION]: which material every element has (run.parts, REVs first) and the
// Gauss points of the REVs; nothing where the problem gives no region a material.
void planParts(const BiaxialArgs& a, const CLI::App& cmd, FemRun& run) {
  if (!run.problemFile || run.problemFile->regionMaterials.empty()) return;
  const ProblemFile& pf = *run.problemFile;
  const fem::Mesh& mesh = run.mesh;
  std::string have;
  for (const auto& [name, elements] : mesh.regions)
    have += " '" + name + "'";
  const int ne = mesh.numElements();
  std::vector<int> owner(static_cast<std::size_t>(ne), -1);
  for (std::size_t k = 0; k < pf.regionMaterials.size(); ++k) {
    const auto& [region, spec] = pf.regionMaterials[k];
    const std::string at =
        a.problem + " line " + std::to_string(spec.line) + ": [material." + region + "]";
    const auto it = mesh.regions.find(region);
    if (it == mesh.regions.end())
      throw std::invalid_argument(
          at + ": the mesh " + mesh.source + " has no region '" + region + "' (" +
          (have.empty() ? std::string("it has none: mark them in gmsh with Physical Surface(\"" +
                                      region + "\") = {...}")
                        : "regions present:" + have) +
          ")");
    if (spec.law.empty()) continue;
    if (spec.law != "elastic" && spec.law != "neo-hookean")
      throw std::invalid_argument(at + " law = '" + spec.law +
                                  "': use elastic or neo-hookean (or rev = \"REV.h5\")");
    if (!(spec.E > 0 && std::isfinite(spec.E)) || !(spec.nu > -1 && spec.nu < 0.5))
      throw std::invalid_argument(
          at + ": " + spec.law + " needs E > 0 and nu in (-1, 0.5), both given (E = " +
          formatted("%g", spec.E) + ", nu = " + formatted("%g", spec.nu) + ")");
  }
  for (std::size_t k = 0; k < pf.regionMaterials.size(); ++k)
    for (int e : mesh.regions.at(pf.regionMaterials[k].first)) {
      int& o = owner[static_cast<std::size_t>(e)];
      if (o >= 0)
        throw std::invalid_argument(a.problem + ": " + mesh.elementName(e) + " is in regions '" +
                                    pf.regionMaterials[static_cast<std::size_t>(o)].first +
                                    "' and '" + pf.regionMaterials[k].first +
                                    "', both given a material: give it one");
      o = static_cast<int>(k);
    }
  const bool defaultGiven =
      pf.hasMaterial || givenOption(cmd, "--rev") || givenOption(cmd, "--material");
  std::vector<FemRun::Part> parts;
  MaterialSpec fallback;
  if (!a.rev.empty())
    fallback.rev = a.rev, fallback.revSeeds = a.revSeeds;
  else
    fallback.law = a.material, fallback.E = a.E, fallback.nu = a.nu;
  for (int k = -1; k < static_cast<int>(pf.regionMaterials.size()); ++k) {
    FemRun::Part part;
    part.region = k < 0 ? "elsewhere" : pf.regionMaterials[static_cast<std::size_t>(k)].first;
    part.spec = k < 0 ? fallback : pf.regionMaterials[static_cast<std::size_t>(k)].second;
    for (int e = 0; e < ne; ++e)
      if (owner[static_cast<std::size_t>(e)] == k)
        for (int g = 0; g < 4; ++g)
          part.points.push_back(4 * e + g);
    if (part.points.empty()) continue;
    if (k < 0 && !defaultGiven)
      throw std::invalid_argument(a.problem + ": " + std::to_string(part.points.size() / 4) +
                                  " elements (the first " +
                                  mesh.elementName(part.points.front() / 4) +
                                  ") are in no region with a material: give [material] for "
                                  "them, or a [material.REGION] for their region");
    parts.push_back(std::move(part));
  }
  // REVs first: the composite offers their tangents (fem/CompositeMaterial.hpp).
  std::stable_partition(parts.begin(), parts.end(),
                        [](const FemRun::Part& p) { return !p.spec.rev.empty(); });
  run.parts = std::move(parts);
}

// An analytic law that starts from the geostatic stress sigma (4 per point of the law).
std::unique_ptr<fem::BatchedMaterial> withGeostatic(std::unique_ptr<fem::BatchedMaterial> law,
                                                    const fem::InitialState& initial,
                                                    std::vector<double> sigma) {
  return std::make_unique<fem::InitialStressMaterial>(std::move(law), std::move(sigma),
                                                      "from the geostatic stress (K0 " +
                                                          formatted("%g", initial.k0) + ")");
}

// The material of a problem with a material per region: each set of REVs (built by
// setUpRevs) as a part, first, then an analytic law on each other region.
void buildComposite(FemRun& run) {
  std::vector<fem::MaterialPart> parts;
  const fem::InitialState* initial = &run.problemFile->problem.initial;
  const std::vector<double> sigma =
      initial->geostatic ? fem::geostaticStress(run.mesh, *initial) : std::vector<double>();
  for (auto& set : run.revSets)
    parts.push_back({set.regions, std::move(set.owned), set.points});
  for (const auto& part : run.parts) {
    if (!part.spec.rev.empty()) continue;
    auto law = fem::makeAnalyticMaterial(part.spec.law, part.points.size(),
                                         fem::ElasticConstants{part.spec.E, part.spec.nu});
    if (initial->geostatic) {
      std::vector<double> own;
      for (int g : part.points)
        own.insert(own.end(), &sigma[4 * static_cast<std::size_t>(g)],
                   &sigma[4 * static_cast<std::size_t>(g) + 4]);
      law = withGeostatic(std::move(law), *initial, std::move(own));
    }
    parts.push_back({part.region, std::move(law), part.points});
  }
  run.material = std::make_unique<fem::CompositeMaterial>(
      std::move(parts), static_cast<std::size_t>(run.mesh.numGaussPoints()));
}

// The REVs of this rank's Gauss points, from the --rev file or prepared from --rev-seeds,
// and the DEM materials that advance them: one per set of contact parameters.
void setUpRevs(BiaxialArgs& a, const coupling::Communicator& comm, FemRun& run) {
  const int ranks = comm.size(), rank = comm.rank();
  const fem::Mesh& mesh = run.mesh;
  auto& o = run.options;
  // The REV sources: --rev (--rev-seeds), or one per part with REVs. The sources of one
  // set of contact parameters share a batch, the sets in the order of their first part.
  struct Source {
    std::string file;
    std::vector<int> seeds;
    batch::RevState state;
    std::size_t set;
  };
  std::vector<Source> sources;
  if (run.parts.empty()) {
    sources.push_back({a.rev, a.revSeeds, batch::readRevState(a.rev), 0});
  } else {
    for (const auto& part : run.parts)
      if (!part.spec.rev.empty())
        sources.push_back(
            {part.spec.rev, part.spec.revSeeds, batch::readRevState(part.spec.rev), 0});
  }
  auto& sets = run.revSets;
  for (auto& src : sources) {
    if (!src.state.prepared)
      throw std::invalid_argument((run.parts.empty() ? "--rev " : "REV file ") + src.file +
                                  " is not a prepared REV (rev prepare)");
    const auto& p = src.state.params;
    src.set = sets.size();
    for (std::size_t k = 0; k < sets.size() && src.set == sets.size(); ++k) {
      const auto& q = sets[k].rev.params;
      if (p.kappa == q.kappa && p.knOverKt == q.knOverKt && p.mu == q.mu && p.pstar == q.pstar &&
          p.sigma0 == q.sigma0 && p.density == q.density && p.meanDiameter == q.meanDiameter &&
          p.radiusRatio == q.radiusRatio)
        src.set = k;
    }
    if (src.set == sets.size()) {
      // One macro problem starts from one isotropic state: every set at the same sigma0.
      if (!sets.empty() && p.sigma0 != sets.front().rev.params.sigma0)
        throw std::invalid_argument(
            "the REVs of " + src.file + " were prepared at sigma0 = " + formatted("%g", p.sigma0) +
            " and those of " + sources.front().file + " at " +
            formatted("%g", sets.front().rev.params.sigma0) +
            ": the problem starts from one isotropic state; prepare them at one sigma0 "
            "(rev prepare --sigma0)");
      sets.emplace_back();
      sets.back().rev = src.state;
    }
  }
  // Each set's Gauss points; every Gauss point's REV (its set and its index there).
  std::vector<std::vector<int>> sourceOfRev(sets.size());
  if (run.parts.empty()) {
    sourceOfRev[0].assign(static_cast<std::size_t>(mesh.numGaussPoints()), 0);
  } else {
    std::vector<int> sourceOfPoint(static_cast<std::size_t>(mesh.numGaussPoints()), -1);
    std::size_t s = 0;
    for (const auto& part : run.parts) {
      if (part.spec.rev.empty()) continue;
      auto& set = sets[sources[s].set];
      set.regions += (set.regions.empty() ? "" : "+") + part.region;
      set.points.insert(set.points.end(), part.points.begin(), part.points.end());
      for (int g : part.points)
        sourceOfPoint[static_cast<std::size_t>(g)] = static_cast<int>(s);
      ++s;
    }
    run.revOfPoint.assign(static_cast<std::size_t>(mesh.numGaussPoints()), {-1, -1});
    for (std::size_t k = 0; k < sets.size(); ++k) {
      std::sort(sets[k].points.begin(), sets[k].points.end());
      for (std::size_t r = 0; r < sets[k].points.size(); ++r) {
        const auto g = static_cast<std::size_t>(sets[k].points[r]);
        run.revOfPoint[g] = {static_cast<int>(k), static_cast<int>(r)};
        sourceOfRev[k].push_back(sourceOfPoint[g]);
      }
    }
  }
  for (int g : a.saveRevs) {
    if (g < 0 || g >= mesh.numGaussPoints())
      throw std::invalid_argument("--save-revs: Gauss point " + std::to_string(g) +
                                  " outside [0, " + std::to_string(mesh.numGaussPoints()) + ")");
    if (run.revOf(g).first < 0)
      throw std::invalid_argument("--save-revs: Gauss point " + std::to_string(g) + " (" +
                                  mesh.elementName(g / 4) +
                                  ") has an analytic law, no REV: choose points of the "
                                  "regions with REVs");
  }
  o.sigma0 =
      sets.front().rev.params.sigma0; // the REVs are at sigma0: the isotropic state is theirs
  const std::vector<std::string> names{"numerical", "initial", "frozen", "auto"};
  if (std::find(names.begin(), names.end(), a.tangent) == names.end())
    throw std::invalid_argument("--tangent '" + a.tangent +
                                "' with --rev: use numerical, initial, frozen or auto");
  const int device = deviceOfRank(comm);
  run.kokkos = std::make_unique<KokkosSession>(a.dem.threads, device);
  coupling::DemMaterialOptions mo;
  mo.controls = a.dem.controls;
  mo.maxStepsPerRev = a.dem.maxSteps;
  mo.frozen.tolerance = a.frozenTol;
  mo.numericalCopies = a.tangent == "numerical" || a.tangent == "auto";
  if (a.revIterates.empty()) a.revIterates = mo.numericalCopies ? "restart" : "continue";
  if (a.revIterates != "restart" && a.revIterates != "continue")
    throw std::invalid_argument("--rev-iterates '" + a.revIterates + "': use restart or continue");
  mo.continueIterates = a.revIterates == "continue";
  if (mo.continueIterates && mo.numericalCopies)
    throw std::invalid_argument("--rev-iterates continue with --tangent " + a.tangent +
                                ": the numerical tangent's REV copies start from the "
                                "committed REVs; use --tangent frozen or initial");
  const fem::InitialState* initial = run.solve() ? &run.problemFile->problem.initial : nullptr;
  const auto sigma =
      initial && initial->geostatic ? fem::geostaticStress(mesh, *initial) : std::vector<double>();
  for (std::size_t k = 0; k < sets.size(); ++k) {
    auto& set = sets[k];
    const std::size_t points = sourceOfRev[k].size();
    auto& slice = set.slice;
    try {
      slice = coupling::pointSlice(points, ranks, rank);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(
          "mpirun -np " + std::to_string(ranks) + " with " + mesh.source +
          (set.regions.empty() ? "" : " (the REVs of " + set.regions + ")") + ": " + e.what());
    }
    // Only this rank's REVs exist here (80,000 REVs of 400 discs would be ~4 GB per rank).
    std::vector<batch::RevState> revs(slice.size());
    for (std::size_t r = slice.begin; r < slice.end; ++r)
      revs[r - slice.begin] = sources[static_cast<std::size_t>(sourceOfRev[k][r])].state;
    for (std::size_t si = 0; si < sources.size(); ++si) {
      if (sources[si].set != k || sources[si].seeds.empty()) continue;
      const auto& seedList = sources[si].seeds;
      // One batch prepares the distinct seeds this rank's points need (rev prepare's
      // protocol and default controls); point g takes seed (g mod k). A REV's preparation
      // depends on its seed alone, so a rank prepares what one rank would for its points.
      const std::size_t n = seedList.size();
      std::vector<std::size_t> need;
      for (std::size_t r = slice.begin; r < slice.end; ++r)
        if (sourceOfRev[k][r] == static_cast<int>(si))
          need.push_back(static_cast<std::size_t>(set.pointOfRev(r)) % n);
      if (need.empty()) continue;
      std::sort(need.begin(), need.end());
      need.erase(std::unique(need.begin(), need.end()), need.end());
      std::vector<std::uint64_t> seeds;
      for (std::size_t i : need)
        seeds.push_back(static_cast<std::uint64_t>(seedList[i]));
      const auto& from = sources[si].state;
      const auto t0 = std::chrono::steady_clock::now();
      const auto prepared = batch::prepareFromSeeds<Kokkos::DefaultExecutionSpace>(
          from.params, from.numParticles(), seeds, batch::DemControls{}, a.dem.maxSteps);
      for (std::size_t r = slice.begin; r < slice.end; ++r) {
        if (sourceOfRev[k][r] != static_cast<int>(si)) continue;
        const std::size_t g = static_cast<std::size_t>(set.pointOfRev(r));
        const auto at = std::lower_bound(need.begin(), need.end(), g % n) - need.begin();
        revs[r - slice.begin] = prepared[static_cast<std::size_t>(at)];
      }
      say("prepared %zu REVs of %d discs (seeds", need.size(), from.numParticles());
      for (std::uint64_t seed : seeds)
        say(" %llu", static_cast<unsigned long long>(seed));
      say(") with the parameters of %s in %.1f s%s; Gauss point g takes the (g mod %zu)-th\n",
          sources[si].file.c_str(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
          ranks > 1 ? " on rank 0 (each rank those of its points)" : "", n);
    }
    if (!sigma.empty()) {
      // Every run, a resumed one too: the material's kept initial tangents are those of the
      // REVs it is built from, so a resume builds it from the same states.
      std::vector<std::array<double, 4>> target(slice.size());
      double lo = 1e300, hi = -1e300;
      for (std::size_t r = 0; r < points; ++r) {
        const std::size_t g = static_cast<std::size_t>(set.pointOfRev(r));
        lo = std::min(lo, -sigma[4 * g + 3]), hi = std::max(hi, -sigma[4 * g + 3]);
        if (r >= slice.begin && r < slice.end) // Love-Weber: compression positive
          target[r - slice.begin] = {-sigma[4 * g], -sigma[4 * g + 1], -sigma[4 * g + 2],
                                     -sigma[4 * g + 3]};
      }
      const auto t0 = std::chrono::steady_clock::now();
      batch::AdvanceReport rep;
      revs = batch::prestressRevs<Kokkos::DefaultExecutionSpace>(revs, target, a.dem.controls,
                                                                 a.dem.maxSteps, &rep);
      say("took the REVs%s to the geostatic stress (sigma_v/sigma0 %.4g to %.4g, K0 %g) in "
          "%.1f s, %.3g DEM steps per REV%s\n",
          sets.size() > 1 ? (" of " + set.regions).c_str() : "", lo / o.sigma0, hi / o.sigma0,
          initial->k0, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
          revs.empty() ? 0.0 : double(rep.revSteps) / double(revs.size()),
          ranks > 1 ? " on rank 0 (each rank its own)" : "");
    }
    set.owned = std::make_unique<Material>(comm, points, slice, revs, mo);
    set.material = set.owned.get();
    run.placement.push_back(static_cast<std::int64_t>(slice.begin));
    run.placement.push_back(static_cast<std::int64_t>(slice.end));
  }
  run.placement.push_back(device);
  if (run.parts.empty()) run.material = std::move(sets.front().owned);
  // The REVs hold sigma0 at F = I: the pressure is applied at once, in equilibrium.
  o.isotropicSteps = 1;
  // Past the peak the REVs' response is stick-slip: a Newton correction makes contacts
  // slide and the residual wanders at 1e-3..1e-2 of the reactions however small the
  // step (docs/validation.md, "Through the peak": at 1e-3 a 2x4 run creeps to a halt
  // at eps1 = 2.8 % in steps of 1e-6; at 1e-2 it reaches 3 % without a cut, its curve
  // within the path scatter of the 1e-3 runs). Increments: 1e-5 of the sample
  // diagonal (1 % of a 1e-3 axial strain step).
  o.solver.residualTol = a.newtonTol > 0 ? a.newtonTol : 1e-2;
  o.solver.incrementTol = 1e-5;
}

// --resume: the checkpoint's solver state, this rank's REVs (restored when the run starts)
// and newton.csv so far; refused where the checkpoint is not this run's.
void readResumeCheckpoint(const BiaxialArgs& a, const coupling::Communicator& comm, FemRun& run) {
  const int ranks = comm.size(), rank = comm.rank();
  const std::string& checkpoint = run.checkpoint;
  const fem::Mesh& mesh = run.mesh;
  auto& resume = run.resume;
  run.resumeFile =
      std::make_unique<io::Hdf5File>(io::Hdf5File::openRead(checkpoint + "/" + kStateFile));
  auto& f = *run.resumeFile;
  if (f.readAttributeString("/options", "mesh_fingerprint") != run.meshPrint)
    throw std::invalid_argument("--resume " + a.resume + ": the mesh " + mesh.source +
                                " is not the one the run started with (its nodes, elements "
                                "or groups differ)");
  if (f.readAttributeString("/options", "rev_fingerprint") != run.revPrint)
    throw std::invalid_argument("--resume " + a.resume + ": the REV file " + a.rev +
                                " no longer holds the REV the run started with; restore it "
                                "or start a new run");
  if (run.solve() && f.readAttributeString("/options", "problem_fingerprint") != run.problemPrint)
    throw std::invalid_argument("--resume " + a.resume + ": the problem file " + a.problem +
                                " no longer says what it said when the run started (its mesh, "
                                "material or stages differ); restore it or start a new run");
  const std::int64_t runRanks = f.readAttributeInt("/parallel", "ranks");
  if (runRanks != ranks)
    throw std::invalid_argument(
        "--resume " + a.resume + ": the run was started on " + std::to_string(runRanks) +
        " MPI rank(s), this one has " + std::to_string(ranks) +
        "; its REVs are checkpointed per rank, so resume it with the same number (" +
        (runRanks == 1 ? std::string("without mpirun, or mpirun -np 1")
                       : "mpirun -np " + std::to_string(runRanks)) +
        ")");
  resume.state = fem::readBiaxialState(f, "/fem");
  if (resume.state.solver.u.size() != 2 * static_cast<std::size_t>(mesh.numNodes()) ||
      resume.state.solver.F.size() != 4 * static_cast<std::size_t>(mesh.numGaussPoints()))
    throw std::invalid_argument(
        f.path() + ": its solver state (" + std::to_string(resume.state.solver.u.size() / 2) +
        " nodes) does not fit the run's mesh " + mesh.source + " (" +
        std::to_string(mesh.numNodes()) + " nodes): the checkpoint is damaged");
  if (run.dem()) {
    const std::string own = checkpoint + "/" + rankFileName(rank);
    run.rankResumeFile = std::make_unique<io::Hdf5File>(io::Hdf5File::openRead(own));
    auto& rf = *run.rankResumeFile;
    if (rf.readAttributeInt("/", "rank") != rank || rf.readAttributeInt("/", "ranks") != ranks)
      throw std::invalid_argument(own + " is not the checkpoint of rank " + std::to_string(rank) +
                                  " of " + std::to_string(ranks));
    for (std::size_t k = 0; k < run.revSets.size(); ++k) {
      const auto& slice = run.revSets[k].slice;
      const std::string tail = revSetSuffix(k);
      if (rf.readAttributeInt("/", "first_point" + tail) !=
              static_cast<std::int64_t>(slice.begin) ||
          rf.readAttributeInt("/", "end_point" + tail) != static_cast<std::int64_t>(slice.end))
        throw std::invalid_argument(
            own + " is not the checkpoint of rank " + std::to_string(rank) + " of " +
            std::to_string(ranks) + " (REVs " + std::to_string(slice.begin) + "-" +
            std::to_string(slice.end - 1) +
            (run.revSets.size() > 1 ? " of " + run.revSets[k].regions : std::string()) + ")");
    }
    resume.restoreMaterial = [&rf, &run]() {
      for (std::size_t k = 0; k < run.revSets.size(); ++k) {
        run.revSets[k].material->local().readCheckpoint(rf, "/material" + revSetSuffix(k));
        run.revSets[k].material->gatherStats(); // collective: every rank restores here
      }
    };
  }
  std::ifstream log(checkpoint + "/" + kNewtonLog);
  std::ostringstream text;
  text << log.rdbuf();
  run.newtonLog = text.str();
}

} // namespace

FemRun setUpBiaxialRun(BiaxialArgs& a, const CLI::App& cmd, const coupling::Communicator& comm) {
  const int ranks = comm.size();
  FemRun run;
  auto& o = run.options;
  run.newtonLog = "stage,step,attempt,load_factor_from,load_factor_to,converged,"
                  "iterations,residuals,revs_active,rev_steps,tangent_fallbacks,seconds,failure,"
                  "noise,accepted_at_noise,floor,accepted_at_floor\n";
  std::string setupError;
  try {
    checkOptions(a, cmd, run);
    const bool dem = !a.rev.empty() || regionalRevs(run);
    run.mesh = loadMesh(a, run);
    if (run.solve()) { // before any REV is built or prepared
      try {
        fem::checkProblem(run.mesh, run.problemFile->problem);
      } catch (const std::exception& e) {
        throw std::invalid_argument(a.problem + ": " + e.what());
      }
      planParts(a, cmd, run);
      run.problemPrint = fingerprint(*run.problemFile);
      if (!run.parts.empty())
        run.problemPrint += "-" + regionsFingerprint(*run.problemFile, run.mesh);
    }
    if (!a.revSeeds.empty() && !dem)
      throw std::invalid_argument("--rev-seeds needs --rev (the REVs' parameters and disc count)");
    for (int seed : a.revSeeds)
      if (seed < 0) throw std::invalid_argument("--rev-seeds: seeds must be >= 0");
    if (!dem && ranks > 1)
      throw std::invalid_argument("--material " + a.material + " on " + std::to_string(ranks) +
                                  " MPI ranks: only the REVs of --rev are spread over ranks; "
                                  "run an analytic material without mpirun");
    o.solver.linearSolver = fem::parseLinearSolver(a.linearSolver);
    o.solver.residualScale = fem::parseResidualScale(a.residualScale);
    if (dem) {
      setUpRevs(a, comm, run);
    } else if (!run.parts.empty()) {
      if (a.newtonTol > 0) o.solver.residualTol = a.newtonTol;
    } else {
      fem::ElasticConstants c{a.E, a.nu};
      run.material = fem::makeAnalyticMaterial(a.material, run.mesh.numGaussPoints(), c);
      const fem::InitialState* initial = run.solve() ? &run.problemFile->problem.initial : nullptr;
      if (initial && initial->geostatic)
        run.material = withGeostatic(std::move(run.material), *initial,
                                     fem::geostaticStress(run.mesh, *initial));
      o.isotropicSteps = a.isotropicSteps;
      if (a.newtonTol > 0) o.solver.residualTol = a.newtonTol;
      o.sigma0 = a.sigma0;
    }
    if (!run.parts.empty()) buildComposite(run);
    o.strain = a.strain;
    o.steps = a.steps;
    try {
      o.solver.tangent = fem::tangentIndex(*run.material, a.tangent);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--tangent " + a.tangent + ": " + e.what());
    }
    o.solver.maxCuts = a.maxCuts;
    o.solver.maxIterations = a.maxIterations;
    o.solver.secantUpdate = a.quasiNewton == "secant";
    o.solver.andersonDepth = a.quasiNewton == "anderson" ? 4 : 0;
    o.solver.extrapolate = a.extrapolate;
    o.solver.tangentPerAttempt = a.tangentUpdate == "attempt";
    o.solver.noiseFactor = a.noiseFactor;
    o.solver.maxFloor = a.maxFloor;
    o.solver.extraIterations = a.extraIterations;
    if (gRoot) o.solver.onIteration = inStepProgress(a.progressEvery);
    if (!run.solve()) fem::checkBiaxial(run.mesh, o);
    run.meshPrint = fingerprint(run.mesh);
    for (std::size_t k = 0; k < run.revSets.size(); ++k) // one REV: the fingerprint of old
      run.revPrint += (k ? "+" : "") + fingerprint(run.revSets[k].rev);
    if (!run.checkpoint.empty()) readResumeCheckpoint(a, comm, run);
    const auto& columns = run.solve() ? solveCurveColumns() : curveColumns();
    if (gRoot)
      run.writer =
          run.checkpoint.empty()
              ? std::make_unique<fem::ResultWriter>(a.out, run.mesh, columns, a.overwrite)
              : std::make_unique<fem::ResultWriter>(a.out, run.mesh, columns,
                                                    fem::ResultWriter::ResumeFrom{run.checkpoint});
    if (gRoot && run.checkpoint.empty()) run.writer->writeProvenance(provenance(a, run));
  } catch (const std::exception& e) {
    setupError = e.what();
  }
  coupling::agree(comm, setupError);
  // From here on every rank takes the same path; an error on one rank alone ends the job
  // (the command's handler), an error of all of them (step cuts exhausted, an agreed
  // material error) stops each cleanly.
  if (run.dem() && ranks > 1) {
    const auto where = comm.allGather(run.placement);
    const std::size_t sets = run.revSets.size(), per = 2 * sets + 1;
    say("MPI: %d ranks, one RevBatch each%s:", ranks, sets > 1 ? " per set of REVs" : "");
    for (std::size_t k = 0; k < sets; ++k) {
      if (sets > 1) say("%s %s:", k ? ";" : "", run.revSets[k].regions.c_str());
      for (int r = 0; r < ranks; ++r) {
        const std::int64_t* p = &where[per * static_cast<std::size_t>(r)];
        say(" rank %d points %lld-%lld%s", r, static_cast<long long>(p[2 * k]),
            static_cast<long long>(p[2 * k + 1] - 1),
            k + 1 == sets && p[per - 1] >= 0 ? (" GPU " + std::to_string(p[per - 1])).c_str() : "");
      }
    }
    say("\n");
  }
  return run;
}

} // namespace femxdem::apps
