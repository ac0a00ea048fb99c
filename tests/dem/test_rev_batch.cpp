// RevBatch on hand-built configurations: contact kinematics, periodicity, stress,
// energy, cohesion history, batching and backends. Each case runs on every enabled backend
// (FEMXDEM_BACKENDS): the arithmetic is a few operations on O(1) numbers, so the same
// tolerances hold whatever the backend's order of summation.
#include "TestStates.hpp"

#include <doctest/doctest.h>

#include <algorithm>

using namespace femxdem;
using femxdem::test::handState;

namespace {

// One DEM step on a single REV: load, relax for one step (the step limit stops it).
template <class Exec>
batch::RevState oneStep(const batch::RevState& s, const batch::DemControls& c) {
  auto b = test::makeBatch<Exec>(1, s.numParticles(), s.params, c);
  b.load(0, s);
  b.advance(1);
  return b.extract(0);
}

const batch::RevParams P = test::tableOne(); // kn = kt = 1000, mu = 0.5, fc = -1

} // namespace

TEST_CASE_TEMPLATE("two discs: normal force, accelerations and stress after one step", Exec,
                   FEMXDEM_BACKENDS) {
  // r = 0.5 each, centres 0.99 apart along x: delta = -0.01, f_el = 10.
  auto s = handState(P, {10, 0, 0, 10}, {4.5, 5.49}, {5, 5}, {0.5, 0.5});
  auto b = test::makeBatch<Exec>(1, 2, P, test::undamped());
  b.load(0, s);
  b.advance(1);
  const auto out = b.extract(0);
  const double dt = b.timeStep(), m = test::mass(P, 0.5);
  REQUIRE(out.ci.size() == 1);
  // Leapfrog: the force of the step used the initial overlap; the stored state is one
  // step later, the discs having moved apart by 2 (f/m) dt^2. Exact arithmetic up to
  // round-off of a few operations on O(1) numbers.
  CHECK(out.fn[0] == doctest::Approx(1000.0 * (0.01 - 2 * 10.0 / m * dt * dt)).epsilon(1e-9));
  CHECK(out.vx[1] == doctest::Approx(10.0 / m * dt).epsilon(1e-12)); // j pushed along +x
  CHECK(out.vx[0] == doctest::Approx(-10.0 / m * dt).epsilon(1e-12));
  CHECK(std::abs(out.vy[0]) < 1e-15);
  // Love-Weber (eq. 2): sigma_xx = f l / S = 10 * 0.99 / 100, compression positive.
  const auto st = b.stresses()[0];
  CHECK(st[0] == doctest::Approx(0.099).epsilon(1e-12));
  CHECK(std::abs(st[1]) < 1e-15);
  CHECK(std::abs(st[3]) < 1e-15);
}

TEST_CASE_TEMPLATE("two discs: tangential spring from relative sliding, torques on both", Exec,
                   FEMXDEM_BACKENDS) {
  auto s = handState(P, {10, 0, 0, 10}, {4.5, 5.49}, {5, 5}, {0.5, 0.5});
  s.vy[1] = 0.1; // j slides along t = (0, 1) relative to i
  const auto c = test::undamped();
  auto b = test::makeBatch<Exec>(1, 2, P, c);
  b.load(0, s);
  b.advance(1);
  const auto out = b.extract(0);
  const double dt = b.timeStep(), m = test::mass(P, 0.5), I = 0.5 * m * 0.25;
  REQUIRE(out.ci.size() == 1);
  const double ft = 1000.0 * 0.1 * dt; // kt * v_t * dt, well under mu f_el = 5
  CHECK(out.ft[0] == doctest::Approx(ft).epsilon(1e-12));
  // Force on j is -ft t: it slows j's sliding; i is dragged along +y.
  CHECK(out.vy[1] == doctest::Approx(0.1 - ft / m * dt).epsilon(1e-12));
  CHECK(out.vy[0] == doctest::Approx(ft / m * dt).epsilon(1e-12));
  // Both discs get torque +r ft (the contact drags both surfaces the same way round).
  CHECK(out.omega[0] == doctest::Approx(0.5 * ft / I * dt).epsilon(1e-12));
  CHECK(out.omega[1] == doctest::Approx(0.5 * ft / I * dt).epsilon(1e-12));
  // Shear stress sigma_yx = f_y l_x / S with f_y = -ft on j.
  CHECK(b.stresses()[0][2] == doctest::Approx(-ft * 0.99 / 100).epsilon(1e-12));
}

TEST_CASE_TEMPLATE("Coulomb slip caps the tangential force at mu f_el", Exec, FEMXDEM_BACKENDS) {
  auto s = handState(P, {10, 0, 0, 10}, {4.5, 5.49}, {5, 5}, {0.5, 0.5});
  s.vy[1] = 3.0; // trial kt * v * dt = 3000 dt ~ 17, above mu f_el = 5
  s.ci = {0}, s.cj = {1}, s.ft = {0.0}, s.cohesive = {1};
  const auto out = oneStep<Exec>(s, test::undamped());
  REQUIRE(out.ci.size() == 1);
  // f_el = 10 during the step (the cohesion adds -1 to f_n but nothing to the cap).
  CHECK(out.ft[0] == doctest::Approx(0.5 * 10.0).epsilon(1e-9));
  CHECK(out.cohesive[0] == 1);
}

TEST_CASE_TEMPLATE("cohesion is lost when a contact opens and never comes back", Exec,
                   FEMXDEM_BACKENDS) {
  // Cohesive pair flying apart; in the periodic cell they meet again from the other side.
  auto s = handState(P, {6, 0, 0, 6}, {2.5, 3.49}, {3, 3}, {0.5, 0.5});
  s.ci = {0}, s.cj = {1}, s.ft = {0.0}, s.cohesive = {1};
  s.vx = {-0.3, 0.3}; // apart by 0.6 dt ~ 0.0034 a step: opens on the 3rd step
  auto c = test::undamped();
  auto b = test::makeBatch<Exec>(1, 2, P, c);
  b.load(0, s);
  b.advance(1);
  auto first = b.extract(0);
  REQUIRE(first.ci.size() == 1);
  CHECK(first.cohesive[0] == 1);
  bool opened = false, reclosed = false;
  for (int chunk = 0; chunk < 400 && !reclosed; ++chunk) {
    b.impose({batch::RevLoading{}});
    b.advance(10);
    const auto st = b.extract(0);
    if (st.ci.empty()) opened = true;
    if (opened && !st.ci.empty()) {
      reclosed = true;
      CHECK(st.cohesive[0] == 0); // un-recoverable cohesion (paper §3)
      CHECK(st.fn[0] > 0);        // and no attraction: f_n = f_el only
    }
  }
  CHECK(opened);
  CHECK(reclosed);
}

TEST_CASE_TEMPLATE("contact across the periodic boundary of a sheared cell", Exec,
                   FEMXDEM_BACKENDS) {
  // H = [10 3; 0 10]: a shear of 0.3. A at s = (0.5, 0.02), B at s = (0.515, 0.97): the
  // minimum image is ds = (0.015, -0.05), branch H ds = (0, -0.5); radii 0.26 each.
  const std::array<double, 4> H{10, 3, 0, 10};
  auto abs = [&](double sx, double sy) {
    return std::pair{H[0] * sx + H[1] * sy, H[2] * sx + H[3] * sy};
  };
  auto [ax, ay] = abs(0.5, 0.02);
  auto [bx, by] = abs(0.515, 0.97);
  auto s = handState(P, H, {ax, bx}, {ay, by}, {0.26, 0.26});
  auto b = test::makeBatch<Exec>(1, 2, P, test::undamped());
  b.load(0, s);
  b.advance(1);
  const auto out = b.extract(0);
  REQUIRE(out.ci.size() == 1);
  const auto st = b.stresses()[0]; // computed in the step, from delta = 0.5 - 0.52
  const double S = 100.0;
  CHECK(st[3] == doctest::Approx(20.0 * 0.5 / S).epsilon(1e-9)); // sigma_yy = f l / S
  // The branch is vertical: no xx, no shear components (round-off of the 0.015 * 10 sum).
  CHECK(std::abs(st[0]) < 1e-12);
  CHECK(std::abs(st[1]) < 1e-12);
  CHECK(std::abs(st[2]) < 1e-12);
  // B's nearest image sits below A: the repulsion pushes A up and B down.
  CHECK(out.vy[0] > 0);
  CHECK(out.vy[1] < 0);
}

TEST_CASE_TEMPLATE("stress of a compressed square lattice matches the hand result", Exec,
                   FEMXDEM_BACKENDS) {
  // 4 x 4 discs of radius 0.5 at spacing 0.99 in a 3.96 cell: 32 contacts of f = kn 0.01,
  // sigma_xx = sigma_yy = kn delta / spacing = 10 / 0.99 (compression positive).
  std::vector<double> x, y, r;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      x.push_back(0.5 + 0.99 * i), y.push_back(0.5 + 0.99 * j), r.push_back(0.5);
  auto s = handState(P, {3.96, 0, 0, 3.96}, x, y, r);
  auto b = test::makeBatch<Exec>(1, 16, P, test::undamped());
  b.load(0, s);
  b.advance(1);
  const auto st = b.stresses()[0];
  CHECK(b.extract(0).ci.size() == 32);
  CHECK(st[0] == doctest::Approx(10.0 / 0.99).epsilon(1e-10));
  CHECK(st[3] == doctest::Approx(10.0 / 0.99).epsilon(1e-10));
  CHECK(std::abs(st[1]) < 1e-10);
  CHECK(std::abs(st[2]) < 1e-10);
}
