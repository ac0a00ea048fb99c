// Tangent operators of the REV (issue 5): device replication, numerical tangent against a
// hand finite difference, agreement of the three tangents on an isotropic REV, symmetry
// and definiteness of the frozen-contact tangent, the Piola -> Cauchy conversion. The REV
// cases run on every enabled backend (FEMXDEM_BACKENDS).
#include "TestStates.hpp"
#include "batch/RevTangent.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace femxdem;
using Host = Kokkos::DefaultHostExecutionSpace;

namespace {

// A 100-disc isotropic REV at sigma0 (about 1 s to prepare).
batch::RevState preparedRev() {
  auto s = batch::generateLoosePacking(test::tableOne(), 100, 3, 0.5);
  auto b = test::makeBatch<Host>(1, 100, s.params, batch::DemControls{});
  b.load(0, s);
  REQUIRE(batch::prepareIsotropic(b, 4000000).notConverged == 0);
  auto out = b.extract(0);
  out.prepared = true;
  return out;
}

template <class Exec> batch::RevBatch<Exec> batchFor(const batch::RevState& s, int revs) {
  return test::makeBatch<Exec>(revs, s.numParticles(), s.params, batch::DemControls{});
}

template <class Exec>
std::array<double, 4> stressAfter(const batch::RevState& s, const std::array<double, 4>& h) {
  auto b = batchFor<Exec>(s, 1);
  b.load(0, s);
  b.imposeIncrement({h});
  REQUIRE(b.advance(20000000).notConverged == 0);
  return b.stresses()[0];
}

} // namespace

TEST_CASE_TEMPLATE("replicate: a copy advanced with the original's loading gives identical results",
                   Exec, FEMXDEM_BACKENDS) {
  const auto s = preparedRev();
  auto b = batchFor<Exec>(s, 3);
  b.load(0, s), b.load(1, s), b.load(2, s);
  // Make slot 0 different from the others first (a sheared, unrelaxed state with history).
  b.impose({batch::RevLoading{{0, 2e-4, 0, -1e-4}}, batch::RevLoading{}, batch::RevLoading{}});
  b.advance(3000); // stopped mid-increment: velocities, rates and steps left all in play
  b.copyRev(0, 2);
  const auto a0 = b.extract(0), a2 = b.extract(2);
  CHECK(a0.x == a2.x);
  CHECK(a0.ft == a2.ft);
  CHECK(b.phases()[2] == b.phases()[0]);
  // Continue both (the remaining deformation steps, then relaxation): bit-identical, since
  // a REV's arithmetic depends on its own rows only (on Cuda, in fixed-point force sums
  // whose result does not depend on the order of the shares).
  b.advance(20000000);
  const auto e0 = b.extract(0), e2 = b.extract(2);
  CHECK(e0.x == e2.x);
  CHECK(e0.y == e2.y);
  CHECK(e0.vx == e2.vx);
  CHECK(e0.omega == e2.omega);
  CHECK(e0.ft == e2.ft);
  CHECK(e0.cohesive == e2.cohesive);
  CHECK(b.stresses()[0] == b.stresses()[2]);
  CHECK(b.deformationGradients()[0] == b.deformationGradients()[2]);
  CHECK(b.stresses()[0] != b.stresses()[1]); // slot 1 was not overwritten
  CHECK_THROWS_AS(b.replicate({0, 1}, {2, 2}), batch::RevBatchError);
  CHECK_THROWS_AS(b.replicate({0, 1}, {1, 2}), batch::RevBatchError);
}

TEST_CASE_TEMPLATE("numerical tangent equals a finite difference of two hand-run REVs", Exec,
                   FEMXDEM_BACKENDS) {
  const auto s = preparedRev();
  const std::array<double, 4> h{0, 0, 0, -2e-4};
  batch::TangentLayout layout; // one point, forward differences
  auto b = batchFor<Exec>(s, layout.numRevs());
  b.load(layout.base(0), s);
  batch::NumericalTangentOptions opt;
  opt.epsilon = 1e-5;
  const auto res = batch::numericalTangent(b, layout, {h}, opt);
  const auto s0 = stressAfter<Exec>(s, h);
  CHECK(res.stress[0] == s0); // the base REV of the batch is the REV run alone
  for (int c : {0, 1, 3}) {
    auto hp = h;
    hp[c] += 1e-5;
    const auto sp = stressAfter<Exec>(s, hp);
    // Same REV, same operations in the batch and by hand: equal up to the rounding of the
    // difference quotient itself (1e-16 sigma0 / 1e-5).
    for (int a = 0; a < 4; ++a)
      CHECK(res.tangent[0][4 * a + c] == doctest::Approx((sp[a] - s0[a]) / 1e-5).epsilon(1e-9));
  }
  // Cost: 4 copies, each about as many steps as the base REV.
  CHECK(res.report.revSteps > 4 * res.report.maxStepsOneRev / 2);
}

TEST_CASE_TEMPLATE("isotropic REV at small strain: numerical, initial and frozen tangents agree",
                   Exec, FEMXDEM_BACKENDS) {
  const auto s = preparedRev();
  batch::TangentLayout layout;
  auto b = batchFor<Exec>(s, layout.numRevs());
  b.load(layout.base(0), s);
  const batch::InitialTangent<Exec> initial(b, layout); // kept: the prepared state's
  const auto num = batch::numericalTangent(b, layout, {{0, 0, 0, -1e-4}});
  const auto frozen = batch::frozenTangent(b, {layout.base(0)}); // current (trial) state
  const double dNF = batch::relativeDifference(num.tangent[0], frozen.tangent[0]);
  const double dIF = batch::relativeDifference(initial(0), frozen.tangent[0]);
  MESSAGE("|num - frozen| / |frozen| = " << dNF << ", |initial - frozen| / |frozen| = " << dIF);
  // At 1e-4 strain no contact opens and few slide, so the DEM responds as the spring
  // network; what remains is the stress noise of the equilibrium tolerance (~1e-5 sigma0
  // over eps = 1e-5, i.e. ~1 sigma0 against |T| ~ 1600 sigma0) and the rearrangement over
  // the increment: 1% covers both with margin (measured: a few 1e-3).
  CHECK(dNF < 1e-2);
  CHECK(dIF < 1e-2);
  // Sign: compression positive, so stretching lowers sigma_xx: d sigma_xx / d h_xx < 0.
  CHECK(num.tangent[0][0] < 0);
  CHECK(frozen.tangent[0][0] < 0);
  CHECK(num.epsilon[0] == 1e-5); // the default rule at this increment: the floor
}

TEST_CASE_TEMPLATE("frozen-contact tangent: dP/dF major-symmetric, positive definite in strain",
                   Exec, FEMXDEM_BACKENDS) {
  const auto s = preparedRev();
  auto b = batchFor<Exec>(s, 1);
  b.load(0, s);
  const auto res = batch::frozenTangent(b, {0});
  const auto& A = res.dPdF[0]; // compression positive
  CHECK(res.residual[0] <= 1e-10);
  CHECK(res.particles[0] < s.numParticles()); // this REV has rattlers, and they were removed
  const double scale = batch::frobenius(A);
  // K is symmetric, so the Schur complement is: symmetric up to the CG tolerance 1e-10.
  for (int a = 0; a < 4; ++a)
    for (int c = 0; c < 4; ++c)
      CHECK(std::abs(A[4 * a + c] - A[4 * c + a]) <= 1e-8 * scale);
  // Tension positive -A on symmetric strains e = (xx, (xy+yx)/2, yy): 3x3 Cholesky succeeds.
  const double r = std::sqrt(0.5);
  const double basis[3][4] = {{1, 0, 0, 0}, {0, r, r, 0}, {0, 0, 0, 1}};
  double M[3][3];
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q) {
      M[p][q] = 0;
      for (int a = 0; a < 4; ++a)
        for (int c = 0; c < 4; ++c)
          M[p][q] -= basis[p][a] * A[4 * a + c] * basis[q][c];
    }
  for (int k = 0; k < 3; ++k) {
    for (int m = 0; m < k; ++m)
      M[k][k] -= M[k][m] * M[k][m];
    REQUIRE(M[k][k] > 1e-3 * scale); // strictly positive pivot, not a round-off zero
    M[k][k] = std::sqrt(M[k][k]);
    for (int i = k + 1; i < 3; ++i) {
      for (int m = 0; m < k; ++m)
        M[i][k] -= M[i][m] * M[k][m];
      M[i][k] /= M[k][k];
    }
  }
  // The rigid rotation (0, 1, -1, 0)/sqrt2 only stretches the tangential springs by
  // omega * overlap: its stiffness is tiny but not negative.
  const double rot[4] = {0, r, -r, 0};
  double e = 0;
  for (int a = 0; a < 4; ++a)
    for (int c = 0; c < 4; ++c)
      e -= rot[a] * A[4 * a + c] * rot[c];
  CHECK(e >= -1e-9 * scale);
  CHECK(e < 1e-3 * scale);
}

TEST_CASE_TEMPLATE(
    "frozen-contact tangent: a looser CG tolerance costs fewer iterations, changes little", Exec,
    FEMXDEM_BACKENDS) {
  // fem biaxial --frozen-tol: the CG stops at |r| <= tol |b|. At 1e-4 the tangent's change
  // must stay below what would matter to Newton: the frozen tangent is itself 42 % (median)
  // off the REV's response past the peak (docs/tangents.md) and 1.5e-3 off the numerical
  // tangent at small strain (test above). Bound: 1e-3 of its norm (measured: 4.6e-6).
  const auto s = preparedRev();
  auto b = batchFor<Exec>(s, 1);
  b.load(0, s);
  const auto tight = batch::frozenTangent(b, {0});
  batch::FrozenTangentOptions loose;
  loose.tolerance = 1e-4;
  const auto res = batch::frozenTangent(b, {0}, loose);
  CHECK(res.residual[0] <= 1e-4);
  MESSAGE("CG iterations: " << tight.iterations[0] << " at 1e-10, " << res.iterations[0]
                            << " at 1e-4");
  CHECK(res.iterations[0] < tight.iterations[0] * 3 / 4);
  double diff = 0;
  for (int c = 0; c < 16; ++c)
    diff = std::max(diff, std::abs(res.dPdF[0][c] - tight.dPdF[0][c]));
  MESSAGE("largest |dP/dF(1e-4) - dP/dF(1e-10)| / |dP/dF| = "
          << diff / batch::frobenius(tight.dPdF[0]));
  CHECK(diff <= 1e-3 * batch::frobenius(tight.dPdF[0]));
}

TEST_CASE("Piola -> Cauchy tangent conversion matches a finite difference of sigma = P F^T / J") {
  // A linear P(F) = P0 + A (F - F0) with an arbitrary non-symmetric A; sigma(F) by formula.
  batch::Tangent A;
  for (int c = 0; c < 16; ++c)
    A[c] = std::sin(1.0 + c) * 100;
  const std::array<double, 4> F0{1.01, 0.02, -0.01, 0.97}, P0{1.1, 0.1, -0.05, 0.9};
  auto sigmaOf = [&](const std::array<double, 4>& F) {
    std::array<double, 4> P = P0, s;
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 4; ++c)
        P[a] += A[4 * a + c] * (F[c] - F0[c]);
    const double J = F[0] * F[3] - F[1] * F[2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        s[2 * i + j] = (P[2 * i] * F[2 * j] + P[2 * i + 1] * F[2 * j + 1]) / J;
    return s;
  };
  const auto T = batch::cauchyFromPiolaTangent(A, sigmaOf(F0), F0);
  const double h = 1e-6;
  for (int c = 0; c < 4; ++c) {
    auto Fp = F0, Fm = F0;
    Fp[c] += h, Fm[c] -= h;
    const auto sp = sigmaOf(Fp), sm = sigmaOf(Fm);
    // central difference of a smooth rational function: error ~ h^2 |d3 sigma| ~ 1e-10
    for (int a = 0; a < 4; ++a)
      CHECK(T[4 * a + c] == doctest::Approx((sp[a] - sm[a]) / (2 * h)).epsilon(1e-7));
  }
  const auto C = batch::materialTangent(T);
  CHECK(C[0] == -T[0]);
}

#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
TEST_CASE("tangents: Serial equals OpenMP (one body, both backends)") {
  const auto s = preparedRev();
  const std::array<double, 4> h{1e-4, 0, 0, -1e-4};
  auto run = [&](auto exec) {
    using E = decltype(exec);
    batch::TangentLayout layout;
    auto b = batchFor<E>(s, layout.numRevs());
    b.load(layout.base(0), s);
    const auto num = batch::numericalTangent(b, layout, {h});
    const auto frozen = batch::frozenTangent(b, {layout.base(0)});
    return std::pair{num.tangent[0], frozen.tangent[0]};
  };
  const auto omp = run(Kokkos::OpenMP()), ser = run(Kokkos::Serial());
  // A REV is one team of one thread on both backends: the same operations in the same order.
  CHECK(omp.first == ser.first);
  CHECK(omp.second == ser.second);
}
#endif
