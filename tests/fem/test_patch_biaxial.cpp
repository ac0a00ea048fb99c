// Patch tests, homogeneous biaxial against closed forms, objectivity.
#include "Helpers.hpp"

#include "fem/AnalyticMaterials.hpp"
#include "fem/Biaxial.hpp"
#include "fem/Gmsh.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <string>

using namespace femxdem::fem;
using femxdem::fem::test::distortedRectangle;
using femxdem::fem::test::homogeneousStage;

namespace {
const ElasticConstants kC{1000.0, 0.3};

// Max over nodes of |u - (F - I) X| and over points of |sigma - sigma(F)|.
void patchErrors(const Solver& s, const double F[4],
                 const std::function<void(const double*, double*)>& law, double& uErr,
                 double& sErr) {
  const Mesh& m = s.mesh();
  uErr = sErr = 0;
  for (int n = 0; n < m.numNodes(); ++n)
    for (int i = 0; i < 2; ++i) {
      const double ex =
          (F[2 * i] - (i == 0)) * m.x[2 * n] + (F[2 * i + 1] - (i == 1)) * m.x[2 * n + 1];
      uErr = std::max(uErr, std::abs(s.displacement()[2 * n + i] - ex));
    }
  double sx[4];
  law(F, sx);
  for (std::size_t p = 0; p < s.gaussCauchy().size() / 4; ++p)
    for (int k = 0; k < 4; ++k)
      sErr = std::max(sErr, std::abs(s.gaussCauchy()[4 * p + k] - sx[k]));
}
} // namespace

TEST_CASE("patch test: constant strain exact on distorted Q8 meshes") {
  for (double amp : {0.2, 0.35}) {
    const Mesh m = distortedRectangle(3, 3, 1.0, 1.0, amp);
    validateMesh(m);
    SUBCASE("small strain, elastic") {
      const double F[4] = {1.0 + 1e-3, 4e-4, -2e-4, 1.0 - 5e-4};
      LinearElastic mat(static_cast<std::size_t>(m.numGaussPoints()), kC);
      Solver s(m, mat);
      s.runStage(homogeneousStage(m, s.displacement(), F, 1));
      double ue, se;
      patchErrors(
          s, F, [&](const double* f, double* o) { LinearElastic::stress(kC, f, o, nullptr); }, ue,
          se);
      MESSAGE("amp " << amp << " elastic: max|u err| " << ue << ", max|sigma err| " << se);
      CHECK(ue < 1e-13); // round-off of a 32-node solve, displacements ~1e-3
      CHECK(se < 1e-9);  // stresses ~1 (E 1000 x strain 1e-3), round-off of F times E
    }
    SUBCASE("finite strain, neo-Hookean") {
      const double F[4] = {1.15, 0.2, -0.05, 0.85};
      NeoHookean mat(static_cast<std::size_t>(m.numGaussPoints()), kC);
      Solver s(m, mat);
      s.runStage(homogeneousStage(m, s.displacement(), F, 3));
      double ue, se;
      patchErrors(
          s, F, [&](const double* f, double* o) { NeoHookean::stress(kC, f, o, nullptr); }, ue, se);
      MESSAGE("amp " << amp << " neo-Hookean: max|u err| " << ue << ", max|sigma err| " << se);
      CHECK(ue < 1e-12); // Newton stops at residual 1e-9 relative; quadratic, so ~1e-15
      CHECK(se < 1e-8);  // stresses ~100
    }
  }
}

namespace {
// Closed form of the biaxial test for a homogeneous F = diag(a1, a2): isotropic stage to
// sigma = -sigma0 I, then a2 = a (1 - strain) and a1 from sigma_xx(a1, a2) = -sigma0.
// Returns q/sigma0 = (-sigma_yy - sigma0)/sigma0.
double closedFormQ(const std::function<void(const double*, double*)>& law, double sigma0,
                   double strain, double* epsV = nullptr) {
  auto solveScalar = [&](std::function<double(double)> g) {
    double a = 1.0;
    for (int k = 0; k < 60; ++k) {
      const double h = 1e-7, d = (g(a + h) - g(a - h)) / (2 * h);
      a -= g(a) / d;
    }
    return a;
  };
  const double a = solveScalar([&](double t) {
    const double F[4] = {t, 0, 0, t};
    double s[4];
    law(F, s);
    return s[0] + sigma0;
  });
  const double a2 = a * (1.0 - strain);
  const double a1 = solveScalar([&](double t) {
    const double F[4] = {t, 0, 0, a2};
    double s[4];
    law(F, s);
    return s[0] + sigma0;
  });
  const double F[4] = {a1, 0, 0, a2};
  double s[4];
  law(F, s);
  if (epsV) *epsV = 1.0 - (a1 * a2) / (a * a);
  return (-s[3] - sigma0) / sigma0;
}
} // namespace

TEST_CASE("homogeneous biaxial matches the closed form (elastic and neo-Hookean)") {
  const double sigma0 = 10.0;
  const Mesh structured = structuredRectangle(4, 8, 1.0, 2.0);
  const Mesh unstructured = readGmsh(std::string(FEMXDEM_MESH_DIR) + "/biaxial_fd106.msh");
  // Compression, and extension (a negative strain: the top pulled up, sigma1 below sigma0).
  for (const double strain : {0.1, -0.1})
    for (const Mesh* m : {&structured, &unstructured})
      for (const std::string name : {"elastic", "neo-hookean"}) {
        auto mat = makeAnalyticMaterial(name, static_cast<std::size_t>(m->numGaussPoints()), kC);
        BiaxialOptions o;
        o.sigma0 = sigma0;
        o.strain = strain;
        o.steps = 4;
        const auto pts = runBiaxial(*m, *mat, o);
        auto law = [&](const double* f, double* out) {
          if (name == "elastic")
            LinearElastic::stress(kC, f, out, nullptr);
          else
            NeoHookean::stress(kC, f, out, nullptr);
        };
        double epsV = 0;
        const double q = closedFormQ(law, sigma0, strain, &epsV);
        MESSAGE(m->source << " " << name << " strain " << strain << ": q/sigma0 FEM "
                          << pts.back().qOverSigma0 << " closed form " << q << ", eps_v "
                          << pts.back().epsV << " vs " << epsV);
        CHECK(pts.back().eps1 == doctest::Approx(strain).epsilon(1e-12));
        // The FE solution of a homogeneous state is exact; the error budget is the Newton
        // tolerance (1e-9 relative) amplified by q/sigma0 ~ 10.
        CHECK(pts.back().qOverSigma0 == doctest::Approx(q).epsilon(1e-7));
        CHECK(pts.back().epsV == doctest::Approx(epsV).epsilon(1e-7));
        // Isotropic stage: q = 0 at its end.
        CHECK(std::abs(pts[static_cast<std::size_t>(o.isotropicSteps)].qOverSigma0) < 1e-8);
        CHECK((strain > 0 ? pts.back().qOverSigma0 > 0 : pts.back().qOverSigma0 < 0));
      }
}

TEST_CASE("the biaxial test refuses a zero strain or one of 100 % or more") {
  const Mesh m = structuredRectangle(1, 2, 1.0, 2.0);
  for (const double strain : {0.0, 1.0, -1.0, 1.5}) {
    BiaxialOptions o;
    o.strain = strain;
    CHECK_THROWS_WITH_AS(checkBiaxial(m, o), doctest::Contains("must lie in (-1, 0) or (0, 1)"),
                         std::invalid_argument);
  }
}

TEST_CASE("rigid rotation of the whole sample: no stress change with neo-Hookean") {
  const Mesh m = distortedRectangle(4, 4, 1.0, 1.0, 0.25);
  const double F1[4] = {1.1, 0.05, 0.0, 0.92};
  for (const std::string name : {"neo-hookean", "elastic"}) {
    auto mat = makeAnalyticMaterial(name, static_cast<std::size_t>(m.numGaussPoints()), kC);
    SolverOptions opt;
    opt.absoluteResidualTol = 1e-10; // forces of order E h ~ 1e3: 1e-13 relative
    Solver s(m, *mat, opt);
    s.runStage(homogeneousStage(m, s.displacement(), F1, 2));
    const std::vector<double> sigma1 = s.gaussCauchy();
    const double th = M_PI / 2;
    const double c = std::cos(th), sn = std::sin(th);
    // Rotate in 9 steps of 10 degrees: the path is a rotation, not a chord.
    for (int k = 1; k <= 9; ++k) {
      const double t = th * k / 9, ck = std::cos(t), sk = std::sin(t);
      const double Rk[4] = {ck * F1[0] - sk * F1[2], ck * F1[1] - sk * F1[3],
                            sk * F1[0] + ck * F1[2], sk * F1[1] + ck * F1[3]};
      s.runStage(homogeneousStage(m, s.displacement(), Rk, 1));
    }
    // Compare R^T sigma R with the state before the rotation.
    double err = 0, scale = 0;
    for (std::size_t p = 0; p < sigma1.size() / 4; ++p) {
      const double* sg = &s.gaussCauchy()[4 * p];
      const double R[4] = {c, -sn, sn, c};
      double back[4]; // (R^T sigma R)_ij = R_ki sigma_kl R_lj
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          back[2 * i + j] = 0;
          for (int k = 0; k < 2; ++k)
            for (int l = 0; l < 2; ++l)
              back[2 * i + j] += R[2 * k + i] * sg[2 * k + l] * R[2 * l + j];
        }
      for (int k = 0; k < 4; ++k) {
        err = std::max(err, std::abs(back[k] - sigma1[4 * p + k]));
        scale = std::max(scale, std::abs(sigma1[4 * p + k]));
      }
    }
    MESSAGE(name << ": max |R^T sigma R - sigma_before| = " << err << " (stress scale " << scale
                 << ")");
    if (name == "neo-hookean")
      CHECK(err < 1e-9 * scale); // Newton tolerance 1e-9 relative
    else
      CHECK(err > 0.1 * scale); // Hooke of sym(F) - I: a rotation shows up as strain
  }
}
