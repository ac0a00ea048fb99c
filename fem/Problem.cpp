#include "fem/Problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

namespace femxdem::fem {

namespace {

const char* componentName(int c) {
  return c == 0 ? "ux" : "uy";
}

std::string where(const ProblemStage& s, std::size_t k) {
  return "stage " + std::to_string(k + 1) + " ('" + s.name + "')";
}

// What a group imposes on one component, as compared between groups that share a node.
struct Imposed {
  GroupCondition::Dof dof;
  double value;
  std::string strainFrom;
  std::string group;
  bool operator==(const Imposed& o) const {
    return dof == o.dof && value == o.value && strainFrom == o.strainFrom;
  }
};

std::string describe(const Imposed& i, int c) {
  std::string s = componentName(c);
  char b[64];
  if (i.dof == GroupCondition::Dof::Strain) {
    std::snprintf(b, sizeof b, " by a strain of %g from '", i.value);
    return s + b + i.strainFrom + "'";
  }
  std::snprintf(b, sizeof b, " = %g", i.value);
  return s + b;
}

// A held component along a unit vector at a node (a rotated support).
struct Constraint {
  int node;
  double e[2];
};

// Throws when the imposed DOFs and the rotated supports leave a rigid-body mode of the
// plane free: the Gram matrix of the three modes (x and y translation, rotation about the
// centroid) restricted to the held components must be regular.

void checkRigidModes(const Mesh& mesh, const std::map<int, Imposed>& imposed,
                     const std::vector<Constraint>& rotated, const std::string& at) {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  const int n = mesh.numNodes();
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 2; ++c) {
      lo[c] = std::min(lo[c], mesh.x[2 * i + c]);
      hi[c] = std::max(hi[c], mesh.x[2 * i + c]);
    }
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  const double L = std::max(1e-300, std::hypot(hi[0] - lo[0], hi[1] - lo[1]));
  double G[3][3] = {};
  bool x = false, y = false;
  std::vector<Constraint> all = rotated;
  for (const auto& entry : imposed) {
    const int c = entry.first % 2;
    all.push_back({entry.first / 2, {c == 0 ? 1.0 : 0.0, c == 1 ? 1.0 : 0.0}});
  }
  for (const auto& k : all) {
    const int node = k.node;
    const double px = (mesh.x[2 * node] - cx) / L, py = (mesh.x[2 * node + 1] - cy) / L;
    // The constraint's value on each mode: e . (1, 0), e . (0, 1), e . (-py, px).
    const double m[3] = {k.e[0], k.e[1], -py * k.e[0] + px * k.e[1]};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        G[a][b] += m[a] * m[b];
    x = x || std::abs(k.e[0]) > 1e-12;
    y = y || std::abs(k.e[1]) > 1e-12;
  }
  const double det = G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) -
                     G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
                     G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0]);
  const double trace = G[0][0] + G[1][1] + G[2][2];
  // Scale-free: the modes are normalised by the mesh size, so a regular set of supports has
  // det of order 1 (one support per node along a side: of order the nodes); 1e-10 of trace^3
  // is far below any support set that holds the body and far above round-off.
  if (x && y && det > 1e-10 * trace * trace * trace) return;
  const std::string mode = !x   ? "the translation in x (no group imposes ux, nor un or ut "
                                  "across x)"
                           : !y ? "the translation in y (no group imposes uy, nor un or ut "
                                  "across y)"
                                : "the rotation (the imposed DOFs all lie on one node, or "
                                  "only one component is held along one straight line)";
  throw std::invalid_argument(at + ": the imposed displacements leave " + mode +
                              " free: the stiffness is singular; impose ux or uy on more "
                              "groups (e.g. rollers on two sides)");
}

// The x, y supports of a stage, as rotatedSupports needs them: DOF -> (group, increment).
// (checkProblem passes a strain's value there: it needs only which components are held.)
using XYSupports = std::map<int, std::pair<std::string, double>>;

// The rotated supports of a stage at every node where they apply. At a node another group
// holds in both x and y, that group's condition holds (a fixed corner). A corner where the
// normal component held by a rotated group meets one other held component (of x, y, or the
// normal of another rotated group) is fixed by the two: in the frame of n, u = v n + b t
// with b from e . u = w, b = (w - v e . n) / (e . t); the x, y DOF is then no longer the
// stage's own (solverStage drops it). Anything else at a shared node is refused.
std::vector<RotatedSupport> rotatedSupports(const Mesh& mesh, const ProblemStage& s,
                                            const XYSupports& xy, const std::string& at) {
  std::vector<RotatedSupport> out;
  std::map<int, std::pair<std::string, std::size_t>> seen; // node -> group, index in out
  auto fix = [&](RotatedSupport& r, const double e[2], double w, const std::string& other,
                 const std::string& group, const std::string& id) {
    const double en = e[0] * r.n[0] + e[1] * r.n[1], et = -e[0] * r.n[1] + e[1] * r.n[0];
    if (!(r.held[0] && !r.held[1]) || std::abs(et) < 1e-6)
      throw std::invalid_argument(at + ": node " + id + " is held by group '" + group +
                                  "' (un, ut) and by group '" + other +
                                  "' in a way that does not fix it; give the shared node one "
                                  "condition (hold both ux and uy there, or un alone on each "
                                  "side)");
    r.held[1] = true;
    r.increment[1] = (w - r.increment[0] * en) / et;
  };
  for (const auto& g : s.groups) {
    if (!(g.rotatedHeld[0] || g.rotatedHeld[1])) continue;
    const auto n = groupNormal(mesh, g.group);
    for (int node : groupNodes(mesh, g.group)) {
      const auto hx = xy.find(2 * node), hy = xy.find(2 * node + 1);
      const std::string id = std::to_string(mesh.nodeIds[static_cast<std::size_t>(node)]);
      if (hx != xy.end() && hy != xy.end()) continue; // a fixed corner: held in x and y
      RotatedSupport r;
      r.node = node;
      r.n[0] = n[0], r.n[1] = n[1];
      for (int c = 0; c < 2; ++c) {
        r.held[c] = g.rotatedHeld[static_cast<std::size_t>(c)];
        r.increment[c] = g.rotatedValue[static_cast<std::size_t>(c)];
      }
      const auto it = seen.find(node);
      if (it != seen.end()) {
        auto& o = out[it->second.second];
        const bool same = o.n[0] == r.n[0] && o.n[1] == r.n[1] && o.held[0] == r.held[0] &&
                          o.held[1] == r.held[1] && o.increment[0] == r.increment[0] &&
                          o.increment[1] == r.increment[1];
        if (!same && !(r.held[0] && !r.held[1]))
          throw std::invalid_argument(at + ": groups '" + it->second.first + "' and '" + g.group +
                                      "' hold node " + id +
                                      " in different frames; give the corner one condition "
                                      "(un alone on each side fixes it)");
        if (!same) fix(o, r.n, r.increment[0], g.group, it->second.first, id);
        continue;
      }
      if (hx != xy.end() || hy != xy.end()) { // one of x, y held by another group
        const auto h = hx != xy.end() ? hx : hy;
        const double e[2] = {hx != xy.end() ? 1.0 : 0.0, hx != xy.end() ? 0.0 : 1.0};
        fix(r, e, h->second.second, h->second.first, g.group, id);
      }
      seen[node] = {g.group, out.size()};
      out.push_back(r);
    }
  }
  return out;
}

std::vector<Constraint> rotatedConstraints(const Mesh& mesh, const ProblemStage& s,
                                           const std::map<int, Imposed>& imposed,
                                           const std::string& at) {
  XYSupports xy;
  for (const auto& [d, i] : imposed)
    xy.emplace(d, std::make_pair(i.group, i.value));
  std::vector<Constraint> c;
  for (const auto& r : rotatedSupports(mesh, s, xy, at)) {
    if (r.held[0]) c.push_back({r.node, {r.n[0], r.n[1]}});
    if (r.held[1]) c.push_back({r.node, {-r.n[1], r.n[0]}});
  }
  return c;
}

} // namespace

std::array<double, 2> groupNormal(const Mesh& mesh, const std::string& group) {
  const auto edges = orientedEdges(mesh, group);
  // Counter-clockwise, the domain on the left: the outward normal is the edge's direction
  // turned clockwise.
  auto normalOf = [&](const OrientedEdge& e, double& len) {
    const std::size_t a = 2 * static_cast<std::size_t>(e.nodes[0]);
    const std::size_t b = 2 * static_cast<std::size_t>(e.nodes[1]);
    const double dx = mesh.x[b] - mesh.x[a], dy = mesh.x[b + 1] - mesh.x[a + 1];
    len = std::hypot(dx, dy);
    return std::array<double, 2>{dy / len, -dx / len};
  };
  double len = 0.0;
  const std::array<double, 2> n = normalOf(edges.front(), len);
  const std::size_t o = 2 * static_cast<std::size_t>(edges.front().nodes[0]);
  for (const auto& e : edges) {
    const std::array<double, 2> here = normalOf(e, len);
    // Every node of the edge on the line of the first edge (to 1e-6 of the edge's length).
    for (int q = 0; q < 3; ++q) {
      const std::size_t c = 2 * static_cast<std::size_t>(e.nodes[static_cast<std::size_t>(q)]);
      const double off = (mesh.x[c] - mesh.x[o]) * n[0] + (mesh.x[c + 1] - mesh.x[o + 1]) * n[1];
      if (std::abs(off) > 1e-6 * len || here[0] * n[0] + here[1] * n[1] < 1.0 - 1e-9)
        throw std::invalid_argument("group '" + group +
                                    "' is not straight: un and ut need one normal; split it "
                                    "into straight groups");
    }
  }
  return n;
}

double meanCoordinate(const Mesh& mesh, const std::string& group, const std::vector<double>& u,
                      int component) {
  const auto nodes = groupNodes(mesh, group);
  double s = 0.0;
  for (int n : nodes)
    s += mesh.x[2 * n + component] + u[2 * n + component];
  return s / static_cast<double>(nodes.size());
}

std::array<double, 4> groupResponse(const Mesh& mesh, const std::string& group,
                                    const std::vector<double>& u, const std::vector<double>& fint) {
  const auto nodes = groupNodes(mesh, group);
  std::array<double, 4> r{0, 0, 0, 0};
  for (int n : nodes) {
    const auto k = 2 * static_cast<std::size_t>(n);
    r[0] += u[k], r[1] += u[k + 1], r[2] += fint[k], r[3] += fint[k + 1];
  }
  r[0] /= static_cast<double>(nodes.size()), r[1] /= static_cast<double>(nodes.size());
  return r;
}

double pressureAtStart(const Problem& p, std::size_t k, const std::string& group) {
  for (const auto& g : p.stages[k].groups)
    if (g.group == group && g.pressured && !std::isnan(g.pressureStart)) return g.pressureStart;
  if (k == 0) return 0.0;
  for (const auto& g : p.stages[k - 1].groups)
    if (g.group == group && g.pressured) return g.pressure;
  return 0.0;
}

double tractionAtStart(const Problem& p, std::size_t k, const std::string& group, int c) {
  if (k == 0) return 0.0;
  for (const auto& g : p.stages[k - 1].groups)
    if (g.group == group && g.tractioned[static_cast<std::size_t>(c)])
      return g.traction[static_cast<std::size_t>(c)];
  return 0.0;
}

namespace {

std::string number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

double surfaceOf(const Mesh& mesh, const InitialState& s) {
  if (!std::isnan(s.surface)) return s.surface;
  double top = -std::numeric_limits<double>::infinity();
  for (int n = 0; n < mesh.numNodes(); ++n)
    top = std::max(top, mesh.x[2 * static_cast<std::size_t>(n) + 1]);
  return top;
}

void checkInitialState(const Mesh& mesh, const InitialState& s) {
  if (!(std::isfinite(s.unitWeight) && s.unitWeight >= 0))
    throw std::invalid_argument("[initial] unit_weight = " + number(s.unitWeight) +
                                ": the weight of a unit volume, >= 0 (gravity acts along -y)");
  if (!s.geostatic) return;
  if (!(std::isfinite(s.k0) && s.k0 > 0))
    throw std::invalid_argument("[initial] k0 = " + number(s.k0) +
                                ": the ratio sigma_h / sigma_v of the geostatic stress, > 0 "
                                "(1 - sin(phi) for a normally consolidated soil)");
  if (!(std::isfinite(s.surcharge) && s.surcharge >= 0))
    throw std::invalid_argument("[initial] surcharge = " + number(s.surcharge) +
                                ": the vertical stress at the surface, compression positive, >= 0");
  if (!(std::isnan(s.surface) || std::isfinite(s.surface)))
    throw std::invalid_argument("[initial] surface must be a finite height");
  const auto sigma = geostaticStress(mesh, s);
  const auto xg = atGaussPoints(mesh, mesh.x);
  for (std::size_t g = 0; g < sigma.size() / 4; ++g)
    if (!(-sigma[4 * g + 3] > 0))
      throw std::invalid_argument(
          "[initial]: the geostatic sigma_v is " + number(-sigma[4 * g + 3]) + " at Gauss point " +
          std::to_string(g) + " of " + mesh.elementName(static_cast<int>(g / 4)) +
          " (y = " + number(xg[2 * g + 1]) +
          "), not a compression: give a surcharge > 0, or a surface at or above the mesh's "
          "top (y = " +
          number(surfaceOf(mesh, InitialState{})) + ")");
}

} // namespace

std::vector<double> geostaticStress(const Mesh& mesh, const InitialState& s) {
  const double top = surfaceOf(mesh, s);
  const auto xg = atGaussPoints(mesh, mesh.x);
  std::vector<double> sigma(2 * xg.size(), 0.0);
  for (std::size_t g = 0; g < xg.size() / 2; ++g) {
    const double sv = s.surcharge + s.unitWeight * (top - xg[2 * g + 1]);
    sigma[4 * g] = -s.k0 * sv; // tension positive
    sigma[4 * g + 3] = -sv;
  }
  return sigma;
}

void checkProblem(const Mesh& mesh, const Problem& p) {
  checkInitialState(mesh, p.initial);
  if (p.stages.empty())
    throw std::invalid_argument("the problem has no stage: give at least one [[stage]]");
  std::set<std::string> names;
  for (std::size_t k = 0; k < p.stages.size(); ++k) {
    const ProblemStage& s = p.stages[k];
    const std::string at = where(s, k);
    if (s.name.empty())
      throw std::invalid_argument("stage " + std::to_string(k + 1) + " has no name");
    if (!names.insert(s.name).second)
      throw std::invalid_argument(at + ": another stage has this name; give each its own");
    if (s.steps < 1)
      throw std::invalid_argument(at + ": steps = " + std::to_string(s.steps) +
                                  " must be at least 1");
    std::vector<std::string> used;
    for (const auto& g : s.groups) {
      used.push_back(g.group);
      if (!g.strainFrom.empty()) used.push_back(g.strainFrom);
    }
    try {
      requireGroups(mesh, used);
    } catch (const MeshError& e) {
      throw MeshError(at + ": " + e.what());
    }
    std::set<std::string> seen;
    std::map<int, Imposed> imposed; // DOF -> what imposes it
    for (const auto& g : s.groups) {
      const std::string gat = at + ", group '" + g.group + "'";
      if (!seen.insert(g.group).second)
        throw std::invalid_argument(gat + ": named twice in the stage; give its conditions once");
      const bool anyRotated = g.rotatedHeld[0] || g.rotatedHeld[1];
      const bool anyImposed = g.dof[0] != GroupCondition::Dof::Free ||
                              g.dof[1] != GroupCondition::Dof::Free || anyRotated;
      if (anyRotated) {
        if (g.dof[0] != GroupCondition::Dof::Free || g.dof[1] != GroupCondition::Dof::Free)
          throw std::invalid_argument(gat + ": un, ut and ux, uy together; a group is held in "
                                            "its own frame or in x, y: give one of them");
        if (g.tractioned[0] || g.tractioned[1])
          throw std::invalid_argument(gat + ": un or ut with a traction; a DOF is either "
                                            "imposed or loaded: drop one of them");
        for (int c = 0; c < 2; ++c)
          if (g.rotatedHeld[static_cast<std::size_t>(c)] &&
              !std::isfinite(g.rotatedValue[static_cast<std::size_t>(c)]))
            throw std::invalid_argument(gat + ": " + (c ? "ut" : "un") + " must be finite");
        try {
          groupNormal(mesh, g.group);
        } catch (const std::exception& e) {
          throw std::invalid_argument(at + ": " + e.what());
        }
      }
      if (g.pressured && anyImposed)
        throw std::invalid_argument(
            gat + ": has a pressure and an imposed displacement; a DOF is either imposed or "
                  "loaded: split the boundary into two groups, or drop one of them");
      const bool anyTraction = g.tractioned[0] || g.tractioned[1];
      if (!g.pressured && !anyImposed && !anyTraction)
        throw std::invalid_argument(gat + ": sets nothing (give ux, uy, un, ut, strain_x, "
                                          "strain_y, pressure, traction_x or traction_y, or "
                                          "leave the group out: it is free)");
      for (int c = 0; c < 2; ++c) {
        const auto ck = static_cast<std::size_t>(c);
        if (!g.tractioned[ck]) continue;
        if (g.dof[ck] != GroupCondition::Dof::Free)
          throw std::invalid_argument(gat + ": holds " + componentName(c) + " and has a traction_" +
                                      (c ? "y" : "x") +
                                      "; a DOF is either imposed or loaded: drop one of them");
        if (!std::isfinite(g.traction[ck]))
          throw std::invalid_argument(gat + ": the traction must be a finite number");
      }
      if (anyTraction) orientedEdges(mesh, g.group);
      if (g.pressured) {
        if (!std::isfinite(g.pressure) ||
            (!std::isnan(g.pressureStart) && !std::isfinite(g.pressureStart)))
          throw std::invalid_argument(gat + ": the pressure must be a finite number");
        orientedEdges(mesh, g.group); // the group lies on the outer boundary
      }
      bool byStrain = false;
      for (int c = 0; c < 2; ++c) {
        if (g.dof[c] == GroupCondition::Dof::Free) continue;
        if (!std::isfinite(g.value[c]))
          throw std::invalid_argument(gat + ": " + componentName(c) + " must be finite");
        if (g.dof[c] == GroupCondition::Dof::Strain) {
          byStrain = true;
          if (!(std::abs(g.value[c]) < 1.0))
            throw std::invalid_argument(gat + ": the nominal strain " + std::to_string(g.value[c]) +
                                        " must lie in (-1, 1)");
        }
        const Imposed here{g.dof[c], g.value[c],
                           g.dof[c] == GroupCondition::Dof::Strain ? g.strainFrom : "", g.group};
        for (int node : groupNodes(mesh, g.group)) {
          const auto [it, fresh] = imposed.emplace(2 * node + c, here);
          if (!fresh && !(it->second == here))
            throw std::invalid_argument(
                at + ": groups '" + it->second.group + "' and '" + g.group +
                "' impose different displacements on node " +
                std::to_string(mesh.nodeIds[static_cast<std::size_t>(node)]) + " (" +
                describe(it->second, c) + " against " + describe(here, c) +
                "); give the shared node one condition (the same in both groups, or one "
                "group free in that component)");
        }
      }
      if (byStrain && g.strainFrom.empty())
        throw std::invalid_argument(gat + ": a strain needs strain_from, the group its length "
                                          "is measured from");
      if (byStrain && g.strainFrom == g.group)
        throw std::invalid_argument(gat + ": strain_from names the group itself; name the "
                                          "opposite boundary");
      if (!byStrain && !g.strainFrom.empty())
        throw std::invalid_argument(gat + ": strain_from without strain_x or strain_y");
    }
    checkRigidModes(mesh, imposed, rotatedConstraints(mesh, s, imposed, at), at);
  }
}

Stage solverStage(const Mesh& mesh, const Problem& p, std::size_t k,
                  const std::vector<double>& uStart) {
  const ProblemStage& s = p.stages[k];
  Stage st;
  st.name = s.name;
  st.steps = s.steps;
  for (const auto& g : s.groups) {
    for (int c = 0; c < 2; ++c) {
      if (g.dof[c] == GroupCondition::Dof::Free) continue;
      double increment = g.value[c];
      if (g.dof[c] == GroupCondition::Dof::Strain)
        increment = g.value[c] * (meanCoordinate(mesh, g.group, uStart, c) -
                                  meanCoordinate(mesh, g.strainFrom, uStart, c));
      for (int node : groupNodes(mesh, g.group)) {
        st.dofs.push_back(2 * node + c);
        st.increments.push_back(increment);
      }
    }
    if (g.pressured) st.pressures.push_back({g.group, pressureAtStart(p, k, g.group), g.pressure});
    if (g.tractioned[0] || g.tractioned[1]) {
      TractionLoad t;
      t.group = g.group;
      for (int c = 0; c < 2; ++c) {
        // A component the stage does not give has no traction in it (as a pressure a stage
        // does not repeat is gone).
        const bool given = g.tractioned[static_cast<std::size_t>(c)];
        t.start[c] = given ? tractionAtStart(p, k, g.group, c) : 0.0;
        t.end[c] = given ? g.traction[static_cast<std::size_t>(c)] : 0.0;
      }
      st.tractions.push_back(t);
    }
  }
  if (std::any_of(s.groups.begin(), s.groups.end(),
                  [](const GroupCondition& g) { return g.rotatedHeld[0] || g.rotatedHeld[1]; })) {
    XYSupports xy;
    for (std::size_t i = 0; i < st.dofs.size(); ++i)
      xy.emplace(st.dofs[i], std::make_pair(std::string(), st.increments[i]));
    st.rotated = rotatedSupports(mesh, s, xy, where(s, k));
    // A corner fixed by a rotated support and an x or y one is the rotated support's alone.
    std::set<int> taken;
    for (const auto& r : st.rotated)
      taken.insert(r.node);
    std::vector<int> dofs;
    std::vector<double> increments;
    for (std::size_t i = 0; i < st.dofs.size(); ++i)
      if (!taken.count(st.dofs[i] / 2))
        dofs.push_back(st.dofs[i]), increments.push_back(st.increments[i]);
    st.dofs = std::move(dofs), st.increments = std::move(increments);
  }
  // Gravity in every stage; ramped in over the first unless a geostatic stress carries it.
  const double g = -p.initial.unitWeight;
  st.bodyForce.start[1] = k == 0 && !p.initial.geostatic ? 0.0 : g;
  st.bodyForce.end[1] = g;
  return st;
}

void runProblem(Solver& solver, const Problem& p,
                const std::function<void(const Solver&, std::size_t)>& onStageStart,
                const std::function<void(const StepReport&)>& onStep, const SolverState* resume) {
  checkProblem(solver.mesh(), p);
  const std::size_t first = resume ? static_cast<std::size_t>(resume->stage) : 0;
  if (first >= p.stages.size())
    throw SolverError("the state to go on from is in stage " + std::to_string(first + 1) +
                      ", the problem has " + std::to_string(p.stages.size()));
  for (std::size_t k = first; k < p.stages.size(); ++k) {
    const bool goingOn = resume && k == first;
    if (!goingOn && onStageStart) onStageStart(solver, k);
    // The stage's imposed increments from the state it started in (a resume's: the one the
    // checkpoint records), so that a resumed stage imposes what the uninterrupted one did.
    const Stage st =
        solverStage(solver.mesh(), p, k, goingOn ? resume->stageStart : solver.displacement());
    solver.runStage(st, onStep);
  }
}

} // namespace femxdem::fem
