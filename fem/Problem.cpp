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

// Throws when the imposed DOFs leave a rigid-body mode of the plane free: the Gram matrix of
// the three modes (x and y translation, rotation about the centroid) restricted to the
// imposed DOFs must be regular.
void checkRigidModes(const Mesh& mesh, const std::map<int, Imposed>& imposed,
                     const std::string& at) {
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
  for (const auto& entry : imposed) {
    const int d = entry.first;
    const int node = d / 2, c = d % 2;
    const double px = (mesh.x[2 * node] - cx) / L, py = (mesh.x[2 * node + 1] - cy) / L;
    const double m[3] = {c == 0 ? 1.0 : 0.0, c == 1 ? 1.0 : 0.0, c == 0 ? -py : px};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        G[a][b] += m[a] * m[b];
    (c == 0 ? x : y) = true;
  }
  const double det = G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) -
                     G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
                     G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0]);
  const double trace = G[0][0] + G[1][1] + G[2][2];
  // Scale-free: the modes are normalised by the mesh size, so a regular set of supports has
  // det of order 1 (one support per node along a side: of order the nodes); 1e-10 of trace^3
  // is far below any support set that holds the body and far above round-off.
  if (x && y && det > 1e-10 * trace * trace * trace) return;
  const std::string mode = !x   ? "the translation in x (no group imposes ux)"
                           : !y ? "the translation in y (no group imposes uy)"
                                : "the rotation (the imposed DOFs all lie on one node, or "
                                  "only one component is held along one straight line)";
  throw std::invalid_argument(at + ": the imposed displacements leave " + mode +
                              " free: the stiffness is singular; impose ux or uy on more "
                              "groups (e.g. rollers on two sides)");
}

} // namespace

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
      const bool anyImposed =
          g.dof[0] != GroupCondition::Dof::Free || g.dof[1] != GroupCondition::Dof::Free;
      if (g.pressured && anyImposed)
        throw std::invalid_argument(
            gat + ": has a pressure and an imposed displacement; a DOF is either imposed or "
                  "loaded: split the boundary into two groups, or drop one of them");
      const bool anyTraction = g.tractioned[0] || g.tractioned[1];
      if (!g.pressured && !anyImposed && !anyTraction)
        throw std::invalid_argument(gat + ": sets nothing (give ux, uy, strain_x, strain_y, "
                                          "pressure, traction_x or traction_y, or leave the "
                                          "group out: it is free)");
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
    checkRigidModes(mesh, imposed, at);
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
