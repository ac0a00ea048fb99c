// Mesh convergence against the Timoshenko-Goodier cantilever (plane strain).
//
// Exact field (Timoshenko & Goodier, Theory of Elasticity, 3rd ed., sect. 21), beam
// 0 <= x <= L, -c <= y <= c, end load P at x = 0, built in at x = L, plane-stress constants
// replaced by E' = E/(1-nu^2), nu' = nu/(1-nu) for plane strain:
//   u = -P x^2 y/(2E'I) - nu' P y^3/(6E'I) + P y^3/(6GI) + (P L^2/(2E'I) - P c^2/(2GI)) y
//   v = nu' P x y^2/(2E'I) + P x^3/(6E'I) - P L^2 x/(2E'I) + P L^3/(3E'I),  I = 2c^3/3.
// It satisfies equilibrium without body force, so prescribing it on the whole boundary
// makes the FE solution converge to it. The field is cubic, outside the Q8 space, so the
// L2 displacement error should fall as h^3. The load is tiny (strains ~1e-9) so that the
// finite-strain solver is linear to far below the discretisation error.
#include "fem/AnalyticMaterials.hpp"
#include "fem/Kinematics.hpp"
#include "fem/Solver.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace femxdem::fem;

namespace {
struct Cantilever {
  double E = 1000.0, nu = 0.3, L = 4.0, c = 0.5, P = 1e-5;
  void exact(double x, double y, double& u, double& v) const {
    const double Ep = E / (1 - nu * nu), nup = nu / (1 - nu), G = E / (2 * (1 + nu));
    const double I = 2 * c * c * c / 3;
    u = -P * x * x * y / (2 * Ep * I) - nup * P * y * y * y / (6 * Ep * I) +
        P * y * y * y / (6 * G * I) + (P * L * L / (2 * Ep * I) - P * c * c / (2 * G * I)) * y;
    v = nup * P * x * y * y / (2 * Ep * I) + P * x * x * x / (6 * Ep * I) -
        P * L * L * x / (2 * Ep * I) + P * L * L * L / (3 * Ep * I);
  }
};

// Relative L2 error of the displacement, 3x3 Gauss per element (exact for the error of a
// cubic field on affine elements up to a degree-6 integrand; enough for a rate).
double solveAndError(int nx, int ny, const Cantilever& cb) {
  Mesh m = structuredRectangle(nx, ny, cb.L, 2 * cb.c);
  for (int n = 0; n < m.numNodes(); ++n)
    m.x[2 * n + 1] -= cb.c;
  LinearElastic mat(static_cast<std::size_t>(m.numGaussPoints()), {cb.E, cb.nu});
  SolverOptions opt;
  // Strains ~2e-7 carry ~1e-16/2e-7 = 5e-10 relative round-off in F = I + grad u, the
  // residual floor (it grows with the node count). The problem is linear to ~2e-7, so the
  // first Newton solve is already that accurate; 1e-6 only stops Newton above the floor.
  opt.residualTol = 1e-6;
  Solver s(m, mat, opt);
  Stage st;
  st.name = "exact boundary displacement";
  for (const auto& [name, edges] : m.boundaries)
    for (int n : groupNodes(m, name)) {
      double u, v;
      cb.exact(m.x[2 * n], m.x[2 * n + 1], u, v);
      st.dofs.push_back(2 * n), st.increments.push_back(u);
      st.dofs.push_back(2 * n + 1), st.increments.push_back(v);
    }
  s.runStage(st);
  const double g3[3] = {-std::sqrt(0.6), 0, std::sqrt(0.6)}, w3[3] = {5. / 9, 8. / 9, 5. / 9};
  double err = 0, norm = 0;
  for (int e = 0; e < m.numElements(); ++e)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double N[8], dx[8], de[8], X = 0, Y = 0, uh = 0, vh = 0, J[4] = {0, 0, 0, 0};
        Q8::shape(g3[i], g3[j], N, dx, de);
        for (int a = 0; a < 8; ++a) {
          const int n = m.conn[8 * e + a];
          X += N[a] * m.x[2 * n], Y += N[a] * m.x[2 * n + 1];
          uh += N[a] * s.displacement()[2 * n], vh += N[a] * s.displacement()[2 * n + 1];
          J[0] += dx[a] * m.x[2 * n], J[1] += de[a] * m.x[2 * n];
          J[2] += dx[a] * m.x[2 * n + 1], J[3] += de[a] * m.x[2 * n + 1];
        }
        double u, v;
        cb.exact(X, Y, u, v);
        const double w = w3[i] * w3[j] * (J[0] * J[3] - J[1] * J[2]);
        err += w * ((uh - u) * (uh - u) + (vh - v) * (vh - v));
        norm += w * (u * u + v * v);
      }
  return std::sqrt(err / norm);
}
} // namespace

TEST_CASE("cantilever: L2 displacement error converges as h^3") {
  const Cantilever cb;
  double prev = 0;
  double rates[3] = {0, 0, 0};
  int k = 0;
  for (int r : {1, 2, 4, 8}) {
    const double e = solveAndError(4 * r, r, cb);
    if (prev > 0) rates[k++] = std::log2(prev / e);
    MESSAGE("mesh " << 4 * r << "x" << r << " (h = " << 1.0 / r << "): relative L2 error " << e
                    << (prev > 0 ? " rate " + std::to_string(std::log2(prev / e)) : ""));
    prev = e;
  }
  // Q8 serendipity contains all quadratics: theory gives rate 3 in L2 for smooth solutions.
  // The band allows the pre-asymptotic coarse meshes; the finest pair must be close to 3.
  CHECK(rates[2] > 2.8);
  CHECK(rates[2] < 3.2);
  CHECK(rates[1] > 2.6);
}
