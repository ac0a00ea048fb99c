#pragma once
// Shared helpers of the FEM tests.
#include "fem/Mesh.hpp"
#include "fem/Solver.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace femxdem::fem::test {

// The message of the exception of type E that fn() throws; "(no exception)" if none.
template <class E, class Fn> std::string messageOf(Fn fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  return "(no exception)";
}
inline bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// nx x ny Q8 mesh of [0,W]x[0,H] with interior corner nodes moved by up to `amp` of the
// element size (deterministic pattern) and interior mid-side nodes moved off their chord by
// up to amp/4 of the element size (curved edges). Boundary nodes stay where they are.
inline Mesh distortedRectangle(int nx, int ny, double W, double H, double amp) {
  Mesh m = structuredRectangle(nx, ny, W, H);
  const double hx = W / nx, hy = H / ny;
  auto onBoundary = [&](int n) {
    const double x = m.x[2 * n], y = m.x[2 * n + 1];
    return std::abs(x) < 1e-12 || std::abs(x - W) < 1e-12 || std::abs(y) < 1e-12 ||
           std::abs(y - H) < 1e-12;
  };
  std::vector<char> isCorner(static_cast<std::size_t>(m.numNodes()), 0);
  for (int e = 0; e < m.numElements(); ++e)
    for (int a = 0; a < 4; ++a)
      isCorner[static_cast<std::size_t>(m.conn[8 * e + a])] = 1;
  for (int n = 0; n < m.numNodes(); ++n) {
    if (!isCorner[static_cast<std::size_t>(n)] || onBoundary(n)) continue;
    const double x = m.x[2 * n], y = m.x[2 * n + 1];
    m.x[2 * n] += amp * hx * std::sin(12.9898 * x + 78.233 * y);
    m.x[2 * n + 1] += amp * hy * std::cos(39.346 * x + 11.135 * y);
  }
  for (int e = 0; e < m.numElements(); ++e)
    for (int k = 0; k < 4; ++k) {
      const int c0 = m.conn[8 * e + k], c1 = m.conn[8 * e + (k + 1) % 4],
                mid = m.conn[8 * e + 4 + k];
      if (onBoundary(mid)) continue;
      const double dx = m.x[2 * c1] - m.x[2 * c0], dy = m.x[2 * c1 + 1] - m.x[2 * c0 + 1];
      const double off = 0.25 * amp * std::sin(3.7 * mid);
      m.x[2 * mid] = 0.5 * (m.x[2 * c0] + m.x[2 * c1]) - off * dy;
      m.x[2 * mid + 1] = 0.5 * (m.x[2 * c0 + 1] + m.x[2 * c1 + 1]) + off * dx;
    }
  return m;
}

// All nodes on the outer boundary (any group).
inline std::vector<int> boundaryNodes(const Mesh& m) {
  std::vector<int> out;
  for (const auto& [name, edges] : m.boundaries)
    for (int n : groupNodes(m, name))
      out.push_back(n);
  return out;
}

// Stage prescribing u = (F - I) X - uNow on every boundary node (both components).
inline Stage homogeneousStage(const Mesh& m, const std::vector<double>& uNow, const double F[4],
                              int steps) {
  Stage s;
  s.name = "homogeneous";
  s.steps = steps;
  for (int n : boundaryNodes(m))
    for (int i = 0; i < 2; ++i) {
      const double X = m.x[2 * n], Y = m.x[2 * n + 1];
      const double target = (F[2 * i] - (i == 0)) * X + (F[2 * i + 1] - (i == 1)) * Y;
      s.dofs.push_back(2 * n + i);
      s.increments.push_back(target - uNow[static_cast<std::size_t>(2 * n + i)]);
    }
  return s;
}

} // namespace femxdem::fem::test
