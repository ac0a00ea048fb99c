// CohesiveContactLaw on plain numbers (paper §3): hand results for each branch.
#include "kernels/CohesiveContactLaw.hpp"

#include <doctest/doctest.h>

using femxdem::kernels::CohesiveContactLaw;

namespace {
// Table 1 with sigma0 = 1, a = 1: kn = kt = 1000, mu = 0.5, fc = -p* a sigma0 = -1.
const CohesiveContactLaw<double> law{1000.0, 1000.0, 0.5, -1.0, false};
// All results below are a few exact floating-point operations on exact inputs: relative
// 1e-14 is round-off.
constexpr double kRoundOff = 1e-14;
} // namespace

TEST_CASE("normal force is -kn delta plus cohesion only on cohesive contacts") {
  auto plain = law(-2e-3, 0.0, 0.0, false);
  CHECK(plain.touching);
  CHECK(plain.fn == doctest::Approx(2.0).epsilon(kRoundOff)); // 1000 * 2e-3
  CHECK_FALSE(plain.cohesive);
  auto coh = law(-2e-3, 0.0, 0.0, true);
  CHECK(coh.fn == doctest::Approx(1.0).epsilon(kRoundOff)); // 2 + (-1)
  CHECK(coh.cohesive);
  // A cohesive contact at vanishing overlap holds the full tension |fc|.
  CHECK(law(-0.0, 0.0, 0.0, true).fn == doctest::Approx(-1.0).epsilon(kRoundOff));
}

TEST_CASE("tangential force accumulates kt du_t while under the Coulomb cap") {
  auto r = law(-2e-3, 1e-4, 0.3, false); // trial 0.3 + 0.1 = 0.4 < mu f_el = 1.0
  CHECK(r.ft == doctest::Approx(0.4).epsilon(kRoundOff));
  CHECK_FALSE(r.sliding);
  auto back = law(-2e-3, -3e-4, r.ft, false); // 0.4 - 0.3
  CHECK(back.ft == doctest::Approx(0.1).epsilon(kRoundOff));
}

TEST_CASE("Coulomb cap uses the elastic part only, with the sign of the slip") {
  // f_el = 2, cap = 1; with cohesion f_n = 1 but the cap stays mu f_el = 1.
  auto pos = law(-2e-3, 5e-3, 0.0, true);
  CHECK(pos.sliding);
  CHECK(pos.ft == doctest::Approx(1.0).epsilon(kRoundOff));
  auto neg = law(-2e-3, -5e-3, 0.0, true);
  CHECK(neg.ft == doctest::Approx(-1.0).epsilon(kRoundOff));
  // Cohesion does not raise the friction limit: a cap of mu * f_n would be 0.5.
  CHECK(std::abs(pos.ft) > 0.5 * 1.5);
}

TEST_CASE("cohesion is lost for good when the contact opens") {
  auto open = law(1e-6, 0.0, 0.7, true);
  CHECK_FALSE(open.touching);
  CHECK_FALSE(open.cohesive);
  CHECK(open.fn == 0.0);
  CHECK(open.ft == 0.0);
  // Re-closing: the history passed back is the lost one: no cohesion, no f_t.
  auto again = law(-1e-3, 0.0, open.ft, open.cohesive);
  CHECK_FALSE(again.cohesive);
  CHECK(again.fn == doctest::Approx(1.0).epsilon(kRoundOff));
  // Only during preparation does a new contact become cohesive.
  CohesiveContactLaw<double> preparing = law;
  preparing.cohesionOnNewContacts = true;
  CHECK(preparing(-1e-3, 0.0, 0.0, false).cohesive);
}

TEST_CASE("the sliding bond rule: a sliding contact loses its bond, a sticking one keeps it") {
  CohesiveContactLaw<double> sliding = law;
  sliding.bondBreaksOnSliding = true;
  // f_el = 2, cap 1: a slip of 5e-3 (k_t du = 5) slides, 5e-4 (0.5) sticks.
  const auto slid = sliding(-2e-3, 5e-3, 0.0, true);
  CHECK(slid.sliding);
  CHECK_FALSE(slid.cohesive);
  CHECK(slid.fn == doctest::Approx(2.0).epsilon(kRoundOff)); // f_el alone, this very step
  const auto stuck = sliding(-2e-3, 5e-4, 0.0, true);
  CHECK(stuck.cohesive);
  CHECK(stuck.fn == doctest::Approx(1.0).epsilon(kRoundOff));
  // The paper's rule keeps the bond of the sliding contact.
  CHECK(law(-2e-3, 5e-3, 0.0, true).cohesive);
  // Never while preparing: bonds are being given then, not spent.
  sliding.cohesionOnNewContacts = true;
  CHECK(sliding(-2e-3, 5e-3, 0.0, true).cohesive);
}

TEST_CASE("float instantiation agrees with double to float precision") {
  const CohesiveContactLaw<float> lawf{1000.f, 1000.f, 0.5f, -1.f, false};
  auto rf = lawf(-2e-3f, 1e-4f, 0.3f, true);
  auto rd = law(-2e-3, 1e-4, 0.3, true);
  // float has 24 bits: relative 1e-6 covers the handful of operations.
  CHECK(rf.fn == doctest::Approx(rd.fn).epsilon(1e-6));
  CHECK(rf.ft == doctest::Approx(rd.ft).epsilon(1e-6));
}
