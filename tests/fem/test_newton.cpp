// Newton convergence rates and step cutting.
#include "fem/AnalyticMaterials.hpp"
#include "fem/Biaxial.hpp"
#include "fem/Solver.hpp"

#include "Helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <sstream>

using namespace femxdem::fem;
using femxdem::fem::test::has;
using femxdem::fem::test::messageOf;

namespace {
const ElasticConstants kC{1000.0, 0.3};

// A thick beam [0,4]x[0,1] (structuredRectangle(8, 2, 4.0, 1.0)) clamped at x = 0, its right
// end pushed up by `lift` and in by lift/4 in `steps` steps: strongly non-homogeneous finite
// strain.
Stage bendStage(const Mesh& m, double lift, int steps = 1) {
  Stage st;
  st.name = "bend";
  st.steps = steps;
  for (int n : groupNodes(m, "left"))
    for (int i = 0; i < 2; ++i)
      st.dofs.push_back(2 * n + i), st.increments.push_back(0.0);
  for (int n : groupNodes(m, "right")) {
    st.dofs.push_back(2 * n), st.increments.push_back(-0.25 * lift);
    st.dofs.push_back(2 * n + 1), st.increments.push_back(lift);
  }
  return st;
}

// The relative residuals of that beam's one step.
std::vector<double> beamResiduals(int tangent, double lift, int maxIterations) {
  const Mesh m = structuredRectangle(8, 2, 4.0, 1.0);
  NeoHookean mat(static_cast<std::size_t>(m.numGaussPoints()), kC);
  SolverOptions opt;
  opt.tangent = tangent;
  opt.maxIterations = maxIterations;
  opt.residualTol = 1e-12;
  opt.incrementTol = 1e-12;
  Solver s(m, mat, opt);
  const Stage st = bendStage(m, lift);
  std::vector<double> res;
  int cuts = 0;
  s.runStage(st, [&](const StepReport& r) {
    res = r.residuals;
    cuts = r.cuts;
  });
  REQUIRE(cuts == 0);
  return res;
}

// The same beam bent by a follower pressure on its top face (load stiffness in the tangent).
std::vector<double> pressureResiduals(double p) {
  const Mesh m = structuredRectangle(8, 2, 4.0, 1.0);
  NeoHookean mat(static_cast<std::size_t>(m.numGaussPoints()), kC);
  SolverOptions opt;
  opt.residualTol = 1e-12;
  opt.incrementTol = 1e-12;
  Solver s(m, mat, opt);
  Stage st;
  st.name = "pressure";
  for (int n : groupNodes(m, "left"))
    for (int i = 0; i < 2; ++i)
      st.dofs.push_back(2 * n + i), st.increments.push_back(0.0);
  st.pressures = {{"top", 0.0, p}};
  std::vector<double> res;
  double tipY = 0;
  s.runStage(st, [&](const StepReport& r) { res = r.residuals; });
  for (int n : groupNodes(m, "right"))
    tipY = std::min(tipY, s.displacement()[2 * n + 1]);
  MESSAGE("follower pressure " << p << ": tip deflection " << tipY);
  CHECK(tipY < -0.15); // tip rotation ~0.1: follower and geometric terms matter
  return res;
}

// Checks r_{k+1} <= 100 r_k^2 for every pair with r_k < 0.1 and r_{k+1} above the
// round-off floor (~1e-13 here, so 1e-12); returns the number of pairs checked. 100 is
// a generous quadratic constant (measured 0.02..17); a linear rate of 0.1 fails it as soon
// as r_k < 1e-3.
int quadraticPairs(const std::vector<double>& r) {
  int checked = 0;
  for (std::size_t k = 1; k + 1 < r.size(); ++k)
    if (r[k] < 0.1 && r[k + 1] > 1e-12) {
      MESSAGE("  r_k " << r[k] << " -> r_k+1 " << r[k + 1]
                       << ": r_k+1/r_k^2 = " << r[k + 1] / (r[k] * r[k]) << ", log ratio "
                       << std::log(r[k + 1]) / std::log(r[k]));
      CHECK(r[k + 1] <= 100.0 * r[k] * r[k]);
      ++checked;
    }
  return checked;
}

std::string seq(const std::vector<double>& r) {
  std::ostringstream s;
  for (double v : r)
    s << " " << v;
  return s.str();
}
} // namespace

TEST_CASE("Newton converges quadratically with the exact tangent") {
  const auto r = beamResiduals(0, 0.8, 25);
  MESSAGE("exact tangent, relative residuals:" << seq(r));
  CHECK(quadraticPairs(r) >= 2);
  CHECK(r.size() <= 10);
}

TEST_CASE("Newton converges quadratically under a follower pressure (load stiffness)") {
  const auto r = pressureResiduals(0.5);
  MESSAGE("follower pressure, relative residuals:" << seq(r));
  CHECK(quadraticPairs(r) >= 2);
}

TEST_CASE("Newton converges linearly with the fixed initial tangent") {
  const auto r = beamResiduals(1, 0.2, 200);
  MESSAGE("initial tangent, " << r.size() << " relative residuals:" << seq(r));
  // Linear: the ratio r_{k+1}/r_k settles to a constant in (0, 1). Compare the ratios of the
  // middle part (away from the first step and from round-off).
  std::vector<double> ratio;
  for (std::size_t k = 2; k + 1 < r.size(); ++k)
    if (r[k + 1] > 1e-11) ratio.push_back(r[k + 1] / r[k]);
  REQUIRE(ratio.size() >= 4);
  const double last = ratio.back();
  MESSAGE("  asymptotic ratio " << last);
  CHECK(last > 0.01);
  CHECK(last < 0.95);
  // Constant rate: the last ratios differ by < 20% (a linear, not quadratic, sequence).
  CHECK(std::abs(ratio[ratio.size() - 2] / last - 1.0) < 0.2);
  CHECK(r.size() > 10);
}

namespace {
// Fails like a REV that cannot follow a large increment: any point whose F moves by more
// than `limit` from the committed state throws MaterialFailure.
class FragileMaterial final : public BatchedMaterial {
public:
  FragileMaterial(std::size_t n, double limit) : inner_(n, kC), limit_(limit) {
    committed_.assign(4 * n, 0.0);
    for (std::size_t p = 0; p < n; ++p)
      committed_[4 * p] = committed_[4 * p + 3] = 1.0;
  }
  std::size_t numPoints() const override { return inner_.numPoints(); }
  void evaluate(const std::vector<double>& F, std::vector<double>& s, std::vector<double>* C,
                int t) override {
    for (std::size_t k = 0; k < F.size(); ++k)
      if (std::abs(F[k] - committed_[k]) > limit_)
        throw MaterialFailure("fragile material: increment too large at point " +
                              std::to_string(k / 4));
    trial_ = F;
    inner_.evaluate(F, s, C, t);
  }
  void commit() override {
    committed_ = trial_;
    ++commits;
  }
  void restore() override { ++restores; }
  std::string name() const override { return "fragile"; }
  int commits = 0, restores = 0;

private:
  NeoHookean inner_;
  double limit_;
  std::vector<double> committed_, trial_;
};

// The biaxial test on 2x4 elements in one isotropic and one axial step to `strain`.
BiaxialOptions oneStepBiaxial(double strain) {
  BiaxialOptions o;
  o.sigma0 = 10.0;
  o.strain = strain;
  o.steps = 1;
  o.isotropicSteps = 1;
  return o;
}
} // namespace

TEST_CASE("diverging steps are cut, and exhausted cuts give a clear error") {
  const Mesh m = structuredRectangle(2, 4, 1.0, 2.0);
  BiaxialOptions o = oneStepBiaxial(0.1);
  SUBCASE("cuts succeed") {
    FragileMaterial mat(static_cast<std::size_t>(m.numGaussPoints()), 0.03);
    const auto pts = runBiaxial(m, mat, o);
    int cuts = 0;
    for (const auto& p : pts)
      cuts += p.cuts;
    MESSAGE("steps " << pts.size() - 1 << ", cuts " << cuts << ", restores " << mat.restores);
    CHECK(cuts >= 2); // 0.1 axial strain with a 0.03 limit: at least two halvings
    CHECK(pts.back().eps1 == doctest::Approx(0.1).epsilon(1e-12));
    CHECK(mat.restores >= cuts);
  }
  SUBCASE("cuts exhausted") {
    FragileMaterial mat(static_cast<std::size_t>(m.numGaussPoints()), 0.03);
    o.solver.maxCuts = 1;
    {
      const std::string msg = messageOf<SolverError>([&] { runBiaxial(m, mat, o); });
      MESSAGE(msg);
      CHECK(has(msg, "stage 'axial'"));
      CHECK(has(msg, "after 1 step cuts"));
      CHECK(has(msg, "increment too large"));
    }
  }
}

namespace {
// Counts what the solver asks of a material: evaluations with and without a tangent, and
// tangents of the last trial state asked for afterwards. Its tangents are NeoHookean's times
// tangentScale: at 5, each Newton correction is about a fifth of the exact one, so the
// residual falls linearly, by about 0.8 an iteration (like the frozen tangent of a REV whose
// contacts slide).
class CountingMaterial final : public BatchedMaterial {
public:
  explicit CountingMaterial(std::size_t n, double tangentScale = 1.0)
      : inner_(n, kC), tangentScale_(tangentScale) {}
  std::size_t numPoints() const override { return inner_.numPoints(); }
  std::vector<std::string> tangentNames() const override { return inner_.tangentNames(); }
  void evaluate(const std::vector<double>& F, std::vector<double>& s, std::vector<double>* C,
                int t) override {
    ++(C ? withTangent : stressOnly);
    inner_.evaluate(F, s, C, t);
    if (C) scale(*C);
  }
  void trialTangent(const std::vector<double>& F, std::vector<double>& C, int t) override {
    ++trialTangents;
    std::vector<double> s;
    inner_.evaluate(F, s, &C, t);
    scale(C);
  }
  void commit() override {}
  void restore() override {}
  std::string name() const override { return "counting"; }
  int withTangent = 0, stressOnly = 0, trialTangents = 0;

private:
  void scale(std::vector<double>& C) const {
    if (tangentScale_ != 1.0)
      for (double& c : C)
        c *= tangentScale_;
  }
  NeoHookean inner_;
  double tangentScale_;
};

// The beam of bendStage (lift 0.2, one step) with a tangent 5 times too stiff to 1e-8, in
// one attempt (no cut allowed) of maxIterations plus up to `extra`
// (SolverOptions::extraIterations). Throws SolverError where the attempt fails.
StepReport linearBeam(int maxIterations, int extra) {
  const Mesh m = structuredRectangle(8, 2, 4.0, 1.0);
  CountingMaterial mat(static_cast<std::size_t>(m.numGaussPoints()), 5.0);
  SolverOptions opt;
  opt.maxIterations = maxIterations;
  opt.extraIterations = extra;
  opt.maxCuts = 0;
  opt.residualTol = 1e-8;
  opt.incrementTol = 1e-8;
  Solver s(m, mat, opt);
  StepReport last;
  s.runStage(bendStage(m, 0.2), [&](const StepReport& r) { last = r; });
  return last;
}

struct BeamRun {
  std::vector<std::vector<double>> residuals; // per step
  std::vector<double> u;
  int solves = 0;
  CountingMaterial material{0};
};

// The beam of beamResiduals in `steps` steps with tangent `tangent` and the given tolerances.
void runBeam(BeamRun& run, int tangent, int steps, double residualTol, double incrementTol,
             const std::function<void(SolverOptions&)>& adjust = {}) {
  const Mesh m = structuredRectangle(8, 2, 4.0, 1.0);
  run.material = CountingMaterial(static_cast<std::size_t>(m.numGaussPoints()));
  SolverOptions opt;
  opt.tangent = tangent;
  opt.maxIterations = 200;
  opt.residualTol = residualTol;
  opt.incrementTol = incrementTol;
  if (adjust) adjust(opt);
  Solver s(m, run.material, opt);
  s.runStage(bendStage(m, 0.2, steps),
             [&](const StepReport& r) { run.residuals.push_back(r.residuals); });
  run.u = s.displacement();
  run.solves = static_cast<int>(s.timings().size());
}
} // namespace

TEST_CASE("an attempt still converging at its iteration limit goes on instead of being cut") {
  // Linear convergence: N iterations reach the tolerance. An attempt allowed N - 3 fails;
  // with extraIterations it goes on and takes the very iterates of the unlimited attempt.
  // Where the rate of its last iterations would not reach the tolerance within the extra
  // iterations allowed, it is not extended.
  const StepReport free = linearBeam(1000, 0);
  const int n = static_cast<int>(free.residuals.size()) - 1;
  MESSAGE("the stiff tangent reaches 1e-8 in " << n << " iterations");
  REQUIRE(n > 15);
  CHECK_THROWS_AS(linearBeam(n - 3, 0), SolverError);
  const StepReport extended = linearBeam(n - 3, 15);
  CHECK(extended.residuals == free.residuals);
  CHECK(extended.cuts == 0);
  CHECK(!extended.acceptedAtFloor);
  CHECK_THROWS_AS(linearBeam(n - 3, 1), SolverError); // needs about 3 more: not within 1
  CHECK_THROWS_AS(linearBeam(n - 12, 3), SolverError);
}

TEST_CASE("Newton asks for no tangent it does not use: the converging evaluation has none") {
  SUBCASE("increments and residual converge together") {
    BeamRun run;
    runBeam(run, 0, 3, 1e-10, 1e-10);
    // Every tangent computed feeds one linear solve; the last evaluation of each of the 3
    // steps confirms convergence with the stress alone.
    CHECK(run.material.withTangent + run.material.trialTangents == run.solves);
    CHECK(run.material.stressOnly >= 3 + 1); // + the initial state the solver evaluates
    CHECK(run.residuals.size() == 3);
  }
  SUBCASE("the increments converge first: the tangent of that trial state is asked for") {
    // A loose increment criterion with a tight residual one and the linearly converging
    // initial tangent: iterations whose increment is already small but whose residual is
    // not need the tangent after the stress-only evaluation.
    BeamRun loose;
    runBeam(loose, 1, 1, 1e-10, 1e-2);
    CHECK(loose.material.trialTangents > 0);
    CHECK(loose.material.withTangent + loose.material.trialTangents == loose.solves);
    // The same converged state as with the exact tangent (the tolerance: the residual
    // criterion 1e-10 of the internal forces on a stiffness ~1e3, displacements ~0.2).
    BeamRun exact;
    runBeam(exact, 0, 1, 1e-10, 1e-10);
    REQUIRE(loose.u.size() == exact.u.size());
    double diff = 0;
    for (std::size_t d = 0; d < exact.u.size(); ++d)
      diff = std::max(diff, std::abs(loose.u[d] - exact.u[d]));
    CHECK(diff < 1e-8);
  }
}

namespace {
// A material whose stress carries noise of a fixed amplitude that changes at every
// evaluation (like REVs re-run from their committed state), from its first committed step
// on (the isotropic stage of runBiaxial converges): no Newton iteration gets the residual
// below it, however small the step.
class NoisyMaterial final : public BatchedMaterial {
public:
  NoisyMaterial(std::size_t n, double amplitude) : inner_(n, kC), amplitude_(amplitude) {}
  std::size_t numPoints() const override { return inner_.numPoints(); }
  void evaluate(const std::vector<double>& F, std::vector<double>& s, std::vector<double>* C,
                int t) override {
    inner_.evaluate(F, s, C, t);
    if (commits_ == 0) return;
    for (double& x : s) { // a fixed pseudo-random sequence in [-1, 1]
      state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
      x += amplitude_ * kC.E * (static_cast<double>(state_ >> 11) * 0x1.0p-53 * 2.0 - 1.0);
    }
  }
  void commit() override { ++commits_; }
  void restore() override {}
  std::string name() const override { return "noisy"; }

private:
  NeoHookean inner_;
  double amplitude_;
  int commits_ = 0;
  std::uint64_t state_ = 1;
};
} // namespace

TEST_CASE("a residual held up by the material's noise is named as such, not as a large step") {
  const Mesh m = structuredRectangle(2, 4, 1.0, 2.0);
  BiaxialOptions o = oneStepBiaxial(0.01);
  o.solver.maxCuts = 4;
  o.solver.maxIterations = 10;
  o.solver.residualTol = 1e-4;
  o.solver.incrementTol = 1e-2; // the increments of noisy stresses are small: only R decides
  {
    // Stress noise 1e-4 E against stresses ~1e-2 E: a relative residual of order 1e-2, two
    // decades above the tolerance, in every attempt whatever its size.
    NoisyMaterial noisy(static_cast<std::size_t>(m.numGaussPoints()), 1e-4);
    const std::string msg = messageOf<SolverError>([&] { runBiaxial(m, noisy, o); });
    MESSAGE(msg);
    CHECK(has(msg, "however small the step"));
    CHECK(has(msg, "a smaller step cannot help"));
  }
  {
    // Without noise the same settings converge (the check above is about the noise).
    NoisyMaterial quiet(static_cast<std::size_t>(m.numGaussPoints()), 0.0);
    const auto pts = runBiaxial(m, quiet, o);
    CHECK(pts.back().eps1 == doctest::Approx(0.01).epsilon(1e-12));
  }
  {
    // A step too large (FragileMaterial): the old advice, not the noise.
    FragileMaterial frag(static_cast<std::size_t>(m.numGaussPoints()), 0.003);
    o.solver.maxCuts = 1;
    const std::string msg = messageOf<SolverError>([&] { runBiaxial(m, frag, o); });
    CHECK(has(msg, "use more steps"));
    CHECK(!has(msg, "however small the step"));
  }
}

TEST_CASE("the nodal-force residual scale measures material noise alike on every mesh") {
  // The same stress noise (1e-4 E at every Gauss point) on meshes of 1x2 to 8x16 elements:
  // the level Newton cannot get below. Against the reactions it grows with the mesh (the
  // noise enters at every free node, the reactions only at the boundary: ~sqrt of the
  // elements along a side); against the nodal forces it does not.
  auto floorOn = [](int nx, ResidualScale scale) {
    const Mesh m = structuredRectangle(nx, 2 * nx, 1.0, 2.0);
    BiaxialOptions o = oneStepBiaxial(0.01);
    o.solver.maxCuts = 4;
    o.solver.maxIterations = 8;
    o.solver.residualTol = 1e-7; // out of reach: the run must stop at the floor
    o.solver.incrementTol = 1e-2;
    o.solver.residualScale = scale;
    NoisyMaterial noisy(static_cast<std::size_t>(m.numGaussPoints()), 1e-4);
    try {
      runBiaxial(m, noisy, o);
    } catch (const SolverError& e) {
      return e.residualFloor();
    }
    return -1.0;
  };
  const double r1 = floorOn(1, ResidualScale::Reactions), r8 = floorOn(8, ResidualScale::Reactions);
  const double n1 = floorOn(1, ResidualScale::NodalForces);
  const double n4 = floorOn(4, ResidualScale::NodalForces);
  const double n8 = floorOn(8, ResidualScale::NodalForces);
  MESSAGE("reactions: 1x2 " << r1 << ", 8x16 " << r8 << "; nodal forces: 1x2 " << n1 << ", 4x8 "
                            << n4 << ", 8x16 " << n8);
  REQUIRE(r1 > 0);
  REQUIRE(r8 > 0);
  REQUIRE(n1 > 0);
  REQUIRE(n4 > 0);
  REQUIRE(n8 > 0);
  // sqrt(8) ~ 2.8 expected from the counting above; 2 leaves room for the boundary nodes'
  // share on the coarse mesh.
  CHECK(r8 / r1 > 2.0);
  // Mesh-independent up to the noise's own scatter (a handful of samples per level) and the
  // coarse mesh's larger share of boundary DOFs: within a factor 1.5.
  CHECK(n8 / n1 < 1.5);
  CHECK(n8 / n1 > 1.0 / 1.5);
  CHECK(n4 / n1 < 1.5);
  CHECK(n4 / n1 > 1.0 / 1.5);
}

TEST_CASE("residual scale names") {
  CHECK(parseResidualScale("reactions") == ResidualScale::Reactions);
  CHECK(parseResidualScale("nodal-forces") == ResidualScale::NodalForces);
  CHECK(residualScaleName(ResidualScale::NodalForces) == "nodal-forces");
  CHECK_THROWS_AS(parseResidualScale("max"), std::invalid_argument);
}

namespace {
// The biaxial test of a NoisyMaterial in 4 axial steps with the noise-floor acceptance on
// and tolerances no noisy residual can meet: only the measured noise lets a step converge.
struct NoisyRun {
  std::vector<StepReport> steps; // axial
  std::vector<BiaxialPoint> points;
};
NoisyRun noisyBiaxial(double amplitude, double noiseFactor, double residualTol = 1e-7,
                      double maxFloor = 0.0, int maxCuts = 2, int floorWindow = 5) {
  const Mesh m = structuredRectangle(2, 4, 1.0, 2.0);
  BiaxialOptions o = oneStepBiaxial(0.01);
  o.steps = 4;
  o.solver.maxCuts = maxCuts;
  o.solver.maxFloor = maxFloor;
  o.solver.floorWindow = floorWindow;
  o.solver.maxIterations = 12;
  o.solver.residualTol = residualTol;
  o.solver.incrementTol = 1e-10;
  o.solver.noiseFactor = noiseFactor;
  NoisyMaterial mat(static_cast<std::size_t>(m.numGaussPoints()), amplitude);
  NoisyRun run;
  run.points =
      runBiaxial(m, mat, o, [&](const Solver&, const StepReport* r, const BiaxialPoint& p) {
        if (r && p.stage == 1) run.steps.push_back(*r);
      });
  return run;
}
} // namespace

TEST_CASE("Newton accepts a step at the noise floor it measured there, and only there") {
  SUBCASE("noisy material: every axial step accepted at its measured level") {
    const NoisyRun small = noisyBiaxial(1e-4, 2.0), large = noisyBiaxial(1e-3, 2.0);
    REQUIRE(small.steps.size() == 4);
    REQUIRE(large.steps.size() == 4);
    for (const auto* run : {&small, &large})
      for (const auto& r : run->steps) {
        CHECK(r.acceptedAtNoise);
        REQUIRE(r.noise > 0);
        CHECK(r.residuals.back() <= 2.0 * r.noise); // the acceptance rule itself
        CHECK(r.cuts == 0);                         // no step is cut for a residual that is noise
      }
    // The level measured is the injected one: linear in the amplitude (uniform noise, the
    // same pseudo-random sequence): a tenfold amplitude gives 7-14x the level, the spread
    // of a ratio of two single samples over 32 Gauss points.
    for (std::size_t k = 0; k < 4; ++k) {
      const double ratio = large.steps[k].noise / small.steps[k].noise;
      MESSAGE("step " << k + 1 << ": noise " << small.steps[k].noise << " and "
                      << large.steps[k].noise << " (x" << ratio << ")");
      CHECK(ratio > 7.0);
      CHECK(ratio < 14.0);
    }
    // Accepted at the noise, the curve is the quiet material's within that noise: stress
    // noise 1e-4 E = 0.1 sigma0 per component at 32 points, its mean over the platen below
    // a tenth of it.
    const NoisyRun quiet = noisyBiaxial(0.0, 2.0);
    const double dq = small.points.back().qOverSigma0 - quiet.points.back().qOverSigma0;
    MESSAGE("q/sigma0 " << small.points.back().qOverSigma0 << " against the quiet "
                        << quiet.points.back().qOverSigma0);
    CHECK(std::abs(dq) < 0.01);
  }
  SUBCASE("below the level it refuses: without the acceptance the same run fails") {
    const std::string msg = messageOf<SolverError>([&] { noisyBiaxial(1e-4, 0.0); });
    CHECK(has(msg, "however small the step"));
  }
  SUBCASE("a quiet material is held to the fixed tolerance: the probe finds no noise") {
    const NoisyRun quiet = noisyBiaxial(0.0, 2.0, 1e-10);
    REQUIRE(quiet.steps.size() == 4);
    for (const auto& r : quiet.steps) {
      CHECK(!r.acceptedAtNoise);
      CHECK(r.residuals.back() <= 1e-10);
    }
  }
}

TEST_CASE("Newton accepts at the floor its cut attempts showed, and only below maxFloor") {
  // The probe off (noiseFactor 0) and no floor within an attempt (floorWindow 0): only the
  // cut attempts can show the floor. Four cuts allowed: the third failed attempt of the
  // first axial step measures it.
  const NoisyRun small = noisyBiaxial(1e-4, 0.0, 1e-7, 1.0, 4, 0);
  const NoisyRun large = noisyBiaxial(1e-3, 0.0, 1e-7, 1.0, 4, 0);
  const NoisyRun probed = noisyBiaxial(1e-4, 2.0);
  SUBCASE("every axial step accepted at the floor; the floor carries to the next steps") {
    for (const auto* run : {&small, &large}) {
      REQUIRE(!run->steps.empty());
      CHECK(run->steps.back().loadFactor == 1.0);
      CHECK(run->steps[0].failedAttempts.size() == 3); // what it takes to measure the floor
      for (const auto& r : run->steps) {
        CHECK(r.acceptedAtFloor);
        CHECK(!r.acceptedAtNoise);
        REQUIRE(r.floor > 0);
        CHECK(r.residuals.back() <= r.floor); // the acceptance rule itself
      }
      // The first step, cut three times to an eighth, then steps that double back to the
      // nominal quarter of the stage: the floor in force, no step is cut for it again.
      for (std::size_t k = 1; k < run->steps.size(); ++k)
        CHECK(run->steps[k].cuts == 0);
    }
  }
  SUBCASE("the floor is the injected noise's level") {
    // Linear in the amplitude, as the probe's level is (the same 7-14x spread of single
    // samples, the same pseudo-random sequence).
    const double ratio = large.steps[0].floor / small.steps[0].floor;
    MESSAGE("floor " << small.steps[0].floor << " and " << large.steps[0].floor << " (x" << ratio
                     << "); the probe measured " << probed.steps[0].noise);
    CHECK(ratio > 7.0);
    CHECK(ratio < 14.0);
    // Against the probe's one-sample level nu: a stalled residual is the noise of the last
    // evaluation plus what the stiff correction left, between nu and a few nu.
    const double vsProbe = small.steps[0].floor / probed.steps[0].noise;
    CHECK(vsProbe > 0.5);
    CHECK(vsProbe < 5.0);
    // Accepted at the floor, the curve is the quiet material's within that noise (as for
    // the probe's acceptance above).
    const NoisyRun quiet = noisyBiaxial(0.0, 0.0);
    CHECK(std::abs(small.points.back().qOverSigma0 - quiet.points.back().qOverSigma0) < 0.01);
  }
  SUBCASE("a floor above maxFloor is refused, and the message says so") {
    const double cap = 0.5 * small.steps[0].floor;
    const std::string msg =
        messageOf<SolverError>([&] { noisyBiaxial(1e-4, 0.0, 1e-7, cap, 4, 0); });
    CHECK(has(msg, "however small the step"));
    CHECK(has(msg, "above the highest floor accepted"));
  }
  SUBCASE("a quiet material is held to the fixed tolerance: no floor") {
    const NoisyRun quiet = noisyBiaxial(0.0, 0.0, 1e-10, 1.0, 4, 0);
    REQUIRE(quiet.steps.size() == 4);
    for (const auto& r : quiet.steps) {
      CHECK(!r.acceptedAtFloor);
      CHECK(r.floor == 0.0);
      CHECK(r.residuals.back() <= 1e-10);
    }
  }
}

TEST_CASE("Newton accepts at the floor an attempt's own residuals show, and only there") {
  // Each attempt reaches its 12 iterations with a residual that stopped falling (the median
  // of its last 5 above 0.9 times that of the 5 before): it goes on for 5 more and is
  // accepted at the first at most that median. No cut is needed (none is allowed).
  const NoisyRun small = noisyBiaxial(1e-4, 0.0, 1e-7, 1.0, 0);
  const NoisyRun large = noisyBiaxial(1e-3, 0.0, 1e-7, 1.0, 0);
  const NoisyRun probed = noisyBiaxial(1e-4, 2.0);
  for (const auto* run : {&small, &large}) {
    REQUIRE(run->steps.size() == 4);
    for (const auto& r : run->steps) {
      CHECK(r.acceptedAtFloor);
      CHECK(r.failedAttempts.empty());
      REQUIRE(r.floor > 0);
      CHECK(r.residuals.back() <= r.floor);
      CHECK(r.residuals.size() >= 13); // iteration 0 and all 12 iterations, or more
      CHECK(r.residuals.size() <= 18);
    }
  }
  for (std::size_t k = 0; k < 4; ++k) {
    const double ratio = large.steps[k].floor / small.steps[k].floor;
    const double vsProbe = small.steps[k].floor / probed.steps[k].noise;
    MESSAGE("step " << k + 1 << ": floor " << small.steps[k].floor << " and "
                    << large.steps[k].floor << " (x" << ratio << "), " << vsProbe
                    << "x the probe's level");
    CHECK(ratio > 7.0); // linear in the amplitude, as above
    CHECK(ratio < 14.0);
    CHECK(vsProbe > 0.5);
    CHECK(vsProbe < 5.0);
  }
  // Capped: below the level the attempt is not accepted (and, with no cut, the run fails).
  CHECK_THROWS_AS(noisyBiaxial(1e-4, 0.0, 1e-7, 0.5 * small.steps[0].floor, 0), SolverError);
  // Quiet: the residual keeps falling, the fixed tolerance decides.
  const NoisyRun quiet = noisyBiaxial(0.0, 0.0, 1e-10, 1.0, 0);
  REQUIRE(quiet.steps.size() == 4);
  for (const auto& r : quiet.steps)
    CHECK(!r.acceptedAtFloor);
}

TEST_CASE("quasi-Newton corrections reach the converged state of the exact tangent") {
  // The beam of runBeam in 3 steps from the initial (elastic, increasingly wrong) tangent,
  // with per-point secant updates or Anderson mixing, against the exact tangent: the same
  // converged u (tolerance as for the loose-increment case above).
  auto solve = [](bool secant, int anderson, int tangent, int& iterations) {
    BeamRun run;
    runBeam(run, tangent, 3, 1e-10, 1e-10, [&](SolverOptions& o) {
      o.secantUpdate = secant;
      o.andersonDepth = anderson;
    });
    iterations = 0;
    for (const auto& r : run.residuals)
      iterations += static_cast<int>(r.size()) - 1;
    return run.u;
  };
  int exactIt = 0, plainIt = 0, secantIt = 0, andersonIt = 0;
  const auto exact = solve(false, 0, 0, exactIt);
  const auto plain = solve(false, 0, 1, plainIt);
  const auto secant = solve(true, 0, 1, secantIt);
  const auto anderson = solve(false, 4, 1, andersonIt);
  MESSAGE("iterations: exact " << exactIt << ", initial " << plainIt << ", initial + secant "
                               << secantIt << ", initial + Anderson " << andersonIt);
  for (const auto* u : {&plain, &secant, &anderson}) {
    double diff = 0;
    for (std::size_t d = 0; d < exact.size(); ++d)
      diff = std::max(diff, std::abs((*u)[d] - exact[d]));
    CHECK(diff < 1e-8);
  }
  // What they are for: fewer iterations than the plain initial tangent (measured 22 secant
  // and 24 Anderson against 25 plain and 12 exact: a modest gain on this smooth problem).
  CHECK(andersonIt < plainIt);
  CHECK(secantIt < plainIt);
}

TEST_CASE("modified Newton: one tangent per attempt, the converged state of full Newton") {
  BeamRun full, modified;
  runBeam(full, 0, 3, 1e-10, 1e-10);
  runBeam(modified, 0, 3, 1e-10, 1e-10, [](SolverOptions& o) { o.tangentPerAttempt = true; });
  REQUIRE(modified.residuals.size() == 3);
  // The material is asked for a tangent at iteration 0 of each of the 3 steps only.
  CHECK(modified.material.withTangent + modified.material.trialTangents == 3);
  CHECK(full.material.withTangent + full.material.trialTangents > 3);
  // The same converged u (as in the quasi-Newton case above); more, cheaper iterations.
  double diff = 0;
  for (std::size_t d = 0; d < full.u.size(); ++d)
    diff = std::max(diff, std::abs(modified.u[d] - full.u[d]));
  CHECK(diff < 1e-8);
  CHECK(modified.solves > full.solves);
}

TEST_CASE("the extrapolated predictor: the same converged states in fewer iterations") {
  // The beam of runBeam in 8 steps, tight tolerances: each step's first iterate the last
  // step's displacement change carried on (SolverOptions::extrapolate) against the committed
  // state, with the exact tangent and with the initial one (linear convergence, like the
  // frozen tangent of REVs whose contacts slide). The first step has no last step and is
  // the same; the converged u is the same to the tolerance (as in the quasi-Newton case).
  for (int tangent : {0, 1}) {
    CAPTURE(tangent);
    BeamRun committed, extrapolated;
    runBeam(committed, tangent, 8, 1e-10, 1e-10);
    runBeam(extrapolated, tangent, 8, 1e-10, 1e-10, [](SolverOptions& o) { o.extrapolate = 1.0; });
    REQUIRE(committed.residuals.size() == 8);
    REQUIRE(extrapolated.residuals.size() == 8);
    CHECK(extrapolated.residuals[0] == committed.residuals[0]);
    double diff = 0;
    for (std::size_t d = 0; d < committed.u.size(); ++d)
      diff = std::max(diff, std::abs(extrapolated.u[d] - committed.u[d]));
    CHECK(diff < 1e-8);
    // Steps 2-8 start near their solution: fewer iterations (measured 21 against 28 with
    // the exact tangent, 46 against 55 with the initial one).
    int itCommitted = 0, itExtrapolated = 0;
    for (std::size_t k = 1; k < 8; ++k) {
      itCommitted += static_cast<int>(committed.residuals[k].size()) - 1;
      itExtrapolated += static_cast<int>(extrapolated.residuals[k].size()) - 1;
    }
    MESSAGE("tangent " << tangent << ", iterations of steps 2-8: committed " << itCommitted
                       << ", extrapolated " << itExtrapolated);
    CHECK(itExtrapolated < itCommitted);
  }
}

TEST_CASE("the extrapolated predictor resumes bit for bit from a solver state") {
  // Steps 4-6 of the beam after setState(the state after step 3) take the very residuals of
  // the uninterrupted run: the last step's change of u travels with the state.
  const Mesh m = structuredRectangle(8, 2, 4.0, 1.0);
  SolverOptions opt;
  opt.maxIterations = 200;
  opt.residualTol = opt.incrementTol = 1e-10;
  opt.extrapolate = 1.0;
  const Stage st = bendStage(m, 0.2, 6);
  NeoHookean whole(static_cast<std::size_t>(m.numGaussPoints()), kC);
  Solver a(m, whole, opt);
  std::vector<std::vector<double>> res;
  SolverState after3;
  a.runStage(st, [&](const StepReport& r) {
    res.push_back(r.residuals);
    if (r.step == 3) after3 = a.state();
  });
  REQUIRE(res.size() == 6);
  CHECK(after3.lastStepIncrement > 0);
  CHECK(after3.lastStepDu.size() == a.displacement().size());
  NeoHookean again(static_cast<std::size_t>(m.numGaussPoints()), kC); // stateless: no restore
  Solver b(m, again, opt);
  b.setState(after3);
  std::vector<std::vector<double>> resumed;
  b.runStage(st, [&](const StepReport& r) { resumed.push_back(r.residuals); });
  REQUIRE(resumed.size() == 3);
  for (std::size_t k = 0; k < 3; ++k)
    CHECK(resumed[k] == res[k + 3]);
  CHECK(b.displacement() == a.displacement());
  // Without the last step (a state written before it was kept) the next step starts from the
  // committed state: another first residual.
  SolverState old = after3;
  old.lastStepDu.clear(), old.lastStepIncrement = 0;
  NeoHookean third(static_cast<std::size_t>(m.numGaussPoints()), kC);
  Solver c(m, third, opt);
  c.setState(old);
  std::vector<std::vector<double>> fromOld;
  c.runStage(st, [&](const StepReport& r) { fromOld.push_back(r.residuals); });
  REQUIRE(fromOld.size() == 3);
  CHECK(fromOld[0].front() != res[3].front());
}
