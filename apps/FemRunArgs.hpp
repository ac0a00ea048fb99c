#pragma once
// The options of `femxdem fem biaxial` and what a checkpoint records of them: the settings
// that decide a run's result, written into every checkpoint and read back by --resume.
#include "apps/DemOptions.hpp"

#include "batch/RevState.hpp"
#include "fem/Mesh.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace femxdem::apps {

// The options of `fem biaxial` and of `fem solve` (which has no --mesh, --msh, --strain,
// --steps, --iso-steps, --sigma0: its problem file says what they would).
struct BiaxialArgs {
  // `fem solve PROBLEM.toml`: the problem file (apps/ProblemFile.hpp); "" for fem biaxial.
  std::string problem;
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
  // Iterations past --max-iterations for an attempt still converging
  // (fem::SolverOptions::extraIterations): < 0 is the default, 15 with --rev, 0 analytic.
  int extraIterations = -1;
  // Where each Newton iteration's REVs start (coupling::DemMaterialOptions::
  // continueIterates): "restart" from the committed REVs, or "continue" from the last iterate.
  // "": continue with the frozen and initial tangents, restart with numerical and auto.
  std::string revIterates;
  // "attempt": the tangent of iteration 0 serves the whole attempt (modified Newton,
  // fem::SolverOptions::tangentPerAttempt); "iteration": a new one at every iteration.
  // "": attempt with --rev and the frozen or initial tangent, iteration otherwise.
  std::string tangentUpdate;
  // The first iterate of a step (fem::SolverOptions::extrapolate): the committed state
  // moved on by this part of the last step's displacement change (0: not moved).
  double extrapolate = 0.0;
  DemOptions dem;
  std::string resume; // go on with the run in this directory from its last checkpoint
  // A checkpoint after every N-th converged step. Not a run setting (it changes no result;
  // a resume takes its own): on 80,000 REVs one checkpoint costs a third of a load step
  // (docs/parallel.md).
  int checkpointEvery = 1;
  // Inside a step whose Newton iterations take long, a progress line at most every this many
  // seconds (0: after every iteration). Not a run setting (output only).
  double progressEvery = 60;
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
  v("--max-floor", a.maxFloor), v("--extra-iterations", a.extraIterations);
  v("--tangent-update", a.tangentUpdate), v("--problem", a.problem);
  v("--extrapolate", a.extrapolate);
  auto& c = a.dem.controls;
  v("--dt-factor", c.dtFactor), v("--damping", c.localDamping), v("--inertial", c.inertialNumber);
  v("--tol-unbalanced", c.unbalancedTol), v("--tol-stress", c.stressTol), v("--skin", c.skin);
  v("--max-steps", a.dem.maxSteps), v("--precision", c.contactPrecision);
  v("checkEvery", c.checkEvery), v("stepsPerLaunch", c.stepsPerLaunch);
  v("servoTransits", c.servoTransits), v("maxServoInertial", c.maxServoInertial);
}

// A setting as the checkpoint writes it (doubles to 17 digits: they read back exactly), and
// back.
std::string settingText(const std::string& x);
std::string settingText(double x);
std::string settingText(int x);
std::string settingText(long long x);
std::string settingText(const std::vector<int>& x);
std::string settingText(batch::ContactPrecision x);
void parseSetting(const std::string& t, std::string& x);
void parseSetting(const std::string& t, batch::ContactPrecision& x);
void parseSetting(const std::string& t, double& x);
void parseSetting(const std::string& t, int& x);
void parseSetting(const std::string& t, long long& x);
void parseSetting(const std::string& t, std::vector<int>& x);

// FNV-1a over the bytes of what decides a result: a checkpoint remembers the mesh and the
// REV it was computed with, and a resume refuses others.
std::string fingerprint(const fem::Mesh& m);
std::string fingerprint(const batch::RevState& r);
// Of what a problem file decides (its stages, mesh and material as read, not its bytes: a
// comment edited does not stop a resume).
struct ProblemFile;
std::string fingerprint(const ProblemFile& p);
// Of the problem's [material.REGION] tables and the elements of those regions in the mesh.
std::string regionsFingerprint(const ProblemFile& p, const fem::Mesh& m);

// Whether the option `key` ("--rev", or a positional's name) was given on cmd's command
// line; false for an option cmd does not have.
bool givenOption(const CLI::App& cmd, const std::string& key);

// The files of a checkpoint directory beside the results' snapshot.
constexpr const char* kStateFile = "state.h5";
constexpr const char* kNewtonLog = "newton.csv";

// --resume DIR: the settings of the run in DIR replace the defaults; an option given again
// on this command line must have the value the run had, except Newton's own controls, which
// a resume may change. Returns the checkpoint to go on from; a.out becomes DIR.
std::string resumeSettings(BiaxialArgs& a, const CLI::App& cmd);

} // namespace femxdem::apps
