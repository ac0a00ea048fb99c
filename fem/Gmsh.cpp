#include "fem/Gmsh.hpp"

#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

namespace femxdem::fem {

namespace {

const char* kRemesh = "mesh with 'gmsh -2 -order 2' and Mesh.RecombineAll=1, "
                      "Mesh.SecondOrderIncomplete=1 to get 8-node quadrangles";

std::string typeName(int t) {
  switch (t) {
  case 1:
    return "2-node line";
  case 2:
    return "3-node triangle";
  case 3:
    return "4-node quadrangle";
  case 8:
    return "3-node line";
  case 9:
    return "6-node triangle";
  case 10:
    return "9-node quadrangle";
  case 16:
    return "8-node quadrangle";
  case 15:
    return "point";
  default:
    return "gmsh type " + std::to_string(t);
  }
}
int numNodesOf(int t) {
  switch (t) {
  case 1:
    return 2;
  case 2:
    return 3;
  case 3:
    return 4;
  case 8:
    return 3;
  case 9:
    return 6;
  case 10:
    return 9;
  case 16:
    return 8;
  case 15:
    return 1;
  case 4:
    return 4;
  case 5:
    return 8;
  case 11:
    return 10;
  case 21:
    return 10;
  default:
    return -1;
  }
}
int dimOf(int t) {
  switch (t) {
  case 15:
    return 0;
  case 1:
  case 8:
    return 1;
  case 2:
  case 3:
  case 9:
  case 10:
  case 16:
  case 21:
    return 2;
  default:
    return 3;
  }
}

struct Reader {
  std::string path;
  std::ifstream in;
  [[noreturn]] void fail(const std::string& what) const {
    throw MeshError("gmsh file " + path + ": " + what);
  }
  template <class T> T get(const char* what) {
    T v;
    if (!(in >> v)) fail(std::string("could not read ") + what);
    return v;
  }
  void expect(const std::string& tag) {
    std::string s;
    if (!(in >> s) || s != tag) fail("expected " + tag + ", found '" + s + "'");
  }
  void skipSection(const std::string& name) {
    std::string s;
    while (in >> s)
      if (s == "$End" + name) return;
    fail("section $" + name + " is not closed");
  }
};

struct RawElement {
  long id;
  int type;
  int physical; // -1 when none
  std::vector<long> nodes;
  std::vector<int> surfaces; // 4.1: the physical surfaces of its entity (all of them)
};

} // namespace

Mesh readGmsh(const std::string& path) {
  Reader r{path, std::ifstream(path)};
  if (!r.in) throw MeshError("cannot open gmsh file '" + path + "'; check the path");
  Mesh m;
  m.source = path;
  std::string version;
  std::map<std::pair<int, int>, std::string> physNames;       // (dim, tag) -> name
  std::map<std::pair<int, int>, std::vector<int>> entityPhys; // 4.1: (dim, entity) -> tags
  std::unordered_map<long, int> nodeIndex;
  std::vector<RawElement> elems;
  std::string s;
  while (r.in >> s) {
    if (s == "$MeshFormat") {
      version = r.get<std::string>("version");
      const int fileType = r.get<int>("file type");
      r.get<int>("data size");
      if (fileType != 0) r.fail("binary .msh is not supported; save as ASCII (-format msh41)");
      if (version != "2.2" && version.rfind("4.1", 0) != 0)
        r.fail("version " + version + " is not supported; save as 2.2 or 4.1 ASCII");
      r.expect("$EndMeshFormat");
    } else if (s == "$PhysicalNames") {
      const int n = r.get<int>("number of physical names");
      for (int i = 0; i < n; ++i) {
        const int dim = r.get<int>("physical dimension");
        const int tag = r.get<int>("physical tag");
        std::string name;
        std::getline(r.in, name);
        const auto a = name.find('"'), b = name.rfind('"');
        if (a == std::string::npos || b == a) r.fail("physical name without quotes");
        physNames[{dim, tag}] = name.substr(a + 1, b - a - 1);
      }
      r.expect("$EndPhysicalNames");
    } else if (s == "$Entities") {
      const long np = r.get<long>("points"), nc = r.get<long>("curves");
      const long ns = r.get<long>("surfaces"), nv = r.get<long>("volumes");
      const long counts[4] = {np, nc, ns, nv};
      for (int dim = 0; dim < 4; ++dim)
        for (long i = 0; i < counts[dim]; ++i) {
          const int tag = r.get<int>("entity tag");
          for (int k = 0; k < (dim == 0 ? 3 : 6); ++k)
            r.get<double>("bounding box");
          const long nphys = r.get<long>("physical tag count");
          auto& v = entityPhys[{dim, tag}];
          for (long k = 0; k < nphys; ++k)
            v.push_back(r.get<int>("physical tag"));
          if (dim > 0) {
            const long nb = r.get<long>("bounding entity count");
            for (long k = 0; k < nb; ++k)
              r.get<long>("bounding entity");
          }
        }
      r.expect("$EndEntities");
    } else if (s == "$Nodes") {
      if (version.empty()) r.fail("$Nodes before $MeshFormat");
      if (version == "2.2") {
        const long n = r.get<long>("node count");
        for (long i = 0; i < n; ++i) {
          const long id = r.get<long>("node id");
          const double x = r.get<double>("x"), y = r.get<double>("y");
          r.get<double>("z");
          nodeIndex[id] = static_cast<int>(m.nodeIds.size());
          m.nodeIds.push_back(id), m.x.push_back(x), m.x.push_back(y);
        }
      } else {
        const long blocks = r.get<long>("node block count");
        r.get<long>("node count"), r.get<long>("min node tag"), r.get<long>("max node tag");
        for (long b = 0; b < blocks; ++b) {
          r.get<int>("entity dim"), r.get<int>("entity tag");
          const int parametric = r.get<int>("parametric flag");
          const long n = r.get<long>("nodes in block");
          std::vector<long> tags(static_cast<std::size_t>(n));
          for (auto& t : tags)
            t = r.get<long>("node tag");
          for (long t : tags) {
            const double x = r.get<double>("x"), y = r.get<double>("y");
            r.get<double>("z");
            if (parametric)
              r.fail("parametric node coordinates are not supported; save with "
                     "Mesh.SaveParametric=0");
            nodeIndex[t] = static_cast<int>(m.nodeIds.size());
            m.nodeIds.push_back(t), m.x.push_back(x), m.x.push_back(y);
          }
        }
      }
      r.expect("$EndNodes");
    } else if (s == "$Elements") {
      if (version.empty()) r.fail("$Elements before $MeshFormat");
      if (version == "2.2") {
        const long n = r.get<long>("element count");
        for (long i = 0; i < n; ++i) {
          RawElement e;
          e.id = r.get<long>("element id");
          e.type = r.get<int>("element type");
          const int ntags = r.get<int>("tag count");
          e.physical = -1;
          for (int k = 0; k < ntags; ++k) {
            const int t = r.get<int>("tag");
            if (k == 0) e.physical = t;
          }
          const int nn = numNodesOf(e.type);
          if (nn < 0)
            r.fail("element " + std::to_string(e.id) + " has unknown " + typeName(e.type));
          for (int k = 0; k < nn; ++k)
            e.nodes.push_back(r.get<long>("element node"));
          elems.push_back(std::move(e));
        }
      } else {
        const long blocks = r.get<long>("element block count");
        r.get<long>("element count"), r.get<long>("min tag"), r.get<long>("max tag");
        for (long b = 0; b < blocks; ++b) {
          const int dim = r.get<int>("entity dim"), tag = r.get<int>("entity tag");
          const int type = r.get<int>("element type");
          const long n = r.get<long>("elements in block");
          const int nn = numNodesOf(type);
          if (nn < 0)
            r.fail("element block of entity " + std::to_string(tag) + " has unknown " +
                   typeName(type));
          const auto& phys = entityPhys[{dim, tag}];
          if (phys.size() > 1 && dim == 1)
            r.fail("curve " + std::to_string(tag) + " is in several physical groups; keep one");
          for (long i = 0; i < n; ++i) {
            RawElement e;
            e.id = r.get<long>("element tag");
            e.type = type;
            e.physical = phys.empty() ? -1 : phys.front();
            if (dim == 2) e.surfaces = phys;
            for (int k = 0; k < nn; ++k)
              e.nodes.push_back(r.get<long>("element node"));
            elems.push_back(std::move(e));
          }
        }
      }
      r.expect("$EndElements");
    } else if (!s.empty() && s[0] == '$' && s.rfind("$End", 0) != 0) {
      r.skipSection(s.substr(1));
    } else {
      r.fail("unexpected '" + s + "'");
    }
  }
  if (version.empty()) r.fail("no $MeshFormat section; is this a gmsh .msh file?");
  auto node = [&](long id, long elem) {
    auto it = nodeIndex.find(id);
    if (it == nodeIndex.end())
      r.fail("element " + std::to_string(elem) + " references node " + std::to_string(id) +
             " which is not in $Nodes");
    return it->second;
  };
  for (const auto& e : elems) {
    const int dim = dimOf(e.type);
    if (dim == 2 && e.type != 16)
      r.fail("element " + std::to_string(e.id) + " is a " + typeName(e.type) +
             ", unsupported: femxdem needs 8-node quadrangles; " + kRemesh);
    if (dim == 3) r.fail("element " + std::to_string(e.id) + " is 3D; femxdem is plane strain");
    if (e.type == 16) {
      const int index = static_cast<int>(m.elementIds.size());
      for (long id : e.nodes)
        m.conn.push_back(node(id, e.id));
      m.elementIds.push_back(e.id);
      std::vector<int> tags = e.surfaces;
      if (version == "2.2" && e.physical >= 0) tags = {e.physical};
      for (int tag : tags) {
        auto nm = physNames.find({2, tag});
        m.regions[nm != physNames.end() ? nm->second : std::to_string(tag)].push_back(index);
      }
    } else if (dim == 1 && e.physical >= 0) {
      if (e.type != 8)
        r.fail("boundary element " + std::to_string(e.id) + " is a " + typeName(e.type) +
               "; boundaries of Q8 meshes must be 3-node lines (" + kRemesh + ")");
      auto nm = physNames.find({1, e.physical});
      const std::string name = nm != physNames.end() ? nm->second : std::to_string(e.physical);
      m.boundaries[name].push_back(
          {node(e.nodes[0], e.id), node(e.nodes[1], e.id), node(e.nodes[2], e.id)});
    }
  }
  dropUnusedNodes(m);
  validateMesh(m);
  return m;
}

} // namespace femxdem::fem
