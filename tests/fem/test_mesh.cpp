// Structured meshes, gmsh 2.2 / 4.1 readers, refusal of bad meshes.
#include "fem/Gmsh.hpp"
#include "fem/Kinematics.hpp"
#include "fem/Mesh.hpp"

#include "Helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace femxdem::fem;
using femxdem::fem::test::has;
using femxdem::fem::test::messageOf;

namespace {
std::string data(const std::string& f) {
  return std::string(FEMXDEM_TEST_DATA_DIR) + "/" + f;
}
std::string meshes(const std::string& f) {
  return std::string(FEMXDEM_MESH_DIR) + "/" + f;
}
double area(const Mesh& m) {
  double a = 0;
  for (int e = 0; e < m.numElements(); ++e)
    for (int g = 0; g < 4; ++g) {
      double N[8], dx[8], de[8], J[4] = {0, 0, 0, 0};
      Q8::shape(Gauss2x2::xi(g), Gauss2x2::eta(g), N, dx, de);
      for (int k = 0; k < 8; ++k) {
        const int n = m.conn[8 * e + k];
        J[0] += dx[k] * m.x[2 * n], J[1] += de[k] * m.x[2 * n];
        J[2] += dx[k] * m.x[2 * n + 1], J[3] += de[k] * m.x[2 * n + 1];
      }
      a += J[0] * J[3] - J[1] * J[2];
    }
  return a;
}
} // namespace

TEST_CASE("Q8 shape functions: partition of unity, Kronecker property, derivative sums") {
  for (int a = 0; a < 8; ++a) {
    double N[8], dx[8], de[8];
    Q8::shape(Q8::kXi[a], Q8::kEta[a], N, dx, de);
    for (int b = 0; b < 8; ++b)
      CHECK(N[b] == doctest::Approx(a == b ? 1.0 : 0.0));
  }
  double N[8], dx[8], de[8], s = 0, sx = 0, se = 0;
  Q8::shape(0.3, -0.7, N, dx, de);
  for (int b = 0; b < 8; ++b)
    s += N[b], sx += dx[b], se += de[b];
  CHECK(s == doctest::Approx(1.0));
  CHECK(std::abs(sx) < 1e-14); // exact zero up to round-off
  CHECK(std::abs(se) < 1e-14);
}

TEST_CASE("structured rectangles: FD64 and FD128 layouts") {
  const Mesh fd128 = structuredRectangle(8, 16, 1.0, 2.0);
  CHECK(fd128.numElements() == 128);
  CHECK(fd128.numNodes() == 17 * 33 - 128);
  CHECK(area(fd128) == doctest::Approx(2.0).epsilon(1e-13));
  const Mesh fd64 = structuredRectangle(8, 8, 1.0, 2.0);
  CHECK(fd64.numElements() == 64);
  for (const char* g : {"bottom", "right", "top", "left"}) {
    CHECK(orientedEdges(fd128, g).size() ==
          (std::string(g) == "bottom" || std::string(g) == "top" ? 8u : 16u));
  }
  validateMesh(fd128);
  CHECK_THROWS_AS(structuredRectangle(0, 4, 1, 1), MeshError);
}

TEST_CASE("gmsh 2.2 and 4.1 readers give the same two-element mesh") {
  const Mesh a = readGmsh(data("two_quads_v22.msh"));
  const Mesh b = readGmsh(data("two_quads_v41.msh"));
  for (const Mesh* m : {&a, &b}) {
    CHECK(m->numElements() == 2);
    CHECK(m->numNodes() == 13);
    CHECK(area(*m) == doctest::Approx(2.0).epsilon(1e-12));
    CHECK(m->boundaries.at("bottom").size() == 2);
    CHECK(m->boundaries.at("right").size() == 1);
    CHECK(groupNodes(*m, "top").size() == 5);
    CHECK(m->boundaries.count("domain") == 0);                // surface groups are not boundaries
    CHECK(m->regions.at("domain") == std::vector<int>{0, 1}); // they are regions
  }
  CHECK(a.conn == b.conn);
  for (std::size_t i = 0; i < a.x.size(); ++i)
    CHECK(a.x[i] == doctest::Approx(b.x[i]));
  // Oriented from the elements: the right edge runs bottom -> top.
  const auto r = orientedEdges(a, "right");
  CHECK(a.x[2 * r[0].nodes[1] + 1] > a.x[2 * r[0].nodes[0] + 1]);
}

TEST_CASE("committed biaxial meshes read in both formats") {
  const Mesh m41 = readGmsh(meshes("biaxial_fd106.msh"));
  const Mesh m22 = readGmsh(meshes("biaxial_fd106_v22.msh"));
  CHECK(m41.numElements() == 104);
  CHECK(m22.numElements() == 104);
  CHECK(area(m41) == doctest::Approx(2.0).epsilon(1e-10)); // straight-sided: exact area
  requireGroups(m41, {"bottom", "right", "top", "left"});
}

TEST_CASE("bad meshes are refused with a message naming the element or group") {
  {
    const std::string msg = messageOf<MeshError>([&] { readGmsh(data("inverted_v22.msh")); });
    MESSAGE(msg);
    CHECK(has(msg, "element 8 of"));
    CHECK(has(msg, "inverted"));
  }
  {
    const std::string msg = messageOf<MeshError>([&] { readGmsh(data("degenerate_v22.msh")); });
    MESSAGE(msg);
    CHECK(has(msg, "element 7 of"));
    CHECK(has(msg, "degenerate"));
  }
  {
    const std::string msg = messageOf<MeshError>([&] { readGmsh(data("triangles_v22.msh")); });
    MESSAGE(msg);
    CHECK(has(msg, "6-node triangle"));
    CHECK(has(msg, "8-node"));
  }
  const Mesh noTop = readGmsh(data("missing_top_v41.msh"));
  CHECK_THROWS_WITH_AS(requireGroups(noTop, {"bottom", "right", "top", "left"}),
                       doctest::Contains("'top'"), MeshError);
  CHECK_THROWS_WITH_AS(readGmsh(data("does_not_exist.msh")), doctest::Contains("cannot open"),
                       MeshError);
  Mesh m = structuredRectangle(2, 2, 1, 1);
  std::swap(m.conn[8 * 3 + 1], m.conn[8 * 3 + 3]); // element index 3 (id 4): corners clockwise
  std::swap(m.conn[8 * 3 + 4], m.conn[8 * 3 + 7]);
  std::swap(m.conn[8 * 3 + 5], m.conn[8 * 3 + 6]);
  CHECK_THROWS_WITH_AS(validateMesh(m), doctest::Contains("element 4 of structured 2x2"),
                       MeshError);
  Mesh d = structuredRectangle(2, 2, 1, 1);
  d.conn[8 * 1 + 2] = d.conn[8 * 1 + 1]; // element index 1 (id 2) uses a node twice
  CHECK_THROWS_WITH_AS(validateMesh(d), doctest::Contains("element 2 of"), MeshError);
}
