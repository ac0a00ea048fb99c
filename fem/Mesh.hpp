#pragma once
// Q8 meshes: nodes, 8-node quadrilaterals (gmsh node order, counter-clockwise) and named
// boundary groups made of 3-node edges. Node and element indices are 0-based positions;
// the ids of the source (gmsh tags, or 1-based for structured meshes) are kept for messages.
#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::fem {

class MeshError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct Mesh {
  std::string source;           // file name or "structured 8x16", for messages
  std::vector<double> x;        // 2 per node, reference coordinates
  std::vector<long> nodeIds;    // source id of each node
  std::vector<int> conn;        // 8 per element
  std::vector<long> elementIds; // source id of each element
  // Boundary edges (corner, corner, mid) by group name, orientation as in the source.
  std::map<std::string, std::vector<std::array<int, 3>>> boundaries;
  // Element indices (ascending) by region: the physical surfaces of a gmsh mesh (an element
  // may be in several); none for a structured mesh. A problem may give each its material.
  std::map<std::string, std::vector<int>> regions;

  int numNodes() const { return static_cast<int>(x.size() / 2); }
  int numElements() const { return static_cast<int>(conn.size() / 8); }
  int numGaussPoints() const { return 4 * numElements(); }
  std::string elementName(int e) const; // "element 17 (of <source>)"
};

// A boundary edge seen from the element it bounds, counter-clockwise (domain on the left).
struct OrientedEdge {
  int element = -1;
  int localEdge = -1;
  std::array<int, 3> nodes{}; // corner, corner, mid in element-ccw order
};

// nx x ny Q8 elements on [0,W]x[0,H], groups "bottom", "right", "top", "left".
// Element (i, j) (column i, row j) has index j*nx + i and id index+1.
Mesh structuredRectangle(int nx, int ny, double W, double H);

// A two-component nodal field (2 values per node: the coordinates, a displacement) at the
// Gauss points, 2 values per point in the solver's order (element by element, Gauss2x2).
std::vector<double> atGaussPoints(const Mesh& mesh, const std::vector<double>& nodal);

// Throws MeshError naming the element if one is inverted (clockwise nodes), degenerate
// (vanishing Jacobian somewhere in it) or references a node twice; and if a node is used
// by no element.
void validateMesh(const Mesh& mesh);

// Throws MeshError naming every missing group (and the groups present) if one is absent.
void requireGroups(const Mesh& mesh, const std::vector<std::string>& names);

// Edges of the group, oriented from the elements; throws MeshError naming the group if an
// edge is not on the outer boundary of the mesh.
std::vector<OrientedEdge> orientedEdges(const Mesh& mesh, const std::string& group);

// Sorted, unique node indices of a group.
std::vector<int> groupNodes(const Mesh& mesh, const std::string& group);

// Rebuilds nodes so that only nodes used by elements remain (renumbering conn and groups);
// throws MeshError naming the group if a boundary edge uses a dropped node.
void dropUnusedNodes(Mesh& mesh);

} // namespace femxdem::fem
