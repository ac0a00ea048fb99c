// Pure-DEM biaxial tests (issue 3): increments without relaxation, stress control along the
// test, no cohesion intercept without cohesion, tension in extension with cohesion, and a
// clear end (never NaN) when the sample cannot go further. Small REVs (100 discs) at a
// faster rate than the default keep each case to a few seconds; docs/validation.md has
// the 400-6400 disc runs. The cases of the REV's own response run on every enabled backend
// (FEMXDEM_BACKENDS); the fits and the refusals are the host's.
#include "TestStates.hpp"
#include "batch/BiaxialTest.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

using namespace femxdem;
using Host = Kokkos::DefaultHostExecutionSpace;

namespace {

// A prepared REV (batch/RevPreparation) of n discs, cached per (n, seed, p*).
const batch::RevState& prepared(int n, std::uint64_t seed, double pstar) {
  static std::map<std::tuple<int, std::uint64_t, double>, batch::RevState> cache;
  auto key = std::make_tuple(n, seed, pstar);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  batch::RevParams p = test::tableOne();
  p.pstar = pstar;
  auto s = batch::generateLoosePacking(p, n, seed, 0.55);
  double sumD = 0;
  for (double r : s.r)
    sumD += 2 * r;
  s.params.meanDiameter = sumD / n;
  auto b = test::makeBatch<Host>(1, n, s.params, batch::DemControls{});
  b.load(0, s);
  const auto rep = batch::prepareIsotropic(b, 5000000);
  REQUIRE(rep.notConverged == 0);
  auto out = b.extract(0);
  out.prepared = true;
  return cache.emplace(key, out).first->second;
}

// Faster than the default I = 1e-5 so that a test takes seconds; still I <= 1e-4, the
// paper's quasi-static bound.
batch::DemControls fastControls() {
  batch::DemControls c;
  c.inertialNumber = 1e-4;
  return c;
}

struct Curve {
  std::vector<batch::BiaxialPoint> points;
  batch::BiaxialResult result;
};

template <class Exec = Host>
Curve run(const batch::RevState& s, batch::BiaxialMode mode, double strain,
          const batch::DemControls& c = fastControls(), double every = 5e-4) {
  batch::BiaxialOptions o;
  o.mode = mode;
  o.strain = strain;
  o.pointEvery = every;
  Curve out;
  out.result = batch::runBiaxial<Exec>(
      s, o, c, [&](const batch::BiaxialPoint& p) { out.points.push_back(p); });
  return out;
}

bool allFinite(const Curve& c) {
  for (const auto& p : c.points)
    for (double x : {p.eps1, p.q, p.epsV, p.coordination, p.cohesiveFraction, p.inertialNumber,
                     p.stress[0], p.stress[3], p.sigma1, p.sigma2})
      if (!std::isfinite(x)) return false;
  return true;
}

const batch::BiaxialPoint& peak(const Curve& c) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < c.points.size(); ++i)
    if (c.points[i].q > c.points[k].q) k = i;
  return c.points[k];
}

} // namespace

TEST_CASE_TEMPLATE("RevLoading::relax = false: the REV goes idle right after its deformation phase",
                   Exec, FEMXDEM_BACKENDS) {
  const auto& s = prepared(100, 1, 1.0);
  auto b = test::makeBatch<Exec>(1, 100, s.params, batch::DemControls{});
  b.load(0, s);
  batch::RevLoading l;
  l.dF = {0, 0, 0, -2e-4};
  l.stressMask = 1;
  l.stressTarget = {s.params.sigma0, 0, 0, 0};
  l.relax = false;
  b.impose({l});
  const auto rep = b.advance(10000000);
  // Exactly the deformation steps ceil(|dF| / (eps_dot dt)), no relaxation after.
  const auto steps = static_cast<std::int64_t>(std::ceil(2e-4 / (b.strainRate() * b.timeStep())));
  CHECK(rep.maxStepsOneRev == steps);
  CHECK(b.phases()[0] == 0);
  CHECK(b.deformationGradients()[0][3] == doctest::Approx(1 - 2e-4).epsilon(1e-14));
  const auto moving = b.extract(0);
  double v2 = 0;
  for (int i = 0; i < moving.numParticles(); ++i)
    v2 += moving.vx[i] * moving.vx[i] + moving.vy[i] * moving.vy[i];
  CHECK(v2 > 0); // velocities kept: the next increment continues the same motion
  // The default (relax = true) relaxes to equilibrium afterwards: more steps.
  auto b2 = test::makeBatch<Exec>(1, 100, s.params, batch::DemControls{});
  b2.load(0, s);
  l.relax = true;
  b2.impose({l});
  const auto rep2 = b2.advance(10000000);
  CHECK(rep2.notConverged == 0);
  CHECK(rep2.maxStepsOneRev > steps);
}

TEST_CASE_TEMPLATE("biaxial compression: sigma_xx stays at sigma0 along the whole test, q peaks",
                   Exec, FEMXDEM_BACKENDS) {
  const auto& s = prepared(100, 1, 1.0);
  // The default controls (I = 1e-5), as the CLI runs them, through the peak (~0.6%).
  const auto c = run<Exec>(s, batch::BiaxialMode::Compression, 0.008, batch::DemControls{}, 4e-4);
  REQUIRE(c.result.end == batch::BiaxialEnd::Completed);
  REQUIRE(c.points.size() == 21);
  CHECK(allFinite(c));
  // 2%: the first-order servo trails the lateral strain rate by eps_dot_xx / gain ~ 0.5%
  // of sigma0 here, plus the stress fluctuations of 100 discs (~0.5%); the 400-disc runs
  // of docs/validation.md stay under 1.5% for the same reason.
  for (const auto& p : c.points)
    CHECK(std::abs(p.stress[0] - 1) < 0.02);
  CHECK(c.result.maxLateralError < 0.02);
  CHECK(std::abs(c.points.back().eps1 - 0.008) < 1e-12); // lands on the asked strain
  CHECK(c.result.peakQ > 1.0);                           // cohesive, mu = 0.5: strong
  CHECK(c.points.back().cohesiveFraction < 1.0);         // bonds break on the way
  CHECK(!c.result.tension);
  // Quasi-static: the measured rate max(|eps_dot_xx|, |eps_dot_yy|) stays within a few
  // times the imposed one (dilatancy makes the lateral rate up to ~3x the axial one).
  for (const auto& p : c.points)
    CHECK(p.inertialNumber <= 5e-5);
}

TEST_CASE("the lateral servo: a slow proportional one lags, the default and feed-forward do not") {
  const auto& s = prepared(100, 1, 1.0);
  auto lateral = [&](double transits, bool feedForward) {
    batch::BiaxialOptions o;
    o.strain = 0.008;
    o.pointEvery = 1e-4; // the CLI's: the feed-forward takes the rate of the last 1e-4
    o.servoTransits = transits;
    o.servoFeedForward = feedForward;
    std::vector<double> e;
    const auto r = batch::runBiaxial<Host>(s, o, batch::DemControls{}, [&](const auto& p) {
      if (p.eps1 > 0) e.push_back(p.stress[0] - 1);
    });
    REQUIRE(r.end == batch::BiaxialEnd::Completed);
    double mean = 0, worst = 0;
    for (double x : e)
      mean += x / e.size(), worst = std::max(worst, std::abs(x));
    MESSAGE("transits " << transits << " feed-forward " << feedForward << ": mean " << mean
                        << " max " << worst);
    return std::make_pair(mean, worst);
  };
  // Compression through the peak of a 100-disc REV at I = 1e-5, sigma_xx - sigma0 over
  // sigma0 at every point. A proportional servo of one wave transit sits above sigma0 by
  // the lateral rate over its gain (measured: mean +0.19 %); fed the last increment's rate
  // it no longer lags (mean +0.004 %), though a slip event still throws it off (3.2 %).
  const auto slow = lateral(1.0, false), slowFed = lateral(1.0, true);
  CHECK(slow.first > 1e-3);
  CHECK(std::abs(slowFed.first) < slow.first / 5);
  // The default, 20 times stiffer: mean +0.013 %, at most 0.50 % at the slip events of
  // 100 discs; fed forward: +0.003 %, 0.49 %.
  for (bool fed : {false, true}) {
    const auto stiff = lateral(batch::BiaxialOptions{}.servoTransits, fed);
    CHECK(std::abs(stiff.first) < 5e-4);
    CHECK(stiff.second < 1e-2);
  }
}

TEST_CASE_TEMPLATE("--free-shear: sigma_xy held at zero through F_xy, F_yx untouched", Exec,
                   FEMXDEM_BACKENDS) {
  const auto& s = prepared(100, 2, 1.0);
  batch::BiaxialOptions o;
  o.strain = 0.003;
  o.pointEvery = 5e-4;
  o.freeShear = true;
  std::vector<batch::BiaxialPoint> pts;
  const auto r =
      batch::runBiaxial<Exec>(s, o, batch::DemControls{}, [&](const auto& p) { pts.push_back(p); });
  REQUIRE(r.end == batch::BiaxialEnd::Completed);
  // The same servo as sigma_xx, so the same 2% bound (see the compression case).
  for (const auto& p : pts) {
    CHECK(std::abs(0.5 * (p.stress[1] + p.stress[2])) < 0.02);
    CHECK(p.F[2] == 0.0); // F_yx fixed: no rigid rotation of the cell
  }
}

TEST_CASE("Mohr-Coulomb fit: two circles of a known criterion give it back") {
  // phi = 25 deg, C = 0.3 (paper Fig. 4a): s1 = s3 Kp + 2 C sqrt(Kp).
  const double phi = 25 * test::kPi / 180, C = 0.3;
  const double Kp = (1 + std::sin(phi)) / (1 - std::sin(phi));
  const double s1c = 1 * Kp + 2 * C * std::sqrt(Kp);   // compression, s3 = 1
  const double s3e = (1 - 2 * C * std::sqrt(Kp)) / Kp; // extension, s1 = 1
  const auto mc = batch::mohrCoulombFit(s1c, 1.0, 1.0, s3e);
  REQUIRE(mc.valid);
  CHECK(mc.phiDegrees == doctest::Approx(25).epsilon(1e-12));
  CHECK(mc.cohesion == doctest::Approx(0.3).epsilon(1e-12));
  CHECK(!batch::mohrCoulombFit(2, 1, 2, 1).valid); // the same circle twice
  const auto pr = batch::principalStresses({2, 0.5, 0.5, 1});
  CHECK(pr[0] + pr[1] == doctest::Approx(3));
  CHECK(pr[0] - pr[1] == doctest::Approx(std::sqrt(2.0)));
}

TEST_CASE("a cohesionless sample (p* = 0) shows no cohesion intercept, p* = 1 does") {
  // Peaks of compression and extension on two small packings each, averaged per test.
  auto intercept = [](double pstar) {
    double s1c = 0, s3c = 0, s1e = 0, s3e = 0;
    for (std::uint64_t seed : {1, 2}) {
      const auto& s = prepared(100, seed, pstar);
      const auto c = run(s, batch::BiaxialMode::Compression, 0.015);
      const auto e = run(s, batch::BiaxialMode::Extension, 0.015);
      REQUIRE(c.result.end == batch::BiaxialEnd::Completed);
      REQUIRE(e.result.end == batch::BiaxialEnd::Completed);
      const auto &pc = peak(c), &pe = peak(e);
      s1c += pc.sigma1, s3c += pc.sigma2, s1e += pe.sigma1, s3e += pe.sigma2;
    }
    return batch::mohrCoulombFit(s1c / 2, s3c / 2, s1e / 2, s3e / 2);
  };
  const auto none = intercept(0.0), some = intercept(1.0);
  REQUIRE(none.valid);
  REQUIRE(some.valid);
  MESSAGE("p* = 0: phi " << none.phiDegrees << " C " << none.cohesion << "; p* = 1: phi "
                         << some.phiDegrees << " C " << some.cohesion);
  // No intercept: |C| / sigma0 small against the p* = 1 intercept (paper: 0.3). 0.08 is the
  // scatter of peak strengths of 100-disc packings (q peaks differ by ~0.2 sigma0 between
  // seeds, which moves C by ~0.05); a spurious intercept from the servo or the stress
  // definition would show at any size.
  CHECK(std::abs(none.cohesion) < 0.08);
  CHECK(some.cohesion > none.cohesion + 0.1);
  CHECK(none.phiDegrees > 10); // still frictional (mu = 0.5)
}

TEST_CASE("the sliding bond rule spends the bonds faster, alike on the host's two pair paths") {
  // DemControls::bondBreaksOnSliding, the study of docs/validation.md: a sliding contact
  // loses its bond too. The host's SIMD pass and its scalar law take the same operations
  // in the same order, so the two curves agree to the bit.
  const auto& s = prepared(100, 1, 1.0);
  auto c = fastControls();
  const auto opening = run(s, batch::BiaxialMode::Compression, 0.01, c);
  c.bondBreaksOnSliding = true;
  const auto sliding = run(s, batch::BiaxialMode::Compression, 0.01, c);
  c.kernel.hostSimd = 0;
  const auto scalar = run(s, batch::BiaxialMode::Compression, 0.01, c);
  REQUIRE(opening.result.end == batch::BiaxialEnd::Completed);
  REQUIRE(sliding.result.end == batch::BiaxialEnd::Completed);
  REQUIRE(scalar.points.size() == sliding.points.size());
  for (std::size_t k = 0; k < sliding.points.size(); ++k) {
    CHECK(scalar.points[k].q == sliding.points[k].q);
    CHECK(scalar.points[k].cohesiveContacts == sliding.points[k].cohesiveContacts);
  }
  const double kept = opening.points.back().cohesiveFraction;
  const double spent = sliding.points.back().cohesiveFraction;
  MESSAGE("cohesive at 1 %: opening " << kept << ", opening or sliding " << spent);
  // At 1 % the paper's rule keeps ~95 % of the bonds (docs/validation.md: 0.84 at 3 % on
  // 400 discs); sliding breaks them from the first loading on.
  CHECK(spent < kept - 0.1);
}

TEST_CASE("extension with strong cohesion passes into tension and reports it") {
  const auto& s = prepared(100, 3, 4.0); // p* = 4: C ~ sigma0, sigma3 can go below zero
  const auto e = run(s, batch::BiaxialMode::Extension, 0.01);
  CHECK(allFinite(e));
  REQUIRE(e.result.end == batch::BiaxialEnd::Completed);
  CHECK(e.result.tension);
  CHECK(e.result.minSigma2 < 0);
  CHECK(e.result.tensionEps1 < 0); // extension: eps1 negative
  CHECK(e.result.maxTensileContacts > 0);
  bool tensile = false;
  for (const auto& p : e.points)
    tensile = tensile || p.stress[3] < 0; // sigma_yy < 0: the sample pulled apart
  CHECK(tensile);
}

TEST_CASE("a test asked beyond what the sample can do ends with a clear message, not NaN") {
  const auto& s = prepared(64, 4, 1.0);
  SUBCASE("compression until the periodic cell is too thin") {
    // The path to the limit is long: fast (I = 1e-3) with a stiffer servo (5x the gain) so
    // that sigma_xx stays within the lost-control threshold; quasi-statics do not matter.
    auto c = fastControls();
    c.inertialNumber = 1e-3;
    c.servoTransits = 0.2;
    c.maxServoInertial = 1e-2;
    const auto r = run(s, batch::BiaxialMode::Compression, 0.85, c, 0.01);
    CHECK(r.result.end != batch::BiaxialEnd::Completed);
    MESSAGE(r.result.message);
    CHECK(r.result.message.find("stopped at eps1") != std::string::npos);
    CHECK(allFinite(r));
    CHECK(r.points.back().eps1 < 0.85);
    for (double x : r.result.final.x)
      CHECK(std::isfinite(x));
  }
  SUBCASE("stress control declared lost beyond a threshold") {
    batch::BiaxialOptions o;
    o.strain = 0.002;
    o.pointEvery = 5e-4;
    o.lostControl = 1e-6; // any servo lag counts as lost control
    const auto r = batch::runBiaxial<Host>(s, o, fastControls(), nullptr);
    CHECK(r.end == batch::BiaxialEnd::LostControl);
    CHECK(r.message.find("can no longer carry the lateral stress") != std::string::npos);
  }
  SUBCASE("options outside their range are refused up front") {
    batch::BiaxialOptions o;
    o.strain = 1.0;
    CHECK_THROWS_AS(batch::runBiaxial<Host>(s, o, fastControls(), nullptr), batch::RevBatchError);
    o.strain = std::nan("");
    CHECK_THROWS_AS(batch::runBiaxial<Host>(s, o, fastControls(), nullptr), batch::RevBatchError);
  }
}
