// Boundary-value problems from stages of group conditions (fem/Problem.hpp): what is
// refused before any step, and a problem with a closed form.
#include "Helpers.hpp"

#include "fem/AnalyticMaterials.hpp"
#include "fem/CompositeMaterial.hpp"
#include "fem/InitialStress.hpp"
#include "fem/Problem.hpp"
#include "fem/Solver.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace femxdem::fem;
using femxdem::fem::test::has;
using femxdem::fem::test::messageOf;

namespace {

GroupCondition held(const std::string& group, int component, double value = 0.0) {
  GroupCondition g;
  g.group = group;
  g.dof[static_cast<std::size_t>(component)] = GroupCondition::Dof::Displacement;
  g.value[static_cast<std::size_t>(component)] = value;
  return g;
}

GroupCondition pressed(const std::string& group, double p) {
  GroupCondition g;
  g.group = group;
  g.pressured = true;
  g.pressure = p;
  return g;
}

std::string refusal(const Mesh& m, const Problem& p) {
  return messageOf<std::exception>([&] { checkProblem(m, p); });
}

} // namespace

TEST_CASE("a problem whose supports leave a rigid-body mode free is refused") {
  const Mesh m = structuredRectangle(2, 2, 1.0, 1.0);
  Problem p;
  p.stages.push_back({"load", 2, {held("bottom", 1), pressed("top", 1.0)}});
  CHECK(has(refusal(m, p), "the translation in x"));
  p.stages[0].groups = {held("left", 0), pressed("top", 1.0)};
  CHECK(has(refusal(m, p), "the translation in y"));
  p.stages[0].groups = {held("left", 0), held("left", 1)};
  CHECK(has(refusal(m, p), "named twice"));
  // ux and uy along the left side (a clamped side) hold all three modes.
  GroupCondition both = held("left", 0);
  both.dof[1] = GroupCondition::Dof::Displacement;
  p.stages[0].groups = {both, pressed("right", 1.0)};
  CHECK(refusal(m, p) == "(no exception)");
  // ux along the bottom, uy along the left: each moves like a translation under the
  // rotation about any point, which stays free.
  p.stages[0].groups = {held("bottom", 0), held("left", 1)};
  CHECK(has(refusal(m, p), "the rotation"));
  p.stages[0].groups = {held("bottom", 1), held("left", 0)}; // the biaxial test's rollers
  CHECK(refusal(m, p) == "(no exception)");
}

TEST_CASE("a problem refuses conflicting, unknown and empty conditions, naming them") {
  const Mesh m = structuredRectangle(2, 4, 1.0, 2.0);
  Problem p;
  p.stages.push_back({"load", 2, {held("bottom", 1), held("left", 0), pressed("top", 1.0)}});
  REQUIRE(refusal(m, p) == "(no exception)");

  Problem q = p;
  q.stages[0].groups.push_back(held("footing", 1));
  const std::string missing = refusal(m, q);
  CHECK(has(missing, "stage 1 ('load')"));
  CHECK(has(missing, "footing"));

  q = p; // bottom and left share the corner node: different values on one DOF
  q.stages[0].groups[1] = held("left", 1, -0.1);
  q.stages[0].groups.push_back(held("right", 0));
  const std::string shared = refusal(m, q);
  CHECK(has(shared, "groups 'bottom' and 'left' impose different displacements on node"));

  q = p;
  GroupCondition both = pressed("top", 1.0);
  both.dof[1] = GroupCondition::Dof::Displacement;
  q.stages[0].groups[2] = both;
  CHECK(has(refusal(m, q), "either imposed or loaded"));

  q = p;
  q.stages[0].groups.push_back(GroupCondition{});
  q.stages[0].groups.back().group = "right";
  CHECK(has(refusal(m, q), "sets nothing"));

  q = p;
  q.stages.push_back(p.stages[0]);
  CHECK(has(refusal(m, q), "another stage has this name"));

  q = p;
  q.stages[0].steps = 0;
  CHECK(has(refusal(m, q), "steps = 0"));

  q = p;
  GroupCondition platen;
  platen.group = "top";
  platen.dof[1] = GroupCondition::Dof::Strain;
  platen.value[1] = -0.01;
  q.stages[0].groups[2] = platen;
  CHECK(has(refusal(m, q), "strain_from"));
  q.stages[0].groups[2].strainFrom = "top";
  CHECK(has(refusal(m, q), "names the group itself"));
  q.stages[0].groups[2].strainFrom = "bottom";
  CHECK(refusal(m, q) == "(no exception)");
  q.stages[0].groups[2].value[1] = -1.5;
  CHECK(has(refusal(m, q), "(-1, 1)"));
}

TEST_CASE("pressures start where the previous stage left them") {
  Problem p;
  p.stages.push_back({"a", 1, {pressed("top", 2.0)}});
  p.stages.push_back({"b", 1, {pressed("top", 3.0), pressed("right", 1.0)}});
  p.stages.push_back({"c", 1, {pressed("right", 1.0)}});
  GroupCondition jump = pressed("top", 5.0);
  jump.pressureStart = 4.0;
  p.stages.push_back({"d", 1, {jump}});
  CHECK(pressureAtStart(p, 0, "top") == 0.0);
  CHECK(pressureAtStart(p, 1, "top") == 2.0);
  CHECK(pressureAtStart(p, 1, "right") == 0.0);
  CHECK(pressureAtStart(p, 2, "right") == 1.0);
  CHECK(pressureAtStart(p, 3, "top") == 4.0); // its own start
}

TEST_CASE("oedometric compression in two stages matches the closed form") {
  // Lateral ux = 0 on both sides, uy = 0 at the bottom, the top pushed down by d in stage 1
  // and held in stage 2 while nothing else changes: uniaxial strain eps = -d/H, for the
  // small-strain elastic law sigma_yy = (lambda + 2 mu) eps, sigma_xx = lambda eps in every
  // point, whatever the mesh. d = 1e-3 H: the law is linear in the strain measure, the
  // geometry is not; the closed form is the small-strain one, so it holds to O(eps) = 1e-3.
  const ElasticConstants c{1000.0, 0.3};
  const double lambda = c.E * c.nu / ((1 + c.nu) * (1 - 2 * c.nu)), mu = c.E / (2 * (1 + c.nu));
  const Mesh m = structuredRectangle(2, 3, 1.0, 1.5);
  const double H = 1.5, d = 1.5e-3, eps = -d / H;
  auto mat = makeAnalyticMaterial("elastic", static_cast<std::size_t>(m.numGaussPoints()), c);
  Problem p;
  p.stages.push_back(
      {"press", 3, {held("bottom", 1), held("left", 0), held("right", 0), held("top", 1, -d)}});
  p.stages.push_back(
      {"hold", 1, {held("bottom", 1), held("left", 0), held("right", 0), held("top", 1)}});
  REQUIRE(refusal(m, p) == "(no exception)");
  Solver s(m, *mat);
  int steps = 0;
  runProblem(s, p, {}, [&](const StepReport&) { ++steps; });
  CHECK(steps == 4);
  double top = 0.0;
  for (int n : groupNodes(m, "top"))
    top += s.internalForce()[2 * n + 1];
  CHECK(meanCoordinate(m, "top", s.displacement(), 1) == doctest::Approx(H - d).epsilon(1e-12));
  // The top's reaction over its width 1 is sigma_yy.
  CHECK(top / 1.0 == doctest::Approx((lambda + 2 * mu) * eps).epsilon(2e-3));
  for (std::size_t q = 0; q < s.gaussCauchy().size() / 4; ++q) {
    CHECK(s.gaussCauchy()[4 * q + 3] == doctest::Approx((lambda + 2 * mu) * eps).epsilon(2e-3));
    CHECK(s.gaussCauchy()[4 * q] == doctest::Approx(lambda * eps).epsilon(2e-3));
  }
}

TEST_CASE("a dead traction pulls a free sample in uniaxial stress") {
  // Bottom on rollers (uy = 0, ux = 0 on the left), the top pulled by t per unit length:
  // sigma_yy = t, sigma_xx = 0 in every point (plane strain, the sides free), the bottom's
  // reaction -t W. t/E = 1e-6: what is left of the geometry's nonlinearity is O(1e-6), so
  // 1e-5 holds the small-strain closed form and fails a load on the wrong length or side.
  const ElasticConstants c{1000.0, 0.3};
  const Mesh m = structuredRectangle(2, 3, 1.5, 1.0);
  const double t = 1e-3;
  auto mat = makeAnalyticMaterial("elastic", static_cast<std::size_t>(m.numGaussPoints()), c);
  GroupCondition pull;
  pull.group = "top";
  pull.tractioned[1] = true;
  pull.traction[1] = t;
  Problem p;
  p.stages.push_back({"pull", 2, {held("bottom", 1), held("left", 0), pull}});
  REQUIRE(refusal(m, p) == "(no exception)");
  Solver s(m, *mat);
  runProblem(s, p, {}, {});
  for (std::size_t q = 0; q < s.gaussCauchy().size() / 4; ++q) {
    CHECK(s.gaussCauchy()[4 * q + 3] == doctest::Approx(t).epsilon(1e-5));
    CHECK(std::abs(s.gaussCauchy()[4 * q]) < 1e-5 * t);
  }
  const auto bottom = groupResponse(m, "bottom", s.displacement(), s.internalForce());
  CHECK(bottom[3] == doctest::Approx(-t * 1.5).epsilon(1e-9));

  // A component both held and pulled is refused; the next stage without the traction
  // unloads at once (it is gone, as a pressure not repeated).
  Problem q = p;
  q.stages[0].groups[2].dof[1] = GroupCondition::Dof::Displacement;
  CHECK(has(refusal(m, q), "either imposed or loaded"));
  q = p;
  GroupCondition stay = pull;
  stay.traction[1] = 2 * t;
  q.stages.push_back({"more", 1, {held("bottom", 1), held("left", 0), stay}});
  CHECK(solverStage(m, q, 1, std::vector<double>(2 * m.numNodes(), 0.0)).tractions[0].start[1] ==
        t);
  q.stages[1].groups[2].tractioned[1] = false;
  q.stages[1].groups[2].tractioned[0] = true;
  const Stage st = solverStage(m, q, 1, std::vector<double>(2 * m.numNodes(), 0.0));
  CHECK(st.tractions[0].start[1] == 0.0);
  CHECK(st.tractions[0].end[1] == 0.0);
}

TEST_CASE("gravity on an elastic column matches the closed form, ramped or geostatic") {
  // A column on a fixed base between rollers: uniaxial strain, so the small-strain elastic
  // law gives sigma_yy = -gamma (H - y) and sigma_xx = nu / (1 - nu) sigma_yy at every point.
  // The law is linear in its strain measure and the stress field is linear in y, which Q8
  // with 2x2 Gauss points holds exactly: what is left is the geometry's nonlinearity,
  // gamma H / E = 8e-6, so 1e-4 of the largest stress (and a reaction to 1e-6 of the weight)
  // fails a body force of the wrong size, sign or distribution.
  const ElasticConstants c{1000.0, 0.3};
  const double W = 1.0, H = 4.0, gamma = 2e-3;
  const Mesh m = structuredRectangle(2, 8, W, H);
  const auto xg = atGaussPoints(m, m.x);
  Problem p;
  p.initial.unitWeight = gamma;
  GroupCondition base = held("bottom", 0);
  base.dof[1] = GroupCondition::Dof::Displacement; // both components held
  p.stages.push_back({"gravity", 1, {base, held("left", 0), held("right", 0)}});
  REQUIRE(refusal(m, p) == "(no exception)");
  CHECK(solverStage(m, p, 0, std::vector<double>(2 * m.numNodes(), 0.0)).bodyForce.start[1] ==
        0.0); // ramped in: no geostatic stress carries it
  {
    auto mat = makeAnalyticMaterial("elastic", static_cast<std::size_t>(m.numGaussPoints()), c);
    Solver s(m, *mat);
    runProblem(s, p, {}, {});
    const double k0 = c.nu / (1 - c.nu), most = gamma * H;
    for (std::size_t q = 0; q < xg.size() / 2; ++q) {
      const double sv = gamma * (H - xg[2 * q + 1]);
      CHECK(std::abs(s.gaussCauchy()[4 * q + 3] + sv) < 1e-4 * most);
      CHECK(std::abs(s.gaussCauchy()[4 * q] + k0 * sv) < 1e-4 * most);
    }
    // The base carries the weight; the reaction is the boundary force, without the weight
    // of the elements next to the base lumped on its nodes.
    const auto r = groupResponse(m, "bottom", s.displacement(), s.boundaryForce());
    CHECK(r[3] == doctest::Approx(gamma * W * H).epsilon(1e-6));
  }
  // The same weight carried by a geostatic stress (K0 0.6, a surcharge 0.5 on the top): in
  // equilibrium at once, nothing moves, the stress stays the initial one.
  p.initial.geostatic = true;
  p.initial.k0 = 0.6;
  p.initial.surcharge = 0.5;
  p.stages[0].groups.push_back(pressed("top", 0.5));
  REQUIRE(refusal(m, p) == "(no exception)");
  auto law = makeAnalyticMaterial("elastic", static_cast<std::size_t>(m.numGaussPoints()), c);
  InitialStressMaterial mat(std::move(law), geostaticStress(m, p.initial), "geostatic");
  Solver s(m, mat);
  runProblem(s, p, {}, {});
  for (double u : s.displacement())
    CHECK(std::abs(u) < 1e-12);
  for (std::size_t q = 0; q < xg.size() / 2; ++q) {
    const double sv = 0.5 + gamma * (H - xg[2 * q + 1]);
    CHECK(s.gaussCauchy()[4 * q + 3] == doctest::Approx(-sv).epsilon(1e-12));
    CHECK(s.gaussCauchy()[4 * q] == doctest::Approx(-0.6 * sv).epsilon(1e-12));
  }
  const auto r = groupResponse(m, "bottom", s.displacement(), s.boundaryForce());
  CHECK(r[3] == doctest::Approx(gamma * W * H + 0.5 * W).epsilon(1e-9));
}

TEST_CASE("an initial state that cannot be is refused, naming the key") {
  const Mesh m = structuredRectangle(1, 2, 1.0, 2.0);
  Problem p;
  p.stages.push_back({"hold", 1, {held("bottom", 1), held("left", 0), held("right", 0)}});
  p.initial.unitWeight = -1.0;
  CHECK(has(refusal(m, p), "unit_weight = -1"));
  p.initial.unitWeight = 1.0;
  p.initial.geostatic = true;
  p.initial.k0 = 0.0;
  CHECK(has(refusal(m, p), "k0 = 0"));
  p.initial.k0 = 0.5;
  p.initial.surcharge = -0.1;
  CHECK(has(refusal(m, p), "surcharge = -0.1"));
  // A surface below the top: the points above it would be in tension.
  p.initial.surcharge = 0.0;
  p.initial.surface = 1.0;
  const std::string why = refusal(m, p);
  CHECK(has(why, "not a compression"));
  CHECK(has(why, "mesh's top (y = 2)"));
  p.initial.surface = 2.0;
  CHECK(refusal(m, p) == "(no exception)");
}

TEST_CASE("a material per region: two elastic layers in series match the closed form") {
  // An oedometric column of two layers, the lower of height H1 with E1, the upper H2 with
  // E2 (the same nu): the top pushed down by d, the stress sigma_yy is one value through
  // both, -d / (H1 / M1 + H2 / M2) with M = lambda + 2 mu the constrained modulus. The
  // small-strain closed form of a nonlinear geometry: to O(d / H) = 1e-3, as in the
  // one-layer oedometer above; a part's stress put at the other's points is 5x off.
  const ElasticConstants soft{1000.0, 0.3}, stiff{5000.0, 0.3};
  const double M1 = stiff.lambda() + 2 * stiff.mu(), M2 = soft.lambda() + 2 * soft.mu();
  const Mesh m = structuredRectangle(2, 4, 1.0, 2.0); // rows 0-1 the lower layer
  const double d = 2e-3, sigma = -d / (1.0 / M1 + 1.0 / M2);
  std::vector<int> lower, upper;
  for (int g = 0; g < m.numGaussPoints(); ++g)
    (g / 4 < 4 ? lower : upper).push_back(g);
  std::vector<MaterialPart> parts;
  parts.push_back({"rock", makeAnalyticMaterial("elastic", lower.size(), stiff), lower});
  parts.push_back({"sand", makeAnalyticMaterial("neo-hookean", upper.size(), soft), upper});
  CompositeMaterial mat(std::move(parts), static_cast<std::size_t>(m.numGaussPoints()));
  CHECK(mat.tangentNames() == std::vector<std::string>{"exact", "initial"});
  CHECK(mat.name() == "rock: elastic; sand: neo-hookean");
  Problem p;
  p.stages.push_back(
      {"press", 2, {held("bottom", 1), held("left", 0), held("right", 0), held("top", 1, -d)}});
  Solver s(m, mat);
  runProblem(s, p, {}, {});
  for (std::size_t q = 0; q < s.gaussCauchy().size() / 4; ++q)
    CHECK(s.gaussCauchy()[4 * q + 3] == doctest::Approx(sigma).epsilon(2e-3));
  // The interface (y = 1) moves by the lower layer's strain alone.
  double uMid = 0.0;
  int n = 0;
  for (int k = 0; k < m.numNodes(); ++k)
    if (std::abs(m.x[2 * static_cast<std::size_t>(k) + 1] - 1.0) < 1e-12)
      uMid += s.displacement()[2 * static_cast<std::size_t>(k) + 1], ++n;
  CHECK(uMid / n == doctest::Approx(sigma / M1).epsilon(2e-3));

  // A point in two parts, or in none, is refused, naming it.
  std::vector<MaterialPart> twice;
  twice.push_back({"a", makeAnalyticMaterial("elastic", 2, soft), {0, 1}});
  twice.push_back({"b", makeAnalyticMaterial("elastic", 2, soft), {1, 2}});
  CHECK(has(messageOf<std::invalid_argument>([&] { CompositeMaterial c(std::move(twice), 3); }),
            "Gauss point 1 is in regions 'a' and 'b'"));
  std::vector<MaterialPart> gap;
  gap.push_back({"a", makeAnalyticMaterial("elastic", 2, soft), {0, 2}});
  CHECK(has(messageOf<std::invalid_argument>([&] { CompositeMaterial c(std::move(gap), 3); }),
            "Gauss point 1 has no material"));
}

TEST_CASE("supports in a rotated frame: a rotated oedometer is the rotated solution") {
  // The oedometer above on a mesh turned by 30 degrees: the sides and the base on rollers
  // along their own normals (un = 0; the corners fixed by their two normals), the top
  // pushed in by d along its normal (un = -d). A change of coordinates for the
  // small-strain elastic law: the displacements are those of the unturned problem, turned,
  // to round-off (1e-10 of d); wrong signs or frames move them by d.
  const ElasticConstants c{1000.0, 0.3};
  const double d = 1.5e-3, th = 0.5235987755982988, cs = std::cos(th), sn = std::sin(th);
  const Mesh flat = structuredRectangle(2, 3, 1.0, 1.5);
  Mesh turned = flat;
  for (int n = 0; n < turned.numNodes(); ++n) {
    const double x = flat.x[2 * n], y = flat.x[2 * n + 1];
    turned.x[2 * n] = cs * x - sn * y, turned.x[2 * n + 1] = sn * x + cs * y;
  }
  const auto normal = [](const std::string& g, double v) {
    GroupCondition r;
    r.group = g;
    r.rotatedHeld[0] = true;
    r.rotatedValue[0] = v;
    return r;
  };
  Problem flatP, turnedP;
  flatP.stages.push_back(
      {"press", 2, {held("bottom", 1), held("left", 0), held("right", 0), held("top", 1, -d)}});
  turnedP.stages.push_back(
      {"press",
       2,
       {normal("bottom", 0.0), normal("left", 0.0), normal("right", 0.0), normal("top", -d)}});
  REQUIRE(refusal(turned, turnedP) == "(no exception)");
  const auto n = groupNormal(turned, "top");
  CHECK(n[0] == doctest::Approx(-sn).epsilon(1e-12));
  CHECK(n[1] == doctest::Approx(cs).epsilon(1e-12));
  auto m1 = makeAnalyticMaterial("elastic", static_cast<std::size_t>(flat.numGaussPoints()), c);
  auto m2 = makeAnalyticMaterial("elastic", static_cast<std::size_t>(flat.numGaussPoints()), c);
  Solver a(flat, *m1), b(turned, *m2);
  runProblem(a, flatP, {}, {});
  runProblem(b, turnedP, {}, {});
  double worst = 0.0;
  for (int k = 0; k < flat.numNodes(); ++k) {
    const double ux = a.displacement()[2 * k], uy = a.displacement()[2 * k + 1];
    worst = std::max({worst, std::abs(b.displacement()[2 * k] - (cs * ux - sn * uy)),
                      std::abs(b.displacement()[2 * k + 1] - (sn * ux + cs * uy))});
  }
  CHECK(worst < 1e-10 * d);
  // A corner held twice over (un and ut on the base, x on the side) is refused, and a
  // group held both ways.
  Problem bad = turnedP;
  bad.stages[0].groups[0].rotatedHeld[1] = true;
  bad.stages[0].groups[1] = held("left", 0);
  CHECK(has(refusal(turned, bad), "is held by group 'bottom' (un, ut) and by group 'left' in "
                                  "a way that does not fix it"));
  bad = turnedP;
  bad.stages[0].groups[0].dof[0] = GroupCondition::Dof::Displacement;
  CHECK(has(refusal(turned, bad), "un, ut and ux, uy together"));
}
