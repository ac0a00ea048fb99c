// The FEM x DEM material (coupling/DemMaterial): the FEM's view of a batch of REVs.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include "batch/DemAdvanceKernel.hpp"
#include "batch/RevPreparation.hpp"
#include "coupling/DemMaterial.hpp"
#include "fem/Biaxial.hpp"
#include "fem/Mesh.hpp"
#include "io/Hdf5File.hpp"

#include <Kokkos_Core.hpp>

#include <cmath>
#include <cstdio>
#include <string>

using namespace femxdem;
using Exec = Kokkos::DefaultExecutionSpace;

namespace {
batch::RevState preparedRev(int n, std::uint64_t seed) {
  return batch::prepareFromSeeds<Exec>(batch::RevParams{}, n, {seed}, batch::DemControls{},
                                       4000000)[0];
}
// The host backends run a REV on one thread in a fixed order: the same path gives the same
// bits. A Cuda team sums contact forces with atomics; with fp64 atomics (kernel option
// fixed_forces=0) their order varies, so two runs of the same path differ by round-off that the
// DEM's chaotic dynamics amplifies; both still end at equilibrium within the unbalanced-force
// tolerance (1e-4), which on an elastic increment moves the stress by well under 1e-3 of its
// value (the Cuda-vs-host test measured 2.6e-6 sigma0 on the H100). The Cuda default's
// fixed-point sums repeat bitwise in the DEM tests; these tests keep the tolerance on Cuda
// until a GPU run has shown the same of whole material paths.
constexpr bool kBitwiseRepeatable = batch::DemAdvanceKernel<Exec, double>::kSerialTeam;
bool sameRun(double a, double b) {
  return kBitwiseRepeatable ? a == b : std::abs(a - b) <= 1e-3 * std::abs(b);
}
const batch::RevState& rev60() {
  static const batch::RevState s = preparedRev(60, 3);
  return s;
}
} // namespace

TEST_CASE("at F = I the material is the prepared isotropic state, tension positive") {
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  coupling::DemMaterial<Exec> m({rev60(), rev60()}, o);
  std::vector<double> F = {1, 0, 0, 1, 1, 0, 0, 1}, s, C;
  m.evaluate(F, s, &C, 2);
  // Preparation leaves sigma = sigma0 I within its stress tolerance 1e-4 sigma0.
  for (int g = 0; g < 2; ++g) {
    CHECK(s[4 * g + 0] == doctest::Approx(-1.0).epsilon(2e-4));
    CHECK(s[4 * g + 3] == doctest::Approx(-1.0).epsilon(2e-4));
    CHECK(std::abs(s[4 * g + 1]) < 2e-4);
    CHECK(s[4 * g + 1] == s[4 * g + 2]); // symmetrised
  }
  // Compressing (F_yy < 1) must make sigma_yy more negative: d sigma_yy / d F_yy > 0.
  CHECK(C[3 * 4 + 3] > 100);
}

TEST_CASE("stress of the material equals the REV advanced by hand; restore replays it") {
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  coupling::DemMaterial<Exec> m({rev60()}, o);
  std::vector<double> F = {1.0002, 0, 0, 0.999}, s1, s2;
  m.evaluate(F, s1, nullptr, 1);
  typename batch::RevBatch<Exec>::Config cfg;
  cfg.maxParticles = 60;
  batch::RevBatch<Exec> b(cfg);
  b.load(0, rev60());
  b.advance(1000000);
  b.imposeIncrement({{F[0] - 1.0, F[1], F[2], F[3] - 1.0}}); // h = F - F_committed, bit for bit
  b.advance(20000000);
  const auto ref = b.stresses()[0];
  // Same REV, same path, same backend: identical up to the sign convention.
  CHECK(sameRun(s1[0], -ref[0]));
  CHECK(sameRun(s1[3], -ref[3]));
  m.restore();
  m.evaluate(F, s2, nullptr, 1);
  REQUIRE(s2.size() == s1.size());
  for (std::size_t c = 0; c < s1.size(); ++c)
    CHECK(sameRun(s2[c], s1[c]));
}

TEST_CASE("numerical and frozen tangents agree at small strain on an isotropic REV") {
  coupling::DemMaterialOptions o;
  coupling::DemMaterial<Exec> m({rev60()}, o);
  std::vector<double> F = {1, 0, 0, 1 - 1e-5}, s, Cn, Cf;
  m.evaluate(F, s, &Cn, 0);
  m.restore();
  m.evaluate(F, s, &Cf, 2);
  double num = 0, den = 0;
  for (int k = 0; k < 16; ++k)
    num += (Cn[k] - Cf[k]) * (Cn[k] - Cf[k]), den += Cf[k] * Cf[k];
  MESSAGE("|C_numerical - C_frozen| / |C_frozen| = " << std::sqrt(num / den));
  // docs/tangents.md: 1.6e-3 on 100 discs at h = 1e-4; a 60-disc REV is noisier: 3%.
  CHECK(std::sqrt(num / den) < 3e-2);
}

TEST_CASE("auto tangent: the numerical one where it is positive definite") {
  coupling::DemMaterialOptions o;
  coupling::DemMaterial<Exec> m({rev60(), rev60()}, o);
  std::vector<double> F = {1, 0, 0, 1 - 1e-5, 1, 0, 0, 1 - 1e-5}, s, Cn, Ca;
  m.evaluate(F, s, &Cn, 0);
  m.restore();
  m.evaluate(F, s, &Ca, 3);
  // An isotropic REV at small strain has a positive definite numerical tangent (docs/
  // tangents.md: lambda_min ~ 750 sigma0 at the first step): no fallback, and the same
  // evaluation path, so the same numbers exactly on the host. On Cuda two runs of one path
  // differ by round-off (see sameRun); a finite difference over h divides the stress noise
  // (~1e-7 sigma0 measured) by h, small against a tangent of order 1e3 sigma0: 1e-3 of its
  // norm is generous.
  CHECK(m.stats().lastFallbacks == 0);
  if (kBitwiseRepeatable) {
    CHECK(Ca == Cn);
  } else {
    REQUIRE(Ca.size() == Cn.size());
    double diff = 0, norm = 0;
    for (std::size_t k = 0; k < Cn.size(); ++k)
      diff += (Ca[k] - Cn[k]) * (Ca[k] - Cn[k]), norm += Cn[k] * Cn[k];
    CHECK(std::sqrt(diff) <= 1e-3 * std::sqrt(norm));
  }
}

TEST_CASE("the tangent asked for after a stress-only evaluation is the one evaluate gives") {
  // fem::Solver evaluates the stress alone where a step may have converged and asks for the
  // tangent of that trial state only if it has not: it must be the tangent evaluate() with
  // a tangent would have returned, and the stress of the stress-only evaluation the same.
  coupling::DemMaterialOptions o;
  coupling::DemMaterial<Exec> m({rev60(), rev60()}, o);
  const std::vector<double> F = {1.0001, 0, 0, 1 - 2e-4, 1, 1e-4, 0, 1 - 1e-4};
  for (int tangent : {0, 1, 2, 3}) {
    CAPTURE(m.tangentNames()[tangent]);
    std::vector<double> sWith, CWith, sAlone, CAfter;
    m.restore();
    const auto before = m.stats().revSteps;
    m.evaluate(F, sWith, &CWith, tangent);
    const auto withTangent = m.stats().revSteps - before;
    m.restore();
    m.evaluate(F, sAlone, nullptr, tangent);
    const auto afterStress = m.stats().revSteps;
    m.trialTangent(F, CAfter, tangent);
    if (tangent == 0 || tangent == 3) {
      // The base REVs are not run again: the 4 forward-difference copies of each point
      // alone, each about as many DEM steps as its base (the same increment but for eps
      // ~1e-5 in one component), so ~4/5 of the evaluation with the tangent; 0.9 leaves room
      // for the copies' step counts differing from the base's by a few check intervals.
      const auto trial = m.stats().revSteps - afterStress;
      CHECK(trial > 0);
      CHECK(static_cast<double>(trial) < 0.9 * static_cast<double>(withTangent));
    }
    REQUIRE(CAfter.size() == CWith.size());
    for (std::size_t c = 0; c < sWith.size(); ++c)
      CHECK(sameRun(sAlone[c], sWith[c]));
    // On Cuda: the same path twice differs by round-off (sameRun); a tangent over h ~ 1e-5
    // (numerical) or a CG on a contact set that such round-off does not change (frozen):
    // 1e-3 of its norm, as in the auto tangent test.
    double diff = 0, norm = 0;
    for (std::size_t k = 0; k < CWith.size(); ++k)
      diff += (CAfter[k] - CWith[k]) * (CAfter[k] - CWith[k]), norm += CWith[k] * CWith[k];
    if (kBitwiseRepeatable)
      CHECK(CAfter == CWith);
    else
      CHECK(std::sqrt(diff) <= 1e-3 * std::sqrt(norm));
  }
  std::vector<double> C;
  CHECK_THROWS_AS(m.trialTangent({1, 0, 0, 1, 1, 0, 0, 1}, C, 2), std::logic_error);
}

TEST_CASE("minEigenSymmetricStrain: the smallest stiffness on symmetric strains") {
  // -T of plane-strain Hooke (lambda, mu) on (xx, (xy+yx)/sqrt2, yy): eigenvalues 2 mu
  // (twice: deviatoric) and 2 (lambda + mu) (volumetric), so the smallest is 2 mu.
  const double lam = 3, mu = 2;
  batch::Tangent T{};
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k)
      for (int m2 = 0; m2 < 2; ++m2)
        for (int n = 0; n < 2; ++n)
          T[4 * (2 * i + k) + 2 * m2 + n] =
              -(lam * (i == k) * (m2 == n) + mu * ((i == m2) * (k == n) + (i == n) * (k == m2)));
  CHECK(batch::minEigenSymmetricStrain(T) == doctest::Approx(2 * mu).epsilon(1e-12));
  // A softening yy (negative d sigma_yy / d eps_yy beyond lambda's coupling) is not positive.
  T[15] = 1.0;
  CHECK(batch::minEigenSymmetricStrain(T) < 0);
}

TEST_CASE("a coupled biaxial test on 2 elements hardens from the isotropic state") {
  const auto mesh = fem::structuredRectangle(1, 2, 1.0, 2.0);
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  o.controls.inertialNumber = 1e-4;
  std::vector<batch::RevState> revs(mesh.numGaussPoints(), rev60());
  coupling::DemMaterial<Exec> m(revs, o);
  fem::BiaxialOptions b;
  b.sigma0 = 1.0;
  b.strain = 1e-3;
  b.steps = 2;
  b.isotropicSteps = 1;
  b.solver.tangent = 2; // frozen
  b.solver.residualTol = 1e-3;
  b.solver.incrementTol = 1e-7;
  const auto points = fem::runBiaxial(mesh, m, b);
  REQUIRE(points.size() >= 3);
  CHECK(std::abs(points[1].qOverSigma0) < 1e-3); // the isotropic stage is in equilibrium
  CHECK(points.back().eps1 == doctest::Approx(1e-3).epsilon(1e-6));
  // 0.1% axial strain on a REV with E ~ 900 sigma0: q/sigma0 of order 0.5-1.5 (elastic).
  CHECK(points.back().qOverSigma0 > 0.3);
  CHECK(points.back().qOverSigma0 < 2.0);
  CHECK(m.stats().revSteps > 0);
  // Without the per-REV equilibrium exit every REV would run as long as the slowest one:
  // never less work, and here (8 points, some more loaded than others) strictly more.
  CHECK(m.stats().lockstepRevSteps > m.stats().revSteps);
}

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  doctest::Context context(argc, argv);
  return context.run();
}

TEST_CASE("REVs that go on from the last iterate take only the correction") {
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  o.continueIterates = true;
  coupling::DemMaterial<Exec> m({rev60()}, o);
  const std::vector<double> F1 = {1.0002, 0, 0, 0.999}, F2 = {1.0003, 0, 0, 0.9985};
  std::vector<double> s1, s1again, s2, C;
  m.evaluate(F1, s1, nullptr, 1);
  const auto afterFirst = m.stats().revSteps;
  // The same iterate again: the REVs already hold it at equilibrium, nothing runs and the
  // stress is the one they hold (a restarting material would re-run the whole path).
  m.evaluate(F1, s1again, nullptr, 1);
  CHECK(m.stats().revSteps == afterFirst);
  for (std::size_t c = 0; c < s1.size(); ++c)
    CHECK(s1again[c] == s1[c]);
  // The next iterate: the path is committed -> F1 -> F2, the REV advanced by hand the same
  // way gives the same stress.
  m.evaluate(F2, s2, nullptr, 1);
  typename batch::RevBatch<Exec>::Config cfg;
  cfg.maxParticles = 60;
  batch::RevBatch<Exec> b(cfg);
  b.load(0, rev60());
  b.advance(1000000);
  b.imposeIncrement({{F1[0] - 1.0, F1[1], F1[2], F1[3] - 1.0}});
  b.advance(20000000);
  b.imposeIncrement({{F2[0] - F1[0], F2[1] - F1[1], F2[2] - F1[2], F2[3] - F1[3]}});
  b.advance(20000000);
  const auto ref = b.stresses()[0];
  CHECK(sameRun(s2[0], -ref[0]));
  CHECK(sameRun(s2[3], -ref[3]));
  // restore() goes back to the committed REVs: F1 from there is the first evaluation again.
  m.restore();
  std::vector<double> s1restored;
  m.evaluate(F1, s1restored, nullptr, 1);
  for (std::size_t c = 0; c < s1.size(); ++c)
    CHECK(sameRun(s1restored[c], s1[c]));
  // The numerical tangent's copies start from the committed REVs: no copies, no numerical
  // tangent, and a material with both is refused when it is made.
  CHECK_THROWS_AS(m.evaluate(F1, s1, &C, 0), std::invalid_argument);
  o.numericalCopies = true;
  CHECK_THROWS_AS(coupling::DemMaterial<Exec>({rev60()}, o), std::invalid_argument);
}

TEST_CASE("a REV stretched until it has no contact network is accepted with zero stress") {
  // Cohesionless discs (p* = 0; cohesive ones gather into a floating cluster instead).
  // Point 0 is dilated by 30 % each way: the discs part (packing fraction 0.83 -> 0.49, far
  // below jamming) and keep the velocities their released contacts gave them, a gas that
  // never meets the unbalanced-force criterion. Point 1 is held at F = I.
  batch::RevParams loose;
  loose.pstar = 0;
  static const batch::RevState rev =
      batch::prepareFromSeeds<Exec>(loose, 60, {3}, batch::DemControls{}, 4000000)[0];
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  o.controls.inertialNumber = 1e-3; // the stretch in about 3e4 DEM steps
  o.maxStepsPerRev = 400000;
  o.unjammedCheckSteps = 100000;
  const std::vector<double> F = {1.3, 0, 0, 1.3, 1, 0, 0, 1};
  std::vector<double> s, C;
  {
    auto strict = o;
    strict.unjammedCheckSteps = 0; // the criterion alone: the gas is a failure
    coupling::DemMaterial<Exec> m({rev, rev}, strict);
    CHECK_THROWS_AS(m.evaluate(F, s, &C, 2), fem::MaterialFailure);
  }
  coupling::DemMaterial<Exec> m({rev, rev}, o);
  m.evaluate(F, s, &C, 2);
  CHECK(m.stats().lastUnjammed == 1);
  CHECK(m.stats().unjammed == 1);
  for (int c = 0; c < 4; ++c) {
    CHECK(std::abs(s[c]) < o.unjammedStress); // sigma0 = 1
    for (int d = 0; d < 4; ++d)
      CHECK(C[16 * 0 + 4 * c + d] == 0); // no network, no stiffness
  }
  CHECK(s[4 + 0] == doctest::Approx(-1.0).epsilon(2e-4)); // the other point as prepared
  CHECK(C[16 * 1 + 3 * 4 + 3] > 100);
  // The gas was stopped at the first check, not run on to the cap.
  CHECK(m.stats().revSteps < 2 * o.unjammedCheckSteps);
  m.commit();
  m.evaluate(F, s, &C, 2); // the committed gas again: no increment, no failure
  CHECK(std::abs(s[0]) < o.unjammedStress);
  // The numerical and auto tangents (tangent codes 0 and 3) run the same acceptance on the
  // base REVs and their perturbed copies: zero stress and tangent at the gas, and a finite
  // difference of two gas stresses over eps is not taken for a stiffness.
  for (int tangent : {0, 3}) {
    CAPTURE(tangent);
    auto n = o;
    n.numericalCopies = true;
    coupling::DemMaterial<Exec> mn({rev, rev}, n);
    mn.evaluate(F, s, &C, tangent);
    CHECK(mn.stats().lastUnjammed == 1);
    for (int c = 0; c < 16; ++c)
      CHECK(C[c] == 0);
    for (int c = 0; c < 4; ++c)
      CHECK(std::abs(s[c]) < o.unjammedStress);
    CHECK(s[4 + 0] == doctest::Approx(-1.0).epsilon(2e-4));
    CHECK(C[16 * 1 + 3 * 4 + 3] > 100);
    auto strict = n;
    strict.unjammedCheckSteps = 0;
    coupling::DemMaterial<Exec> ms({rev, rev}, strict);
    CHECK_THROWS_AS(ms.evaluate(F, s, &C, tangent), fem::MaterialFailure);
  }
}

TEST_CASE("the REV time splits into advancing, frozen tangents and the rest, and survives a "
          "checkpoint") {
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  o.continueIterates = true;
  coupling::DemMaterial<Exec> m({rev60(), rev60()}, o);
  std::vector<double> F = {1.0001, 0, 0, 0.9998, 1.0001, 0, 0, 0.9998}, s, C;
  // The initial tangent is kept from construction: no frozen tangent is computed.
  m.evaluate(F, s, &C, 1);
  const auto a = m.stats();
  CHECK(a.advanceSeconds > 0);
  CHECK(a.tangentSeconds == 0);
  CHECK(a.advanceSeconds <= a.seconds);
  // A frozen tangent is timed as such, and the parts never exceed the whole.
  F[3] = F[7] = 0.9996;
  m.evaluate(F, s, &C, 2);
  const auto b = m.stats();
  CHECK(b.tangentSeconds > 0);
  CHECK(b.advanceSeconds > a.advanceSeconds);
  CHECK(b.advanceSeconds + b.tangentSeconds <= b.seconds);
  // A stress-only evaluation adds to the advance alone.
  F[3] = F[7] = 0.9995;
  m.evaluate(F, s, nullptr, 2);
  CHECK(m.stats().tangentSeconds == b.tangentSeconds);
  m.commit();
  const std::string path = "test_dem_material_split.h5";
  {
    auto f = io::Hdf5File::create(path);
    f.createGroup("/m");
    m.writeCheckpoint(f, "/m");
    f.commit();
  }
  coupling::DemMaterial<Exec> r({rev60(), rev60()}, o);
  const auto f = io::Hdf5File::openRead(path);
  r.readCheckpoint(f, "/m");
  CHECK(r.stats().advanceSeconds == m.stats().advanceSeconds);
  CHECK(r.stats().tangentSeconds == m.stats().tangentSeconds);
  std::remove(path.c_str());
}
