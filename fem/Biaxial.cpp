#include "fem/Biaxial.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace femxdem::fem {

void checkBiaxial(const Mesh& mesh, const BiaxialOptions& o) {
  if (!(o.sigma0 > 0.0) || !std::isfinite(o.sigma0))
    throw std::invalid_argument("sigma0 = " + std::to_string(o.sigma0) +
                                " must be a positive lateral pressure");
  if (!(std::abs(o.strain) > 0.0 && std::abs(o.strain) < 1.0))
    throw std::invalid_argument("strain = " + std::to_string(o.strain) +
                                " must lie in (-1, 0) or (0, 1) (axial strain, compression "
                                "positive: a negative strain is an extension test)");
  if (o.steps < 1 || o.isotropicSteps < 1) throw std::invalid_argument("steps must be >= 1");
  requireGroups(mesh, {"bottom", "right", "top", "left"});
  const auto b = groupNodes(mesh, "bottom"), l = groupNodes(mesh, "left");
  std::vector<int> corner;
  std::set_intersection(b.begin(), b.end(), l.begin(), l.end(), std::back_inserter(corner));
  if (corner.size() != 1)
    throw MeshError(mesh.source + ": groups 'bottom' and 'left' share " +
                    std::to_string(corner.size()) +
                    " nodes; they must meet in exactly one (bottom-left) corner node");
  for (const auto& g : {"bottom", "right", "top", "left"})
    orientedEdges(mesh, g);
}

namespace {
struct Measures {
  double topY = 0.0, width = 0.0, area = 0.0, platenForce = 0.0;
};
Measures measure(const Solver& s, const std::vector<int>& top) {
  const Mesh& m = s.mesh();
  const auto& u = s.displacement();
  Measures r;
  double xmin = 1e300, xmax = -1e300;
  for (int n : top) {
    r.topY += m.x[2 * n + 1] + u[2 * n + 1];
    xmin = std::min(xmin, m.x[2 * n] + u[2 * n]);
    xmax = std::max(xmax, m.x[2 * n] + u[2 * n]);
    r.platenForce += s.internalForce()[2 * n + 1];
  }
  r.topY /= static_cast<double>(top.size());
  r.width = xmax - xmin;
  const auto& F = s.gaussF();
  for (std::size_t p = 0; p < s.gaussWeights().size(); ++p)
    r.area += s.gaussWeights()[p] * (F[4 * p] * F[4 * p + 3] - F[4 * p + 1] * F[4 * p + 2]);
  return r;
}
} // namespace

Problem biaxialProblem(const BiaxialOptions& o) {
  auto held = [](const char* group, int component) {
    GroupCondition g;
    g.group = group;
    g.dof[static_cast<std::size_t>(component)] = GroupCondition::Dof::Displacement;
    return g;
  };
  auto pressed = [](const char* group, double p) {
    GroupCondition g;
    g.group = group;
    g.pressured = true;
    g.pressure = p;
    return g;
  };
  GroupCondition platen;
  platen.group = "top";
  platen.dof[1] = GroupCondition::Dof::Strain;
  platen.value[1] = -o.strain; // eps1 is compression positive, the nominal strain is not
  platen.strainFrom = "bottom";
  Problem p;
  p.stages.push_back(
      {"isotropic",
       o.isotropicSteps,
       {held("bottom", 1), held("left", 0), pressed("right", o.sigma0), pressed("top", o.sigma0)}});
  p.stages.push_back(
      {"axial", o.steps, {held("bottom", 1), held("left", 0), pressed("right", o.sigma0), platen}});
  return p;
}

std::vector<BiaxialPoint> runBiaxial(const Mesh& mesh, BatchedMaterial& material,
                                     const BiaxialOptions& o, const BiaxialObserver& onPoint,
                                     const BiaxialResume* resume,
                                     const std::function<void(const BiaxialState&)>& onState) {
  checkBiaxial(mesh, o);
  Solver solver(mesh, material, o.solver);
  if (resume) {
    solver.setState(resume->state.solver);
    if (resume->restoreMaterial) resume->restoreMaterial();
  }
  const auto top = groupNodes(mesh, "top");

  std::vector<BiaxialPoint> points;
  double H = 0.0, topStart = 0.0, areaStart = 0.0;
  auto record = [&](const StepReport* r, int stage, double lam) {
    const Measures ms = measure(solver, top);
    BiaxialPoint p;
    p.stage = stage;
    p.step = r ? r->step : 0;
    p.time = stage + lam;
    p.sigma1 = -ms.platenForce / ms.width;
    p.sigma2 = o.sigma0;
    if (stage == 0 && lam < 1.0) p.sigma2 = lam * o.sigma0; // ramped in the first stage
    p.qOverSigma0 = (p.sigma1 - p.sigma2) / o.sigma0;
    if (stage == 1) {
      p.eps1 = -(ms.topY - topStart) / H;
      p.epsV = -(ms.area - areaStart) / areaStart;
    }
    p.iterations = r ? static_cast<int>(r->residuals.size()) - 1 : 0;
    p.cuts = r ? r->cuts : 0;
    points.push_back(p);
    if (onPoint) onPoint(solver, r, p);
    if (r && onState) {
      BiaxialState st;
      st.solver = solver.state();
      st.height = H, st.topStart = topStart, st.areaStart = areaStart;
      st.points = points;
      onState(st);
    }
  };
  if (resume) {
    points = resume->state.points;
    H = resume->state.height, topStart = resume->state.topStart;
    areaStart = resume->state.areaStart;
  } else {
    record(nullptr, 0, 0.0);
  }
  // The axial stage's reference: the height, top and area after the isotropic stage (the
  // platen's nominal strain of biaxialProblem is measured from the same two means).
  auto onStageStart = [&](const Solver&, std::size_t stage) {
    if (stage != 1) return;
    const Measures start = measure(solver, top);
    topStart = start.topY;
    areaStart = start.area;
    H = topStart - meanCoordinate(mesh, "bottom", solver.displacement(), 1);
  };
  runProblem(
      solver, biaxialProblem(o), onStageStart,
      [&](const StepReport& r) { record(&r, r.stageIndex, r.loadFactor); },
      resume ? &resume->state.solver : nullptr);
  return points;
}

} // namespace femxdem::fem
