#include "fem/Mesh.hpp"

#include "fem/Kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace femxdem::fem {

std::string Mesh::elementName(int e) const {
  std::ostringstream s;
  s << "element " << elementIds.at(static_cast<std::size_t>(e)) << " of " << source;
  return s.str();
}

Mesh structuredRectangle(int nx, int ny, double W, double H) {
  if (nx < 1 || ny < 1)
    throw MeshError("structured mesh " + std::to_string(nx) + "x" + std::to_string(ny) +
                    ": need at least one element in each direction");
  if (!(W > 0.0) || !(H > 0.0)) throw MeshError("structured mesh: width and height must be > 0");
  Mesh m;
  m.source = "structured " + std::to_string(nx) + "x" + std::to_string(ny);
  // Node grid on the half-spacing lattice (2nx+1) x (2ny+1) without element centres.
  const int gx = 2 * nx + 1, gy = 2 * ny + 1;
  std::vector<int> id(static_cast<std::size_t>(gx * gy), -1);
  for (int j = 0; j < gy; ++j)
    for (int i = 0; i < gx; ++i) {
      if (i % 2 == 1 && j % 2 == 1) continue;
      id[static_cast<std::size_t>(j * gx + i)] = m.numNodes();
      m.x.push_back(W * i / (gx - 1));
      m.x.push_back(H * j / (gy - 1));
      m.nodeIds.push_back(m.numNodes());
    }
  auto at = [&](int i, int j) { return id[static_cast<std::size_t>(j * gx + i)]; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int I = 2 * i, Jj = 2 * j;
      const int c[8] = {at(I, Jj),     at(I + 2, Jj),     at(I + 2, Jj + 2), at(I, Jj + 2),
                        at(I + 1, Jj), at(I + 2, Jj + 1), at(I + 1, Jj + 2), at(I, Jj + 1)};
      m.conn.insert(m.conn.end(), c, c + 8);
      m.elementIds.push_back(m.numElements());
    }
  for (int i = 0; i < nx; ++i) {
    m.boundaries["bottom"].push_back({at(2 * i, 0), at(2 * i + 2, 0), at(2 * i + 1, 0)});
    m.boundaries["top"].push_back(
        {at(2 * i + 2, gy - 1), at(2 * i, gy - 1), at(2 * i + 1, gy - 1)});
  }
  for (int j = 0; j < ny; ++j) {
    m.boundaries["right"].push_back(
        {at(gx - 1, 2 * j), at(gx - 1, 2 * j + 2), at(gx - 1, 2 * j + 1)});
    m.boundaries["left"].push_back({at(0, 2 * j + 2), at(0, 2 * j), at(0, 2 * j + 1)});
  }
  return m;
}

void validateMesh(const Mesh& m) {
  if (m.numElements() == 0) throw MeshError(m.source + ": the mesh has no 8-node quadrilateral");
  std::vector<char> used(static_cast<std::size_t>(m.numNodes()), 0);
  // Sample the Jacobian at the 2x2 Gauss points, the corners and the mid-sides: Q8
  // Jacobians are polynomial, and a sign change between samples is what inversion or a
  // misplaced mid-side node looks like.
  std::vector<std::pair<double, double>> samples;
  for (int g = 0; g < 4; ++g)
    samples.emplace_back(Gauss2x2::xi(g), Gauss2x2::eta(g));
  for (int a = 0; a < 8; ++a)
    samples.emplace_back(Q8::kXi[a], Q8::kEta[a]);
  samples.emplace_back(0.0, 0.0);
  for (int e = 0; e < m.numElements(); ++e) {
    const int* c = &m.conn[static_cast<std::size_t>(8 * e)];
    std::set<int> distinct(c, c + 8);
    if (distinct.size() != 8)
      throw MeshError(m.elementName(e) + " uses a node twice (degenerate element); fix the "
                                         "mesh so that its 8 nodes are distinct");
    for (int a = 0; a < 8; ++a) {
      if (c[a] < 0 || c[a] >= m.numNodes())
        throw MeshError(m.elementName(e) + " references a node that does not exist");
      used[static_cast<std::size_t>(c[a])] = 1;
    }
    // Size scale: squared diagonal of the corner box.
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (int a = 0; a < 4; ++a) {
      xmin = std::min(xmin, m.x[2 * c[a]]), xmax = std::max(xmax, m.x[2 * c[a]]);
      ymin = std::min(ymin, m.x[2 * c[a] + 1]), ymax = std::max(ymax, m.x[2 * c[a] + 1]);
    }
    const double scale = (xmax - xmin) * (xmax - xmin) + (ymax - ymin) * (ymax - ymin);
    double jmin = 1e300, jmax = -1e300;
    for (auto [xi, eta] : samples) {
      double N[8], dxi[8], deta[8];
      Q8::shape(xi, eta, N, dxi, deta);
      double J[4] = {0, 0, 0, 0};
      for (int a = 0; a < 8; ++a) {
        J[0] += dxi[a] * m.x[2 * c[a]], J[1] += deta[a] * m.x[2 * c[a]];
        J[2] += dxi[a] * m.x[2 * c[a] + 1], J[3] += deta[a] * m.x[2 * c[a] + 1];
      }
      const double det = J[0] * J[3] - J[1] * J[2];
      jmin = std::min(jmin, det), jmax = std::max(jmax, det);
    }
    // 1e-10 of the size scale: far below any usable element, far above round-off.
    if (std::abs(jmin) <= 1e-10 * scale || std::abs(jmax) <= 1e-10 * scale || !(scale > 0.0) ||
        (jmin < 0.0) != (jmax < 0.0))
      throw MeshError(m.elementName(e) +
                      " is degenerate or distorted (its Jacobian vanishes or changes sign "
                      "inside it); move its nodes, mid-side nodes near the edge middles");
    if (jmax < 0.0)
      throw MeshError(m.elementName(e) +
                      " is inverted (nodes clockwise); order its corners counter-clockwise");
  }
  for (int n = 0; n < m.numNodes(); ++n)
    if (!used[static_cast<std::size_t>(n)])
      throw MeshError(m.source + ": node " +
                      std::to_string(m.nodeIds[static_cast<std::size_t>(n)]) +
                      " belongs to no element; remove it");
}

void requireGroups(const Mesh& m, const std::vector<std::string>& names) {
  std::string missing, present;
  for (const auto& n : names)
    if (!m.boundaries.count(n) || m.boundaries.at(n).empty()) missing += " '" + n + "'";
  if (missing.empty()) return;
  for (const auto& [n, edges] : m.boundaries)
    present += " '" + n + "'";
  throw MeshError(m.source + ": missing boundary group(s)" + missing +
                  " (present:" + (present.empty() ? std::string(" none") : present) +
                  "); name the boundary curves with Physical Curve(\"name\") in gmsh");
}

std::vector<OrientedEdge> orientedEdges(const Mesh& m, const std::string& group) {
  auto it = m.boundaries.find(group);
  if (it == m.boundaries.end()) requireGroups(m, {group});
  // Corner pair (sorted) -> (element, local edge) and the number of elements sharing it.
  std::map<std::pair<int, int>, std::pair<OrientedEdge, int>> owner;
  for (int e = 0; e < m.numElements(); ++e) {
    const int* c = &m.conn[static_cast<std::size_t>(8 * e)];
    for (int k = 0; k < 4; ++k) {
      OrientedEdge oe;
      oe.element = e;
      oe.localEdge = k;
      for (int q = 0; q < 3; ++q)
        oe.nodes[q] = c[Q8::kEdges[k][q]];
      auto key = std::minmax(oe.nodes[0], oe.nodes[1]);
      auto [pos, inserted] = owner.emplace(key, std::make_pair(oe, 1));
      if (!inserted) pos->second.second += 1;
    }
  }
  std::vector<OrientedEdge> out;
  for (const auto& edge : it->second) {
    auto key = std::minmax(edge[0], edge[1]);
    auto f = owner.find(key);
    std::ostringstream where;
    where << "boundary group '" << group << "' of " << m.source << ": edge with nodes "
          << m.nodeIds[static_cast<std::size_t>(edge[0])] << "-"
          << m.nodeIds[static_cast<std::size_t>(edge[1])];
    if (f == owner.end())
      throw MeshError(where.str() + " is not an edge of any element; regenerate the mesh");
    if (f->second.second > 1)
      throw MeshError(where.str() + " is shared by two elements (not on the boundary)");
    if (f->second.first.nodes[2] != edge[2])
      throw MeshError(where.str() + " has a mid-side node that differs from its element's");
    out.push_back(f->second.first);
  }
  return out;
}

std::vector<int> groupNodes(const Mesh& m, const std::string& group) {
  auto it = m.boundaries.find(group);
  if (it == m.boundaries.end()) requireGroups(m, {group});
  std::set<int> s;
  for (const auto& e : it->second)
    s.insert(e.begin(), e.end());
  return {s.begin(), s.end()};
}

void dropUnusedNodes(Mesh& m) {
  std::vector<int> map(static_cast<std::size_t>(m.numNodes()), -1);
  std::vector<double> x;
  std::vector<long> ids;
  for (int& n : m.conn) {
    if (n < 0 || n >= m.numNodes())
      throw MeshError(m.source + ": element references a missing node");
    int& t = map[static_cast<std::size_t>(n)];
    if (t < 0) {
      t = static_cast<int>(ids.size());
      x.push_back(m.x[2 * n]), x.push_back(m.x[2 * n + 1]);
      ids.push_back(m.nodeIds[static_cast<std::size_t>(n)]);
    }
    n = t;
  }
  for (auto& [name, edges] : m.boundaries)
    for (auto& e : edges)
      for (int& n : e) {
        const int t = map[static_cast<std::size_t>(n)];
        if (t < 0)
          throw MeshError("boundary group '" + name + "' of " + m.source + " uses node " +
                          std::to_string(m.nodeIds[static_cast<std::size_t>(n)]) +
                          " that belongs to no quadrilateral");
        n = t;
      }
  m.x = std::move(x);
  m.nodeIds = std::move(ids);
}

std::vector<double> atGaussPoints(const Mesh& mesh, const std::vector<double>& nodal) {
  if (nodal.size() != 2 * static_cast<std::size_t>(mesh.numNodes()))
    throw std::invalid_argument("atGaussPoints: a field of " + std::to_string(nodal.size()) +
                                " values on a mesh of " + std::to_string(mesh.numNodes()) +
                                " nodes (2 a node)");
  std::vector<double> out;
  out.reserve(2 * static_cast<std::size_t>(mesh.numGaussPoints()));
  for (int e = 0; e < mesh.numElements(); ++e)
    for (int g = 0; g < Gauss2x2::kPoints; ++g) {
      double N[8], dxi[8], deta[8];
      Q8::shape(Gauss2x2::xi(g), Gauss2x2::eta(g), N, dxi, deta);
      double X = 0, Y = 0;
      for (int a = 0; a < Q8::kNodes; ++a) {
        const int n = mesh.conn[static_cast<std::size_t>(8 * e + a)];
        X += N[a] * nodal[2 * static_cast<std::size_t>(n)];
        Y += N[a] * nodal[2 * static_cast<std::size_t>(n) + 1];
      }
      out.push_back(X), out.push_back(Y);
    }
  return out;
}

} // namespace femxdem::fem
