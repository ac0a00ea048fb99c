// `femxdem fem ...`: the FEM layer with analytic materials. Parses options, refuses bad
// input before any work, prints one progress line per converged step.
#include "apps/Commands.hpp"
#include "apps/DemOptions.hpp"
#include "apps/KokkosSession.hpp"

#include "batch/RevPreparation.hpp"
#include "batch/RevStateFile.hpp"
#include "coupling/Communicator.hpp"
#include "coupling/DemMaterial.hpp"
#include "coupling/DistributedMaterial.hpp"

#include "fem/AnalyticMaterials.hpp"
#include "fem/Biaxial.hpp"
#include "fem/Checkpoint.hpp"
#include "fem/Gmsh.hpp"
#include "fem/Output.hpp"
#include "io/Hdf5File.hpp"
#include "io/OutputFiles.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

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
  // "": the material's default (exact for the analytic laws, frozen with --rev).
  std::string tangent;
  std::string out;
  bool overwrite = false;
  int maxCuts = 8;
  int maxIterations = 25;
  // FEM x DEM: a REV at every Gauss point (paper §4).
  std::string rev;
  std::vector<int> saveRevs; // Gauss points whose REV states are written
  // Gauss point g starts from a REV prepared from seed revSeeds[g mod k], with the
  // parameters and disc count of the --rev file (empty: every point from the file's REV).
  std::vector<int> revSeeds;
  double newtonTol = 0; // 0: the solver's default (analytic) or 1e-2 (DEM)
  // Newton through the REVs' noise (fem::SolverOptions): noiseFactor < 0 is the default, on
  // with --rev and off for the analytic laws (whose stress is not noisy).
  std::string quasiNewton = "none";
  double noiseFactor = -1;
  // The highest residual floor Newton accepts a step at (fem::SolverOptions::maxFloor):
  // < 0 is the default, 3e-2 with --rev and off for the analytic laws.
  double maxFloor = -1;
  // Where each Newton iteration's REVs start (coupling::DemMaterialOptions::
  // continueIterates): "restart" from the committed REVs, or "continue" from the last iterate.
  // "": continue with the frozen and initial tangents, restart with numerical and auto.
  std::string revIterates;
  // "attempt": the tangent of iteration 0 serves the whole attempt (modified Newton,
  // fem::SolverOptions::tangentPerAttempt); "iteration": a new one at every iteration.
  std::string tangentUpdate = "iteration";
  DemOptions dem;
  std::string resume; // go on with the run in this directory from its last checkpoint
  // A checkpoint after every N-th converged step. Not a run setting (it changes no result;
  // a resume takes its own): on 80,000 REVs one checkpoint costs a third of a load step
  // (docs/parallel.md).
  int checkpointEvery = 1;
  // Test hooks (hidden options): SIGKILL this process after the checkpoint of this
  // converged step is published, or (killDuring) once its files are written but before it
  // is published.
  int testKillAfterStep = -1;
  bool testKillDuringCheckpoint = false;
  int testKillRank = 0; // the MPI rank that kills itself
  std::string linearSolver = "eigen-lu";
  std::string residualScale = "reactions";
  // Relative residual of the frozen-contact tangent's CG (batch::FrozenTangentOptions).
  double frozenTol = 1e-6;
};

// Every setting that decides the result of a run, by option name (or, for DEM controls
// without an option, by field name): what a checkpoint records and a resume must match.
// --threads, --out, --overwrite and --resume are not among them: the threads advance whole
// REVs each (one REV is never split between threads), so their number does not change a
// result. Nor does the number of MPI ranks (coupling/DistributedMaterial.hpp), but the
// checkpoint has one file per rank: a resume must have as many (checked apart).
template <class Visit> void visitRunSettings(BiaxialArgs& a, Visit&& v) {
  v("--material", a.material), v("--E", a.E), v("--nu", a.nu), v("--sigma0", a.sigma0);
  v("--mesh", a.mesh), v("--msh", a.msh), v("--strain", a.strain), v("--steps", a.steps);
  v("--iso-steps", a.isotropicSteps), v("--tangent", a.tangent), v("--max-cuts", a.maxCuts);
  v("--max-iterations", a.maxIterations), v("--rev", a.rev), v("--save-revs", a.saveRevs);
  v("--newton-tol", a.newtonTol), v("--rev-seeds", a.revSeeds);
  v("--linear-solver", a.linearSolver), v("--residual-scale", a.residualScale);
  v("--frozen-tol", a.frozenTol), v("--quasi-newton", a.quasiNewton);
  v("--noise-factor", a.noiseFactor), v("--rev-iterates", a.revIterates);
  v("--max-floor", a.maxFloor);
  v("--tangent-update", a.tangentUpdate);
  auto& c = a.dem.controls;
  v("--dt-factor", c.dtFactor), v("--damping", c.localDamping), v("--inertial", c.inertialNumber);
  v("--tol-unbalanced", c.unbalancedTol), v("--tol-stress", c.stressTol), v("--skin", c.skin);
  v("--max-steps", a.dem.maxSteps), v("--precision", c.contactPrecision);
  v("checkEvery", c.checkEvery), v("stepsPerLaunch", c.stepsPerLaunch);
  v("servoTransits", c.servoTransits), v("maxServoInertial", c.maxServoInertial);
}

std::string settingText(const std::string& x) {
  return x;
}
std::string settingText(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x); // round-trips exactly
  return b;
}
std::string settingText(int x) {
  return std::to_string(x);
}
std::string settingText(long long x) {
  return std::to_string(x);
}
std::string settingText(const std::vector<int>& x) {
  std::string out;
  for (std::size_t i = 0; i < x.size(); ++i)
    out += (i ? "," : "") + std::to_string(x[i]);
  return out;
}
std::string settingText(batch::ContactPrecision x) {
  return contactPrecisionName(x);
}
void parseSetting(const std::string& t, std::string& x) {
  x = t;
}
void parseSetting(const std::string& t, batch::ContactPrecision& x) {
  x = contactPrecisionFromName(t);
}
void parseSetting(const std::string& t, double& x) {
  x = std::stod(t);
}
void parseSetting(const std::string& t, int& x) {
  x = std::stoi(t);
}
void parseSetting(const std::string& t, long long& x) {
  x = std::stoll(t);
}
void parseSetting(const std::string& t, std::vector<int>& x) {
  x.clear();
  std::stringstream in(t);
  std::string item;
  while (std::getline(in, item, ','))
    x.push_back(std::stoi(item));
}

// FNV-1a over the bytes of what decides a result: a checkpoint remembers the mesh and the
// REV it was computed with, and a resume refuses others.
struct Fingerprint {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i)
      h = (h ^ c[i]) * 1099511628211ull;
  }
  template <class T> void add(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  template <class T, std::size_t N> void add(const std::array<T, N>& v) {
    bytes(v.data(), N * sizeof(T));
  }
  std::string hex() const {
    char b[20];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};
std::string fingerprint(const fem::Mesh& m) {
  Fingerprint f;
  f.add(m.x), f.add(m.conn);
  for (const auto& [name, edges] : m.boundaries) {
    f.bytes(name.data(), name.size());
    f.add(edges);
  }
  return f.hex();
}
std::string fingerprint(const batch::RevState& r) {
  Fingerprint f;
  const auto& p = r.params;
  const double q[] = {p.sigma0, p.kn(), p.kt(), p.mu, p.fc(), p.density, p.meanDiameter};
  f.bytes(q, sizeof q);
  f.add(r.H), f.add(r.H0), f.add(r.F), f.add(r.x), f.add(r.y), f.add(r.r), f.add(r.vx);
  f.add(r.vy), f.add(r.omega), f.add(r.ci), f.add(r.cj), f.add(r.ft), f.add(r.cohesive);
  return f.hex();
}

constexpr const char* kStateFile = "state.h5";
constexpr const char* kNewtonLog = "newton.csv";

// Newton's own controls, which a resumed run may change (the way on from a step that failed
// at the REVs' noise floor, or from an iteration limit): the steps from the checkpoint on
// then differ from those of the uninterrupted run, by the user's choice.
bool changeableOnResume(const std::string& key) {
  return key == "--newton-tol" || key == "--max-iterations" || key == "--max-cuts" ||
         key == "--residual-scale" || key == "--frozen-tol" || key == "--quasi-newton" ||
         key == "--noise-factor" || key == "--rev-iterates" || key == "--tangent-update" ||
         key == "--max-floor";
}

// Settings added after checkpoints were first written: what a checkpoint without one stands
// for. nullptr: nothing (the setting must be recorded); "": the option's default, which
// those runs had; else the value those runs had where it is not the default (--max-floor:
// before it existed no step was accepted at a floor).
const char* whereNotRecorded(const std::string& key) {
  if (key == "--max-floor") return "0";
  if (key == "--residual-scale" || key == "--frozen-tol" || key == "--quasi-newton" ||
      key == "--noise-factor" || key == "--rev-iterates" || key == "--tangent-update")
    return "";
  return nullptr;
}

// --resume DIR: the settings of the run in DIR replace the defaults; an option given again
// on this command line must have the value the run had, except changeableOnResume ones.
std::string resumeSettings(BiaxialArgs& a, const CLI::App& cmd) {
  namespace fs = std::filesystem;
  const std::string dir = a.resume;
  // A finished run has its results and no checkpoint; results beside a checkpoint are
  // those of an earlier run that an --overwrite run, killed, has not replaced yet.
  const std::string cp = fem::CheckpointDir(dir).latest();
  if (cp.empty() && fs::exists(fs::path(dir) / fem::ResultWriter::kXdmf))
    throw std::invalid_argument("--resume " + dir + ": the run there has finished (" +
                                fem::ResultWriter::kXdmf + " exists); nothing to resume");
  if (cp.empty())
    throw std::invalid_argument("--resume " + dir + ": no checkpoint in " + dir +
                                "/checkpoint (the run stopped before its first step converged, or "
                                "the directory is not a femxdem fem biaxial run); start it again "
                                "without --resume");
  auto f = io::Hdf5File::openRead((fs::path(cp) / kStateFile).string());
  std::string mismatches;
  visitRunSettings(a, [&](const char* key, auto& field) {
    const std::string name = key[0] == '-' ? key + 2 : key;
    if (!f.hasAttribute("/options", name)) {
      const char* was = whereNotRecorded(key);
      if (!was)
        throw std::invalid_argument(f.path() + " does not record the setting " + key +
                                    ": it is not the checkpoint of a femxdem fem biaxial run, "
                                    "or it is damaged");
      if (*was && cmd.get_option(key)->count() == 0) parseSetting(was, field);
      return; // an option given again holds from here on
    }
    const std::string stored = f.readAttributeString("/options", name);
    const bool given = key[0] == '-' && cmd.get_option(key)->count() > 0;
    if (given && changeableOnResume(key)) return; // the new value holds from here on
    if ((given || key[0] != '-') && settingText(field) != stored)
      mismatches +=
          std::string("\n  ") + key + " " + settingText(field) + " (the run has " + stored + ")";
    try {
      parseSetting(stored, field);
    } catch (const std::exception&) { // std::stoi's own message is "stoi"
      throw std::invalid_argument(f.path() + ": the recorded setting " + key + " = '" + stored +
                                  "' is not a valid value (the checkpoint is damaged)");
    }
  });
  if (!mismatches.empty())
    throw std::invalid_argument("--resume " + dir +
                                ": these settings differ from the run's:" + mismatches +
                                "\n  leave them out to go on with the run's own settings, or "
                                "start a new run in another directory");
  if (cmd.get_option("--out")->count() > 0 && a.out != dir)
    throw std::invalid_argument("--resume " + dir + " goes on writing into " + dir +
                                "; leave out --out " + a.out);
  a.out = dir;
  return cp;
}

fem::Mesh loadMesh(const BiaxialArgs& a) {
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

using Material = coupling::DistributedMaterial<Kokkos::DefaultExecutionSpace>;

// Rank 0 alone prints (the progress line, the summary); every rank runs the same solve.
bool gRoot = true;
void say(const char* format, ...) __attribute__((format(printf, 1, 2)));
void say(const char* format, ...) {
  if (!gRoot) return;
  va_list ap;
  va_start(ap, format);
  std::vprintf(format, ap);
  va_end(ap);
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

// What rank 0 says when it is stopped by SIGTERM or SIGINT: mpirun sends SIGTERM to every
// rank when one of them dies. Composed beforehand (a signal handler may only write(2)).
char gStopMessage[1024] = "";
extern "C" void onStopSignal(int sig) {
  const ssize_t ignored = write(2, gStopMessage, std::strlen(gStopMessage));
  (void)ignored;
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
void setStopMessage(const std::string& text) {
  std::snprintf(gStopMessage, sizeof gStopMessage, "%s", text.c_str());
}

std::string rankFileName(int rank) {
  return "rank" + std::to_string(rank) + ".h5";
}

std::string formatted(const char* format, double x) {
  char b[64];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

// One axial point of a coupled run: eps1, q/sigma0 and the REV-steps done by then (-1: not
// known, a point from before a resume).
struct CostPoint {
  double eps1, q;
  long long revSteps;
};
struct CostSplit {
  double before = 0, after = 0; // REV-steps per REV per 0.1 % of eps1 (0: not known)
  double peakQ = 0, peakEps = 0;
};
// The DEM work per unit of strain before the peak of q and after it (issue of cost past the
// peak): from the first point whose work is known to the peak, and from the peak to the end.
CostSplit costAroundPeak(const std::vector<CostPoint>& c, int revs) {
  CostSplit out;
  if (c.empty() || revs < 1) return out;
  std::size_t peak = 0, first = c.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i].q > c[peak].q) peak = i;
    if (first == c.size() && c[i].revSteps >= 0) first = i;
  }
  out.peakQ = c[peak].q, out.peakEps = c[peak].eps1;
  auto per = [&](std::size_t i, std::size_t j) {
    const double de = c[j].eps1 - c[i].eps1;
    if (!(de > 0) || c[i].revSteps < 0 || c[j].revSteps < 0) return 0.0;
    return static_cast<double>(c[j].revSteps - c[i].revSteps) / revs / (de / 1e-3);
  };
  if (first < peak) out.before = per(first, peak);
  out.after = per(peak, c.size() - 1);
  return out;
}

int runBiaxialCommand(BiaxialArgs& a, const CLI::App& cmd) {
  const auto comm = coupling::Communicator::world();
  const int ranks = comm.size(), rank = comm.rank();
  gRoot = rank == 0;
  // Setup: every rank checks the same input, reads the same files and builds its slice.
  // Whatever fails on any rank stops all of them here, with one message (agree()).
  std::string checkpoint;
  fem::Mesh mesh;
  bool dem = false; // a REV at every Gauss point (--rev, from the run's settings on resume)
  std::unique_ptr<KokkosSession> kokkos;
  std::unique_ptr<fem::BatchedMaterial> material;
  Material* demMaterial = nullptr;
  coupling::PointSlice slice;
  double sigma0 = a.sigma0;
  fem::BiaxialOptions o;
  batch::RevState rev;
  std::string meshPrint, revPrint;
  std::unique_ptr<io::Hdf5File> resumeFile, rankResumeFile;
  fem::BiaxialResume resume;
  std::string newtonLog =
      "stage,step,attempt,load_factor_from,load_factor_to,converged,"
      "iterations,residuals,revs_active,rev_steps,tangent_fallbacks,seconds,failure,"
      "noise,accepted_at_noise,floor,accepted_at_floor\n";
  const std::vector<std::string> columns{"eps1", "q_over_sigma0", "sigma1", "sigma2",     "eps_v",
                                         "time", "stage",         "step",   "iterations", "cuts"};
  std::unique_ptr<fem::ResultWriter> writerPtr;
  std::string setupError;
  std::vector<std::int64_t> placement; // per rank: first point, end, device
  try {
    checkpoint = a.resume.empty() ? "" : resumeSettings(a, cmd);
    dem = !a.rev.empty();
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
    if (a.out.empty()) throw std::invalid_argument("--out DIR (or --resume DIR) is required");
    if (gRoot) // rank 0 alone writes the results
      io::checkOutputFolder({checkpoint.empty() ? "--out" : "--resume", a.out},
                            {{"--rev", a.rev}, {"--msh", a.msh}});
    if (!(a.frozenTol > 0 && a.frozenTol < 1)) {
      char given[32];
      std::snprintf(given, sizeof given, "%g", a.frozenTol);
      throw std::invalid_argument(std::string("--frozen-tol ") + given +
                                  ": the relative residual of the frozen tangent's CG, in "
                                  "(0, 1) (e.g. 1e-6)");
    }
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
    mesh = loadMesh(a);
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
      const std::size_t points = static_cast<std::size_t>(mesh.numGaussPoints());
      try {
        slice = coupling::pointSlice(points, ranks, rank);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("mpirun -np " + std::to_string(ranks) + " with " + mesh.source +
                                    ": " + e.what());
      }
      rev = batch::readRevState(a.rev);
      if (!rev.prepared)
        throw std::invalid_argument("--rev " + a.rev + " is not a prepared REV (rev prepare)");
      for (int g : a.saveRevs)
        if (g < 0 || g >= mesh.numGaussPoints())
          throw std::invalid_argument("--save-revs: Gauss point " + std::to_string(g) +
                                      " outside [0, " + std::to_string(mesh.numGaussPoints()) +
                                      ")");
      sigma0 = rev.params.sigma0; // the REVs are at sigma0: the isotropic state is theirs
      const std::vector<std::string> names{"numerical", "initial", "frozen", "auto"};
      if (std::find(names.begin(), names.end(), a.tangent) == names.end())
        throw std::invalid_argument("--tangent '" + a.tangent +
                                    "' with --rev: use numerical, initial, frozen or auto");
      kokkos = std::make_unique<KokkosSession>(a.dem.threads, deviceOfRank(comm));
      coupling::DemMaterialOptions mo;
      mo.controls = a.dem.controls;
      mo.maxStepsPerRev = a.dem.maxSteps;
      mo.frozen.tolerance = a.frozenTol;
      mo.numericalCopies = a.tangent == "numerical" || a.tangent == "auto";
      if (a.revIterates.empty()) a.revIterates = mo.numericalCopies ? "restart" : "continue";
      if (a.revIterates != "restart" && a.revIterates != "continue")
        throw std::invalid_argument("--rev-iterates '" + a.revIterates +
                                    "': use restart or continue");
      mo.continueIterates = a.revIterates == "continue";
      if (mo.continueIterates && mo.numericalCopies)
        throw std::invalid_argument("--rev-iterates continue with --tangent " + a.tangent +
                                    ": the numerical tangent's REV copies start from the "
                                    "committed REVs; use --tangent frozen or initial");
      // Only this rank's REVs exist here (80,000 REVs of 400 discs would be ~4 GB per rank).
      std::vector<batch::RevState> revs(slice.size(), rev);
      if (!a.revSeeds.empty()) {
        // One batch prepares the distinct seeds this rank's points need (rev prepare's
        // protocol and default controls); point g takes seed (g mod k). A REV's preparation
        // depends on its seed alone, so a rank prepares what one rank would for its points.
        const std::size_t k = a.revSeeds.size();
        std::vector<std::size_t> need;
        for (std::size_t g = slice.begin; g < slice.end; ++g)
          need.push_back(g % k);
        std::sort(need.begin(), need.end());
        need.erase(std::unique(need.begin(), need.end()), need.end());
        std::vector<std::uint64_t> seeds;
        for (std::size_t i : need)
          seeds.push_back(static_cast<std::uint64_t>(a.revSeeds[i]));
        const auto t0 = std::chrono::steady_clock::now();
        const auto prepared = batch::prepareFromSeeds<Kokkos::DefaultExecutionSpace>(
            rev.params, rev.numParticles(), seeds, batch::DemControls{}, a.dem.maxSteps);
        for (std::size_t g = slice.begin; g < slice.end; ++g) {
          const auto at = std::lower_bound(need.begin(), need.end(), g % k) - need.begin();
          revs[g - slice.begin] = prepared[static_cast<std::size_t>(at)];
        }
        say("prepared %zu REVs of %d discs (seeds", need.size(), rev.numParticles());
        for (std::uint64_t seed : seeds)
          say(" %llu", static_cast<unsigned long long>(seed));
        say(") with the parameters of %s in %.1f s%s; Gauss point g takes the (g mod %zu)-th\n",
            a.rev.c_str(),
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            ranks > 1 ? " on rank 0 (each rank those of its points)" : "", k);
      }
      auto m = std::make_unique<Material>(comm, points, slice, revs, mo);
      demMaterial = m.get();
      material = std::move(m);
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
      placement = {static_cast<std::int64_t>(slice.begin), static_cast<std::int64_t>(slice.end),
                   deviceOfRank(comm)};
    } else {
      fem::ElasticConstants c{a.E, a.nu};
      material = fem::makeAnalyticMaterial(a.material, mesh.numGaussPoints(), c);
      o.isotropicSteps = a.isotropicSteps;
      if (a.newtonTol > 0) o.solver.residualTol = a.newtonTol;
    }
    o.sigma0 = sigma0;
    o.strain = a.strain;
    o.steps = a.steps;
    try {
      o.solver.tangent = fem::tangentIndex(*material, a.tangent);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--tangent " + a.tangent + ": " + e.what());
    }
    o.solver.maxCuts = a.maxCuts;
    o.solver.maxIterations = a.maxIterations;
    o.solver.secantUpdate = a.quasiNewton == "secant";
    o.solver.andersonDepth = a.quasiNewton == "anderson" ? 4 : 0;
    o.solver.tangentPerAttempt = a.tangentUpdate == "attempt";
    o.solver.noiseFactor = a.noiseFactor;
    o.solver.maxFloor = a.maxFloor;
    fem::checkBiaxial(mesh, o);
    meshPrint = fingerprint(mesh), revPrint = dem ? fingerprint(rev) : "";
    if (!checkpoint.empty()) {
      resumeFile =
          std::make_unique<io::Hdf5File>(io::Hdf5File::openRead(checkpoint + "/" + kStateFile));
      auto& f = *resumeFile;
      if (f.readAttributeString("/options", "mesh_fingerprint") != meshPrint)
        throw std::invalid_argument("--resume " + a.resume + ": the mesh " + mesh.source +
                                    " is not the one the run started with (its nodes, elements "
                                    "or groups differ)");
      if (f.readAttributeString("/options", "rev_fingerprint") != revPrint)
        throw std::invalid_argument("--resume " + a.resume + ": the REV file " + a.rev +
                                    " no longer holds the REV the run started with; restore it "
                                    "or start a new run");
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
      if (demMaterial) {
        const std::string own = checkpoint + "/" + rankFileName(rank);
        rankResumeFile = std::make_unique<io::Hdf5File>(io::Hdf5File::openRead(own));
        auto& rf = *rankResumeFile;
        if (rf.readAttributeInt("/", "rank") != rank ||
            rf.readAttributeInt("/", "ranks") != ranks ||
            rf.readAttributeInt("/", "first_point") != static_cast<std::int64_t>(slice.begin) ||
            rf.readAttributeInt("/", "end_point") != static_cast<std::int64_t>(slice.end))
          throw std::invalid_argument(own + " is not the checkpoint of rank " +
                                      std::to_string(rank) + " of " + std::to_string(ranks) +
                                      " (Gauss points " + std::to_string(slice.begin) + "-" +
                                      std::to_string(slice.end - 1) + ")");
        resume.restoreMaterial = [&rf, demMaterial]() {
          demMaterial->local().readCheckpoint(rf, "/material");
          demMaterial->gatherStats(); // collective: every rank restores at this point
        };
      }
      std::ifstream log(checkpoint + "/" + kNewtonLog);
      std::ostringstream text;
      text << log.rdbuf();
      newtonLog = text.str();
    }
    if (gRoot)
      writerPtr = checkpoint.empty()
                      ? std::make_unique<fem::ResultWriter>(a.out, mesh, columns, a.overwrite)
                      : std::make_unique<fem::ResultWriter>(
                            a.out, mesh, columns, fem::ResultWriter::ResumeFrom{checkpoint});
  } catch (const std::exception& e) {
    setupError = e.what();
  }
  coupling::agree(comm, setupError);
  // From here on every rank takes the same path; an error on one rank alone ends the job
  // (the command's handler), an error of all of them (step cuts exhausted, an agreed
  // material error) stops each cleanly.
  if (dem && ranks > 1) {
    const auto where = comm.allGather(placement);
    say("MPI: %d ranks, one RevBatch each:", ranks);
    for (int r = 0; r < ranks; ++r) {
      const std::int64_t* p = &where[static_cast<std::size_t>(3 * r)];
      say(" rank %d points %lld-%lld%s", r, static_cast<long long>(p[0]),
          static_cast<long long>(p[1] - 1),
          p[2] >= 0 ? (" GPU " + std::to_string(p[2])).c_str() : "");
    }
    say("\n");
  }
  // A fresh run's first checkpoint replaces those of an earlier run (--overwrite); until
  // then they, and the earlier results, stay.
  fem::CheckpointDir checkpoints(a.out);
  const std::string launcher =
      ranks > 1 ? "mpirun -np " + std::to_string(ranks) + " femxdem" : std::string("femxdem");
  auto updateStopMessage = [&](const std::string& last) {
    setStopMessage("\nfemxdem fem biaxial: stopped by a signal (under mpirun: another rank died "
                   "or the job was cancelled); " +
                   (last.empty() ? std::string("no step had converged, start it again\n")
                                 : "the run goes on from " + last + " with: " + launcher +
                                       " fem biaxial --resume " + a.out + "\n"));
  };
  if (gRoot) {
    updateStopMessage(checkpoint);
    std::signal(SIGTERM, onStopSignal);
    std::signal(SIGINT, onStopSignal);
  }
  // The settings as recorded (a copy: visitRunSettings takes fields by reference).
  BiaxialArgs recorded = a;
  const bool killHere = rank == a.testKillRank;
  // Wall time of the results and checkpoints written since the last progress line (the
  // checkpoint of a step is written after its line: it shows in the next one).
  double outputSeconds = 0;
  auto writeCheckpoint = [&](const fem::BiaxialState& st) {
    const int step = st.solver.totalSteps;
    if (step % a.checkpointEvery != 0) return; // every rank skips the same steps
    struct AddTime { // into outputSeconds on every way out, exceptions too
      std::chrono::steady_clock::time_point from;
      double& to;
      ~AddTime() {
        to += std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count();
      }
    } addTime{std::chrono::steady_clock::now(), outputSeconds};
    // Every rank writes its REVs into the directory rank 0 fills; rank 0 publishes it (an
    // atomic rename) only once all files are there, so a published checkpoint is complete
    // whichever rank dies when.
    auto writeRankFile = [&](const std::string& dir) {
      if (!demMaterial) return;
      auto f = io::Hdf5File::create(dir + "/" + rankFileName(rank));
      f.writeAttribute("/", "rank", static_cast<std::int64_t>(rank));
      f.writeAttribute("/", "ranks", static_cast<std::int64_t>(ranks));
      f.writeAttribute("/", "first_point", static_cast<std::int64_t>(slice.begin));
      f.writeAttribute("/", "end_point", static_cast<std::int64_t>(slice.end));
      f.createGroup("/material");
      demMaterial->local().writeCheckpoint(f, "/material");
      f.commit();
    };
    auto killDuring = [&]() {
      if (a.testKillDuringCheckpoint && killHere && step == a.testKillAfterStep)
        std::raise(SIGKILL);
    };
    if (gRoot) {
      checkpoints.write(
          step,
          [&](const std::string& dir) {
            comm.barrier(); // the directory exists: the other ranks write into it
            writeRankFile(dir);
            auto f = io::Hdf5File::create(dir + "/" + kStateFile);
            f.createGroup("/options");
            visitRunSettings(recorded, [&](const char* key, auto& field) {
              f.writeAttribute("/options", key[0] == '-' ? key + 2 : key, settingText(field));
            });
            f.writeAttribute("/options", "mesh_fingerprint", meshPrint);
            f.writeAttribute("/options", "rev_fingerprint", revPrint);
            f.createGroup("/parallel");
            f.writeAttribute("/parallel", "ranks", static_cast<std::int64_t>(ranks));
            fem::writeBiaxialState(f, "/fem", st);
            f.commit();
            writerPtr->snapshot(dir);
            std::ofstream log(dir + "/" + kNewtonLog);
            log << newtonLog;
            log.close();
            if (!log) throw std::runtime_error("cannot write " + dir + "/" + kNewtonLog);
            comm.barrier(); // every rank's file is complete
          },
          killDuring);
    } else {
      comm.barrier();
      writeRankFile(checkpoints.partDir(step));
      killDuring();
      comm.barrier();
    }
    comm.barrier(); // published
    if (gRoot) updateStopMessage(checkpoints.latest());
    if (!a.testKillDuringCheckpoint && killHere && step == a.testKillAfterStep) std::raise(SIGKILL);
  };
  if (dem)
    say("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s, tangent "
        "%s, sigma0=%g, strain=%g in %d steps, inertial number %.1e -> %s\n",
        mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(), material->name().c_str(),
        a.tangent.c_str(), sigma0, a.strain, a.steps, a.dem.controls.inertialNumber, a.out.c_str());
  else
    say("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s (E=%g, "
        "nu=%g, tangent %s), sigma0=%g, strain=%g in %d steps -> %s\n",
        mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(), material->name().c_str(),
        a.E, a.nu, a.tangent.c_str(), a.sigma0, a.strain, a.steps, a.out.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t timingsSeen = 0;
  double revSecondsSeen = demMaterial ? demMaterial->stats().seconds : 0;
  // The axial curve with the DEM work done by each point (for the cost lines at the end).
  std::vector<CostPoint> costCurve;
  long long isotropicRevSteps = -1; // at the end of the isotropic stage
  if (!checkpoint.empty())
    for (const auto& p : resume.state.points)
      if (p.stage == 1) {
        if (costCurve.empty()) costCurve.push_back({0.0, 0.0, -1});
        costCurve.push_back({p.eps1, p.qOverSigma0, -1});
      }
  auto onPoint = [&](const fem::Solver& s, const fem::StepReport* r, const fem::BiaxialPoint& p) {
    if (demMaterial && p.stage == 0) isotropicRevSteps = demMaterial->stats().revSteps;
    if (demMaterial && p.stage == 1) {
      if (costCurve.empty()) costCurve.push_back({0.0, 0.0, isotropicRevSteps});
      costCurve.push_back({p.eps1, p.qOverSigma0, demMaterial->stats().revSteps});
    }
    const auto written = std::chrono::steady_clock::now();
    if (writerPtr)
      writerPtr->writeStep(s, p.time,
                           {p.eps1, p.qOverSigma0, p.sigma1, p.sigma2, p.epsV, p.time,
                            static_cast<double>(p.stage), static_cast<double>(p.step),
                            static_cast<double>(p.iterations), static_cast<double>(p.cuts)});
    outputSeconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - written).count();
    if (!r) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      const long long active = demMaterial ? demMaterial->stats().lastActive : -1;
      const long long revSteps = demMaterial ? demMaterial->stats().revSteps : -1;
      const long long fallbacks = demMaterial ? demMaterial->stats().fallbacks : -1;
      auto row = [&](int attempt, double from, double to, bool ok, const std::vector<double>& res,
                     const std::string& failure, double noise, bool atNoise, double floor,
                     bool atFloor) {
        std::ostringstream line;
        line << r->stage << "," << r->step << "," << attempt << "," << std::setprecision(12) << from
             << "," << to << "," << (ok ? 1 : 0) << "," << (res.empty() ? 0 : res.size() - 1)
             << ",";
        for (std::size_t i = 0; i < res.size(); ++i)
          line << (i ? ";" : "") << std::setprecision(3) << res[i];
        std::string why = failure;
        std::replace(why.begin(), why.end(), ',', ';');
        std::replace(why.begin(), why.end(), '\n', ' ');
        line << "," << (ok ? active : -1) << "," << (ok ? revSteps : -1) << ","
             << (ok ? fallbacks : -1) << "," << std::setprecision(4) << el << "," << why << ","
             << std::setprecision(3) << noise << "," << (atNoise ? 1 : 0) << "," << floor << ","
             << (atFloor ? 1 : 0) << "\n";
        newtonLog += line.str();
      };
      for (std::size_t k = 0; k < r->failedAttempts.size(); ++k) {
        const auto& fa = r->failedAttempts[k];
        row(static_cast<int>(k), fa.from, fa.to, false, fa.residuals, fa.failure, fa.noise, false,
            0.0, false);
      }
      row(static_cast<int>(r->failedAttempts.size()), r->loadFactorFrom, r->loadFactor, true,
          r->residuals, "", r->noise, r->acceptedAtNoise, r->floor, r->acceptedAtFloor);
    }
    std::string extra;
    if (demMaterial) {
      const auto& st = demMaterial->stats();
      extra = "  REVs active " + std::to_string(st.lastActive) + "/" +
              std::to_string(mesh.numGaussPoints()) + "  REV-steps " + std::to_string(st.revSteps);
      if (a.tangent == "auto") extra += "  frozen fallbacks " + std::to_string(st.lastFallbacks);
      if (p.stage == 1 && p.eps1 > 0) {
        const double eta = el * std::max(0.0, a.strain - p.eps1) / p.eps1;
        extra += "  ETA " + std::to_string(static_cast<long long>(eta)) + "s";
      }
      for (int g : a.saveRevs)
        if (demMaterial->owns(g)) // written by the rank that holds the REV
          batch::writeRevState(a.out + "/rev_gp" + std::to_string(g) + ".h5",
                               demMaterial->revState(g));
    }
    // Where the time of this step's Newton iterations went (the macro solve is replicated
    // on every rank; the REV time includes the exchange between ranks).
    // REVs: every evaluation of the step (the converged attempt's last one, which only
    // checks convergence, and those of cut attempts too); linear solve: every solve.
    double solveS = 0;
    const auto& times = s.timings();
    for (; timingsSeen < times.size(); ++timingsSeen)
      solveS += times[timingsSeen].factorize + times[timingsSeen].solve;
    const double materialS = demMaterial ? demMaterial->stats().seconds - revSecondsSeen : 0;
    if (demMaterial) revSecondsSeen = demMaterial->stats().seconds;
    char split[128] = "";
    if (dem)
      std::snprintf(split, sizeof split, "  (REVs %.2fs, linear solve %.3fs, output %.2fs)",
                    materialS, solveS, outputSeconds);
    outputSeconds = 0;
    char noise[96] = "";
    if (r->noise > 0)
      std::snprintf(noise, sizeof noise, ", noise %.1e%s", r->noise,
                    r->acceptedAtNoise ? ", accepted at it" : "");
    if (r->acceptedAtFloor)
      std::snprintf(noise + std::strlen(noise), sizeof noise - std::strlen(noise),
                    ", accepted at the floor %.1e", r->floor);
    say("[%-9s step %3d  lf %.4f] eps1 %.5f  q/sigma0 %+.6f  newton %d (res %.1e%s)%s  "
        "%.2fs%s%s\n",
        r->stage.c_str(), r->step, r->loadFactor, p.eps1, p.qOverSigma0, p.iterations,
        r->residuals.back(), noise, p.cuts ? ("  cuts " + std::to_string(p.cuts)).c_str() : "", el,
        split, extra.c_str());
    std::fflush(stdout);
  };
  try {
    fem::runBiaxial(mesh, *material, o, onPoint, checkpoint.empty() ? nullptr : &resume,
                    writeCheckpoint);
  } catch (const fem::SolverError& e) {
    const std::string last = checkpoints.latest();
    // Every rank ran the same Newton iterations: all of them stop here with this message.
    std::string what = e.what();
    if (demMaterial && e.residualFloor() > 0)
      what += "\n  the REVs' stresses scatter from one evaluation to the next at this state "
              "(docs/validation.md, \"Mesh study FD64 / FD106 / FD128\"): go on with "
              "--resume " +
              a.out +
              " --max-floor F (or --newton-tol F), F above that level, or run again at a "
              "smaller --inertial (--residual-scale nodal-forces makes that level the same "
              "on every mesh)";
    throw coupling::ReplicatedError(
        what +
        (last.empty() ? "" : "\n  the results up to the last converged step are in " + last));
  }
  if (gRoot) {
    io::writeTextAtomically((std::filesystem::path(a.out) / kNewtonLog).string(), newtonLog);
    writerPtr->finish();
    checkpoints.clear(); // the finished results replace it
  }
  if (demMaterial) {
    // REVs at equilibrium stop working (issue 7): the DEM work done against a batch whose
    // REVs all ran as long as the slowest one (with several ranks: of each rank's batch).
    const auto& st = demMaterial->stats();
    say("DEM work: %lld REV-steps in %lld evaluations (%.2f s, %lld Gauss-point tangents "
        "included); a batch without per-REV equilibrium exit would take %lld (%.1f %% saved)\n",
        static_cast<long long>(st.revSteps), static_cast<long long>(st.evaluations), st.seconds,
        static_cast<long long>(st.tangentEvaluations), static_cast<long long>(st.lockstepRevSteps),
        st.lockstepRevSteps > 0 ? 100.0 * (1.0 - double(st.revSteps) / st.lockstepRevSteps) : 0.0);
    {
      // What the ranks exchange per evaluation (on one rank: what they would).
      const auto& x = demMaterial->exchange();
      say("exchange: %lld collective calls (evaluations, tangents), the last one gathered %lld "
          "bytes on every rank (rank 0 sent %lld); rank 0 spent %.2f s in its REVs and %.3f s "
          "in the exchange\n",
          static_cast<long long>(x.evaluations), static_cast<long long>(x.lastBytesReceived),
          static_cast<long long>(x.lastBytesSent), x.localSeconds, x.exchangeSeconds);
    }
  }
  if (demMaterial) {
    const CostSplit c = costAroundPeak(costCurve, mesh.numGaussPoints());
    if (c.before > 0)
      say("cost: %.3g REV-steps per REV per 0.1 %% of eps1 up to the peak (q/sigma0 %.4f at "
          "eps1 %.4f)%s\n",
          c.before, c.peakQ, c.peakEps,
          c.after > 0 ? (", " + formatted("%.3g", c.after) + " after it (" +
                         formatted("%.2f", c.after / c.before) + "x)")
                            .c_str()
                      : ", none after it (the run ended at its peak)");
  }
  say("done: %s/%s, %s, %s\n", a.out.c_str(), fem::ResultWriter::kCurve, fem::ResultWriter::kH5,
      fem::ResultWriter::kXdmf);
  // No rank leaves before rank 0 has published the results (a launcher may tear the job
  // down when the first rank exits).
  comm.barrier();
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
  b->add_option("--E", args->E, "Young's modulus")->capture_default_str()->check(positive());
  b->add_option("--nu", args->nu, "Poisson ratio")
      ->capture_default_str()
      ->check(finiteIn(-1, 0.5, true, true));
  b->add_option("--sigma0", args->sigma0, "lateral pressure (compression positive)")
      ->capture_default_str()
      ->check(positive());
  auto* mesh = b->add_option("--mesh", args->mesh,
                             "structured NXxNY Q8 mesh (8x8 = FD64, "
                             "8x16 = FD128)")
                   ->capture_default_str();
  b->add_option("--msh", args->msh, "gmsh .msh (2.2 or 4.1) with groups bottom,right,top,left")
      ->excludes(mesh);
  b->add_option("--strain", args->strain, "final axial strain eps1")
      ->capture_default_str()
      ->check(finiteIn(0, 1, true, true));
  b->add_option("--steps", args->steps, "steps of the axial stage")
      ->capture_default_str()
      ->check(finiteIn(1, 1e6));
  b->add_option("--iso-steps", args->isotropicSteps, "steps of the isotropic stage")
      ->capture_default_str()
      ->check(finiteIn(1, 1e6));
  b->add_option(
      "--tangent", args->tangent,
      "exact | initial (analytic, default exact); numerical | initial | frozen | auto (with "
      "--rev, default frozen; auto: numerical, frozen where that is not positive definite)");
  b->add_option("--quasi-newton", args->quasiNewton,
                "none (default): the material's tangent at every iteration; secant: the tangent "
                "of each Gauss point corrected after every iteration by a Broyden update along "
                "its own strain change, the material asked for its tangent once per attempt; "
                "anderson: the corrections mixed with those of the last 4 iterates "
                "(docs/validation.md compares them); may change on --resume")
      ->capture_default_str();
  b->add_option("--rev-iterates", args->revIterates,
                "restart: every Newton iteration re-runs the REVs from the last converged step "
                "to the iterate; continue: the REVs go on from the last iterate, each "
                "iteration costing only its own correction (the default with the frozen and "
                "initial tangents; numerical and auto restart); may change on --resume");
  b->add_option("--tangent-update", args->tangentUpdate,
                "iteration: a new tangent at every Newton iteration; attempt: the tangent of "
                "the last converged state serves all iterations of a step (modified Newton: "
                "no tangent and no factorisation after the first); may change on --resume")
      ->capture_default_str();
  b->add_option("--noise-factor", args->noiseFactor,
                "when Newton stalls, measure the residual's noise at that state (one more "
                "evaluation) and accept at this many times it (default 2 with --rev, 0 = off "
                "analytic); the level is in newton.csv; may change on --resume")
      ->check(finiteIn(0, 100));
  b->add_option("--max-floor", args->maxFloor,
                "where Newton would fail at a residual that stopped falling (in an attempt's "
                "last iterations, or in three cut attempts however small the step), accept at "
                "that floor if it is at most this (default 3e-2 with --rev, 0 = off analytic; "
                "docs/design.md); the floor is in newton.csv; may change on --resume")
      ->check(finiteIn(0, 1));
  b->add_option("--max-cuts", args->maxCuts, "step halvings allowed per step")
      ->capture_default_str()
      ->check(finiteIn(0, 60));
  b->add_option("--max-iterations", args->maxIterations, "Newton iterations before a step is cut")
      ->capture_default_str()
      ->check(finiteIn(1, 10000));
  b->add_option("--out", args->out, "output directory");
  b->add_option("--resume", args->resume,
                "go on with the run in DIR from its last checkpoint (written after every "
                "converged step to DIR/checkpoint/step_NNNNN), with that run's settings");
  b->add_option("--checkpoint-every", args->checkpointEvery,
                "write a checkpoint after every N-th converged step only (a killed run then "
                "resumes from the last multiple of N; on large meshes a checkpoint costs about "
                "a third of a step, docs/parallel.md); not recorded, may change on --resume")
      ->capture_default_str();
  b->add_option("--test-kill-after-step", args->testKillAfterStep,
                "test only: SIGKILL after the checkpoint of this step")
      ->group("");
  b->add_flag("--test-kill-during-checkpoint", args->testKillDuringCheckpoint,
              "test only: with --test-kill-after-step, die before that checkpoint is published")
      ->group("");
  b->add_option("--test-kill-rank", args->testKillRank,
                "test only: the MPI rank that --test-kill-after-step kills")
      ->group("");
  b->add_option("--linear-solver", args->linearSolver,
                "sparse direct solver of the Newton systems: eigen-lu (Eigen SparseLU) or "
                "umfpack (SuiteSparse)")
      ->capture_default_str();
  b->add_flag("--overwrite", args->overwrite, "replace results of an earlier run in --out");
  b->add_option("--rev", args->rev,
                "FEM x DEM: a prepared REV file; every Gauss point starts from it");
  b->add_option("--rev-seeds", args->revSeeds,
                "FEM x DEM: Gauss point g starts from its own REV, prepared from seed "
                "S[g mod k] of this list with the --rev file's parameters and disc count")
      ->delimiter(',');
  b->add_option("--save-revs", args->saveRevs,
                "Gauss points (4 e + g) whose REV state is written to DIR/rev_gpN.h5")
      ->delimiter(',');
  b->add_option("--newton-tol", args->newtonTol,
                "relative residual of Newton (default 1e-9 analytic, 1e-2 with --rev: past "
                "the peak the REVs' stick-slip keeps the residual at 1e-3..1e-2, "
                "docs/validation.md); may change on --resume")
      ->check(finiteIn(0, 1, true, true));
  b->add_option("--residual-scale", args->residualScale,
                "the force --newton-tol is relative to: reactions (the boundary reactions, "
                "max(|f_int|, |f_ext|)) or nodal-forces (|q|, q the sum of the elements' "
                "absolute nodal forces at each free DOF: a mesh-independent measure of REV "
                "noise, docs/validation.md); may change on --resume")
      ->capture_default_str();
  b->add_option("--frozen-tol", args->frozenTol,
                "relative residual of the CG of the frozen-contact tangent (frozen, auto, "
                "initial). The tangent only steers Newton: at 1e-4 the CG of a 100-disc REV "
                "takes 39 iterations instead of 92 and the tangent moves by 5e-6 "
                "(docs/tangents.md); at the default 1e-6 a coupled run of 400-disc REVs takes "
                "the iterations of 1e-10 in 0.78 of the time (docs/validation.md); may change "
                "on --resume")
      ->capture_default_str();
  addDemOptions(b, args->dem);
  // A coupled run's own default (runBiaxialCommand), not DemControls' 1e-5.
  b->get_option("--inertial")
      ->description("inertial number I = eps_dot a sqrt(rho/sigma0) of the REVs' imposed "
                    "increments (default 1e-4 with --rev, the paper's quasi-static bound)")
      ->default_str("");
  b->callback([args, b]() {
    const auto comm = coupling::Communicator::world();
    try {
      runBiaxialCommand(*args, *b);
    } catch (const coupling::ReplicatedError& e) {
      // Every rank has this error: rank 0 says it, all return.
      if (comm.rank() == 0) std::fprintf(stderr, "femxdem fem biaxial: error: %s\n", e.what());
      throw CLI::RuntimeError(1);
    } catch (const std::exception& e) {
      if (comm.size() == 1) {
        std::fprintf(stderr, "femxdem fem biaxial: error: %s\n", e.what());
        throw CLI::RuntimeError(1);
      }
      // This rank alone: the others may wait for it in a collective, so the job ends here.
      std::fprintf(stderr,
                   "femxdem fem biaxial: error on MPI rank %d of %d: %s\n  stopping all ranks "
                   "(MPI_Abort); the last checkpoint in the --out directory is resumable\n",
                   comm.rank(), comm.size(), e.what());
      std::fflush(stderr);
      comm.abort(1);
    }
  });
}

} // namespace femxdem::apps
