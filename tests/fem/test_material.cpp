// Materials and the Cauchy -> first Piola-Kirchhoff conversion, point by point.
#include "fem/AnalyticMaterials.hpp"
#include "fem/Kinematics.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>

using namespace femxdem::fem;

namespace {
const ElasticConstants kC{1000.0, 0.3};
// Deformation gradients from mild to strong, with rotation and shear.
const double kFs[3][4] = {{1.0, 0.0, 0.0, 1.0}, {1.02, -0.01, 0.015, 0.97}, {1.3, 0.4, -0.2, 0.8}};

// Central differences of a 4 -> 4 map; column b = d out / d F_b.
void centralDiff(const std::function<void(const double*, double*)>& f, const double F[4], double h,
                 double out[16]) {
  for (int b = 0; b < 4; ++b) {
    double Fp[4], Fm[4], vp[4], vm[4];
    for (int k = 0; k < 4; ++k)
      Fp[k] = Fm[k] = F[k];
    Fp[b] += h, Fm[b] -= h;
    f(Fp, vp), f(Fm, vm);
    for (int a = 0; a < 4; ++a)
      out[4 * a + b] = (vp[a] - vm[a]) / (2 * h);
  }
}
double maxAbs(const double* v, int n) {
  double m = 0;
  for (int i = 0; i < n; ++i)
    m = std::max(m, std::abs(v[i]));
  return m;
}
} // namespace

TEST_CASE("material tangents match central differences of sigma(F)") {
  for (auto law : {&LinearElastic::stress, &NeoHookean::stress})
    for (const auto& F : kFs) {
      double s[4], C[16], fd[16];
      law(kC, F, s, C);
      centralDiff([&](const double* f, double* o) { law(kC, f, o, nullptr); }, F, 1e-6, fd);
      double err[16];
      for (int k = 0; k < 16; ++k)
        err[k] = C[k] - fd[k];
      // h = 1e-6: truncation ~h^2 |d3 sigma| ~1e-9 E, round-off ~1e-16 E / h = 1e-10 E.
      CHECK(maxAbs(err, 16) <= 1e-6 * maxAbs(C, 16));
    }
}

TEST_CASE("Cauchy -> P conversion and dP/dF match finite differences") {
  for (const auto& F : kFs) {
    auto P = [&](const double* f, double* out) {
      double s[4];
      NeoHookean::stress(kC, f, s, nullptr);
      cauchyToFirstPiola(f, s, nullptr, out, nullptr);
    };
    double s[4], C[16], Pv[4], A[16], fd[16];
    NeoHookean::stress(kC, F, s, C);
    cauchyToFirstPiola(F, s, C, Pv, A);
    centralDiff(P, F, 1e-6, fd);
    double err[16];
    for (int k = 0; k < 16; ++k)
      err[k] = A[k] - fd[k];
    MESSAGE("F = (" << F[0] << "," << F[1] << "," << F[2] << "," << F[3]
                    << "): max |dP/dF - FD| = " << maxAbs(err, 16));
    CHECK(maxAbs(err, 16) <= 1e-6 * maxAbs(A, 16)); // same FD error budget as above
  }
}

TEST_CASE("neo-Hookean P equals dW/dF of the stated energy") {
  // W = mu/2 (tr F^T F + 1 - 3) - mu ln J + lambda/2 (ln J)^2 (plane strain, F33 = 1).
  const double mu = kC.mu(), lam = kC.lambda();
  auto W = [&](const double* f) {
    const double J = f[0] * f[3] - f[1] * f[2];
    const double I1 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] + f[3] * f[3] + 1.0;
    return 0.5 * mu * (I1 - 3.0) - mu * std::log(J) + 0.5 * lam * std::log(J) * std::log(J);
  };
  for (const auto& F : kFs) {
    double s[4], P[4];
    NeoHookean::stress(kC, F, s, nullptr);
    cauchyToFirstPiola(F, s, nullptr, P, nullptr);
    for (int b = 0; b < 4; ++b) {
      double Fp[4], Fm[4];
      for (int k = 0; k < 4; ++k)
        Fp[k] = Fm[k] = F[k];
      Fp[b] += 1e-6, Fm[b] -= 1e-6;
      const double dW = (W(Fp) - W(Fm)) / 2e-6;
      CHECK(std::abs(dW - P[b]) <= 1e-6 * kC.E); // FD of W: round-off 1e-16 W/h ~ 1e-10 E
    }
  }
}

TEST_CASE("neo-Hookean is objective point-wise, Hooke is not") {
  const double th = 0.7, R[4] = {std::cos(th), -std::sin(th), std::sin(th), std::cos(th)};
  const double* F = kFs[2];
  double RF[4];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      RF[2 * i + j] = R[2 * i] * F[j] + R[2 * i + 1] * F[2 + j];
  auto rotated = [&](const double s[4], double out[4]) { // R s R^T
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        double v = 0;
        for (int k = 0; k < 2; ++k)
          for (int l = 0; l < 2; ++l)
            v += R[2 * i + k] * s[2 * k + l] * R[2 * j + l];
        out[2 * i + j] = v;
      }
  };
  double s[4], sR[4], expect[4];
  NeoHookean::stress(kC, F, s, nullptr);
  NeoHookean::stress(kC, RF, sR, nullptr);
  rotated(s, expect);
  for (int k = 0; k < 4; ++k)
    CHECK(sR[k] == doctest::Approx(expect[k]).epsilon(1e-12));
  LinearElastic::stress(kC, F, s, nullptr);
  LinearElastic::stress(kC, RF, sR, nullptr);
  rotated(s, expect);
  double diff = 0;
  for (int k = 0; k < 4; ++k)
    diff = std::max(diff, std::abs(sR[k] - expect[k]));
  CHECK(diff > 1.0); // the small-strain law sees a rotation as strain: ~E * (1 - cos th)
}

TEST_CASE("batched evaluation, tangent selection and refusals") {
  NeoHookean m(3, kC);
  CHECK(tangentIndex(m, "initial") == 1);
  CHECK_THROWS_WITH_AS(tangentIndex(m, "secant"), doctest::Contains("exact, initial"),
                       std::invalid_argument);
  std::vector<double> F = {1, 0, 0, 1, 1.1, 0, 0, 0.9, 1, 0.2, 0, 1}, s, C;
  m.evaluate(F, s, &C, 0);
  CHECK(s.size() == 12);
  CHECK(C.size() == 48);
  double one[4], Cone[16];
  NeoHookean::stress(kC, &F[4], one, Cone);
  for (int k = 0; k < 4; ++k)
    CHECK(s[4 + k] == one[k]);
  m.evaluate(F, s, &C, 1);
  NeoHookean::stress(kC, &F[0], one, Cone); // initial tangent = exact tangent at F = I
  for (int k = 0; k < 16; ++k)
    CHECK(C[32 + k] == Cone[k]);
  F[8] = -1.0; // point 2 inverted
  CHECK_THROWS_WITH_AS(m.evaluate(F, s, nullptr, 0), doctest::Contains("Gauss point 2"),
                       MaterialFailure);
  CHECK_THROWS_AS(LinearElastic(1, ElasticConstants{1.0, 0.5}), std::invalid_argument);
  CHECK_THROWS_AS(makeAnalyticMaterial("plastic", 1, kC), std::invalid_argument);
}
