// Preparation (paper Fig. 5), state files, and refusal of bad input. The preparation's
// physics runs on every enabled backend (FEMXDEM_BACKENDS).
#include "TestStates.hpp"
#include "batch/RevStateFile.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

using namespace femxdem;
using Host = Kokkos::DefaultHostExecutionSpace;

namespace {
template <class Exec = Host>
batch::RevState prepared(int n, std::uint64_t seed,
                         batch::BondStage bonds = batch::BondStage::Dense) {
  auto s = batch::generateLoosePacking(test::tableOne(), n, seed, 0.5);
  batch::DemControls ctl;
  ctl.bonds = bonds;
  auto b = test::makeBatch<Exec>(1, n, test::tableOne(), ctl);
  b.load(0, s);
  const auto rep = batch::prepareIsotropic(b, 4000000);
  REQUIRE(rep.notConverged == 0);
  auto out = b.extract(0);
  out.seed = seed;
  out.prepared = true;
  return out;
}
} // namespace

TEST_CASE_TEMPLATE("isotropic preparation: sigma0 I, dense, every contact cohesive (Fig. 5)", Exec,
                   FEMXDEM_BACKENDS) {
  const auto s = prepared<Exec>(120, 2);
  const auto sum = batch::summarize(s);
  // Equilibrium criterion of the preparation: |sigma - sigma0 I| <= 1e-4 sigma0.
  CHECK(std::abs(s.stress[0] - 1.0) <= 1e-4);
  CHECK(std::abs(s.stress[3] - 1.0) <= 1e-4);
  CHECK(std::abs(s.stress[1]) <= 1e-4);
  // Frictionless compaction gives random close packing: 0.82-0.86 for polydisperse discs
  // (plus ~0.3% of overlap at kappa = 1000); a looser value would mean a friction bug.
  CHECK(sum.packingFraction > 0.82);
  CHECK(sum.packingFraction < 0.87);
  // Isostatic frictionless packings have z = 4 on the non-rattlers, up to finite size.
  CHECK(sum.coordination > 3.8);
  CHECK(sum.cohesiveContacts == sum.contacts);
  CHECK(s.F == std::array<double, 4>{1, 0, 0, 1});
  CHECK(s.H == s.H0);
  MESSAGE("tensile contacts (f_n < 0) after preparation: " << sum.tensileContacts << " of "
                                                           << sum.contacts);
}

TEST_CASE("when the bonds are given: every preparation ends at sigma0 I, with its own bonds") {
  // Mean |f_t| over mean f_n of the touching contacts.
  auto tangential = [](const batch::RevState& s) {
    double ft = 0, fn = 0;
    for (std::size_t c = 0; c < s.fn.size(); ++c)
      if (s.fn[c] != 0) ft += std::abs(s.ft[c]), fn += std::abs(s.fn[c]);
    return ft / fn;
  };
  std::map<batch::BondStage, batch::RevState> rev;
  for (auto b : {batch::BondStage::Dense, batch::BondStage::Loose, batch::BondStage::DenseContacts,
                 batch::BondStage::Frictionless}) {
    rev[b] = prepared(120, 2, b);
    const auto sum = batch::summarize(rev[b]);
    CHECK(std::abs(rev[b].stress[0] - 1.0) <= 1e-4);
    CHECK(std::abs(rev[b].stress[3] - 1.0) <= 1e-4);
    // Bonded at least nine in ten: the bond-once preparations leave the contacts made
    // after the dense packing without a bond (4 of 251 here, 2-3 % on 400 discs).
    CHECK(sum.cohesiveContacts > 0.9 * sum.contacts);
    MESSAGE("bonds " << static_cast<int>(b) << ": " << sum.contacts << " contacts, "
                     << sum.cohesiveContacts << " cohesive, " << sum.tensileContacts
                     << " tensile, mean |f_t| / mean f_n " << tangential(rev[b]));
  }
  // Bonds from the gas on: every contact is cohesive, as with bonds given once dense.
  const auto loose = batch::summarize(rev[batch::BondStage::Loose]);
  CHECK(loose.cohesiveContacts == loose.contacts);
  // Bonds of the dense frictionless packing only: a contact made afterwards has none, and
  // the bonded ones are those of the same packing, so both bond-only-once preparations keep
  // the same number of bonds within the few that open while friction settles the REV.
  const auto only = batch::summarize(rev[batch::BondStage::DenseContacts]);
  const auto fl = batch::summarize(rev[batch::BondStage::Frictionless]);
  CHECK(only.cohesiveContacts <= only.contacts);
  CHECK(std::abs(only.cohesiveContacts - fl.cohesiveContacts) <= 0.05 * only.cohesiveContacts);
  // Settled frictionless under the bonds' pull, the contacts carry no tangential force when
  // friction comes on; bonded with friction on, the pull shears them by ~|f_c| / k_t, a few
  // per cent of f_n (4e-2 on 400 discs, seed 1).
  CHECK(tangential(rev[batch::BondStage::Frictionless]) < 1e-3);
  CHECK(tangential(rev[batch::BondStage::Dense]) > 1e-2);
}

TEST_CASE_TEMPLATE("prestressed REVs rest at their own stress, F = I, their bonds kept", Exec,
                   FEMXDEM_BACKENDS) {
  // Two targets of a geostatic state (sigma_h = K0 sigma_v): K0 0.5 under sigma_v = 1.6
  // sigma0 (a mean stress of 1.2 sigma0 and a deviator), and K0 1 at 0.6 sigma0 (unloading).
  const auto s = prepared<Exec>(120, 2);
  const std::vector<std::array<double, 4>> target{{0.8, 0, 0, 1.6}, {0.6, 0, 0, 0.6}};
  batch::AdvanceReport rep;
  const auto out = batch::prestressRevs<Exec>({s, s}, target, batch::DemControls{}, 4000000, &rep);
  REQUIRE(out.size() == 2);
  CHECK(rep.notConverged == 0);
  CHECK(rep.revSteps > 0);
  const int bonds = batch::summarize(s).cohesiveContacts;
  for (std::size_t k = 0; k < 2; ++k) {
    // The final equilibrium tolerance, |sigma - target| <= stressTol sigma0 = 1e-4.
    for (int c : {0, 1, 3})
      CHECK(std::abs(out[k].stress[static_cast<std::size_t>(c)] - target[k][c]) <= 1e-4);
    CHECK(out[k].F == std::array<double, 4>{1, 0, 0, 1});
    CHECK(out[k].H == out[k].H0);
    CHECK(out[k].prepared);
    CHECK(out[k].seed == s.seed);
    // No new bond; at most a few of the old ones break on the way (none at these stresses
    // for this packing: the deviator is far below its peak).
    CHECK(batch::summarize(out[k]).cohesiveContacts <= bonds);
    CHECK(batch::summarize(out[k]).cohesiveContacts >= bonds - 2);
  }
  // At a higher mean stress the cell is smaller than the prepared one; unloaded, larger.
  const auto area = [](const batch::RevState& r) { return r.H[0] * r.H[3] - r.H[1] * r.H[2]; };
  CHECK(area(out[0]) < area(s));
  CHECK(area(out[1]) > area(s));
  CHECK_THROWS_AS(batch::prestressRevs<Exec>({s}, target, batch::DemControls{}, 1000),
                  batch::RevBatchError);
}

TEST_CASE("compaction costs the same number of DEM steps at every size (issue 3: linear in N)") {
  // Stage 1a runs at the capped strain rate (inertial number compactionInertial) whatever the
  // cell size, so its step count is (strain from packing fraction 0.5 to ~0.8) / (rate dt):
  // the same for 400 and 1600 discs up to the scatter of the jamming density (~1 %), of dt
  // (set by each sample's smallest disc, within a few %) and the chunk of 8 check intervals
  // (200 of ~7000 steps). With the servo gain tied to the wave transit of the cell (the old
  // protocol, compactionBand = 0) the gas compacts at a rate ~ 1/L: 45000 steps for 400 discs,
  // twice that for 1600. A 25 % margin separates the two clearly.
  auto compactionSteps = [](int n, double band) {
    auto s = batch::generateLoosePacking(test::tableOne(), n, 1, 0.5);
    batch::DemControls c;
    c.compactionBand = band;
    auto b = test::makeBatch<Host>(1, n, test::tableOne(), c);
    b.load(0, s);
    const auto rep = batch::compactIsotropic(b, 4000000);
    REQUIRE(rep.notConverged == 0);
    const auto st = b.stresses()[0];
    CHECK(0.5 * (st[0] + st[3]) >= 0.9); // it stopped because it reached 0.9 sigma0
    return static_cast<double>(rep.maxStepsOneRev);
  };
  const double small = compactionSteps(400, 0.1), large = compactionSteps(1600, 0.1);
  MESSAGE("compaction steps: 400 discs " << small << ", 1600 discs " << large);
  CHECK(large / small < 1.25);
  CHECK(large / small > 0.8);
  // The same cap moves every size through the same strain: ~7000 steps of dt at I = 1e-2
  // (strain ~0.22 per axis / (1e-2 * dt), dt = 0.2 sqrt(m_min/k_n) ~ 3.2e-3), within 30 %.
  CHECK(small > 0.7 * 7000);
  CHECK(small < 1.3 * 7000);
}

TEST_CASE("a compaction band that makes the servo overshoot is refused") {
  auto s = batch::generateLoosePacking(test::tableOne(), 60, 1, 0.5);
  batch::DemControls c;
  c.compactionBand = 0.01; // loop gain 1.6 per step at the default dt: unstable
  auto b = test::makeBatch<Host>(1, 60, test::tableOne(), c);
  b.load(0, s);
  CHECK_THROWS_WITH_AS(batch::prepareIsotropic(b, 1000), doctest::Contains("overshoot"),
                       batch::RevBatchError);
  c.compactionBand = 1.5;
  auto b2 = test::makeBatch<Host>(1, 60, test::tableOne(), c);
  b2.load(0, s);
  CHECK_THROWS_WITH_AS(batch::prepareIsotropic(b2, 1000), doctest::Contains("[0, 1)"),
                       batch::RevBatchError);
}

TEST_CASE("the Verlet skin: 0 is the backend's default, a negative or NaN skin is an error") {
  batch::DemControls c;
  CHECK(c.skin == 0);
  auto def = test::makeBatch<Host>(1, 60, test::tableOne(), c);
  // The host's default is the skin every stored reference curve (docs/data) was run with.
  CHECK(def.skin() == 0.15);
  CHECK(batch::RevBatch<Host>::defaultSkin() == 0.15);
  c.skin = 0.1;
  CHECK(test::makeBatch<Host>(1, 60, test::tableOne(), c).skin() == 0.1);
  for (double bad : {-0.1, std::nan("")}) {
    c.skin = bad;
    CHECK_THROWS_WITH_AS(test::makeBatch<Host>(1, 60, test::tableOne(), c),
                         doctest::Contains("--skin"), batch::RevBatchError);
  }
}

TEST_CASE("state file round trip keeps every field, and the reloaded REV is at equilibrium") {
  const auto s = prepared(60, 4);
  const std::string path =
      (std::filesystem::temp_directory_path() / "femxdem_roundtrip.h5").string();
  batch::writeRevState(path, s);
  const auto r = batch::readRevState(path);
  CHECK(r.x == s.x);
  CHECK(r.y == s.y);
  CHECK(r.r == s.r);
  CHECK(r.H == s.H);
  CHECK(r.H0 == s.H0);
  CHECK(r.ci == s.ci);
  CHECK(r.ft == s.ft);
  CHECK(r.fn == s.fn);
  CHECK(r.cohesive == s.cohesive);
  CHECK(r.stress == s.stress);
  CHECK(r.seed == 4);
  CHECK(r.prepared);
  CHECK(r.params.kn() == doctest::Approx(s.params.kn()).epsilon(1e-15));
  CHECK(r.params.fc() == doctest::Approx(s.params.fc()).epsilon(1e-15));
  // Reloaded and relaxed: it needs no more than a couple of check intervals.
  auto b = test::makeBatch<Host>(1, 60, r.params, batch::DemControls{});
  b.load(0, r);
  const auto rep = b.advance(100000);
  CHECK(rep.maxStepsOneRev <= 4 * batch::DemControls{}.checkEvery);
  CHECK(b.stresses()[0][0] == doctest::Approx(s.stress[0]).epsilon(1e-3));
  std::filesystem::remove(path);
  CHECK_THROWS_WITH_AS(batch::readRevState(path), doctest::Contains("does not exist"),
                       std::runtime_error);
}

TEST_CASE("bad packings are refused with the offending discs named") {
  auto p = test::tableOne();
  auto grid = [&](double r) {
    std::vector<double> x, y, rr;
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i)
        x.push_back(1.0 + 2 * i), y.push_back(1.0 + 2 * j), rr.push_back(r);
    return test::handState(p, {10, 0, 0, 10}, x, y, rr);
  };
  CHECK_NOTHROW(batch::validatePacking(grid(0.9)));
  auto neg = grid(0.9);
  neg.r[7] = -0.5;
  CHECK_THROWS_WITH_AS(batch::validatePacking(neg), doctest::Contains("disc 7"),
                       batch::RevBatchError);
  auto over = grid(0.9);
  over.x[1] = over.x[0] + 1.6; // overlap 0.2 = 22% of the radius
  CHECK_THROWS_WITH_AS(batch::validatePacking(over), doctest::Contains("discs 0 and 1 overlap"),
                       batch::RevBatchError);
  auto few = grid(0.9);
  few.x.resize(10), few.y.resize(10), few.r.resize(10);
  CHECK_THROWS_WITH_AS(batch::validatePacking(few), doctest::Contains("at least 16"),
                       batch::RevBatchError);
  auto nanx = grid(0.9);
  nanx.x[3] = std::nan("");
  CHECK_THROWS_AS(batch::validatePacking(nanx), batch::RevBatchError);
  CHECK_THROWS_WITH_AS(batch::generateLoosePacking(p, 8, 1), doctest::Contains("at least 16"),
                       batch::RevBatchError);
}

TEST_CASE("loading refuses NaN, bad contacts and foreign parameters") {
  auto p = test::tableOne();
  auto s = test::handState(p, {10, 0, 0, 10}, {2, 5}, {2, 5}, {0.5, 0.5});
  auto b = test::makeBatch<Host>(1, 2, p, test::undamped());
  auto bad = s;
  bad.y[1] = std::nan("");
  CHECK_THROWS_WITH_AS(b.load(0, bad), doctest::Contains("particle 1"), batch::RevBatchError);
  bad = s;
  bad.ci = {0}, bad.cj = {5}, bad.ft = {0}, bad.cohesive = {0};
  CHECK_THROWS_WITH_AS(b.load(0, bad), doctest::Contains("contact 0"), batch::RevBatchError);
  bad = s;
  bad.params.kappa = 500;
  CHECK_THROWS_WITH_AS(b.load(0, bad), doctest::Contains("differ"), batch::RevBatchError);
  CHECK_THROWS_AS(b.load(3, s), batch::RevBatchError);
  bad = s;
  bad.H = {10, 0, 0, -10};
  CHECK_THROWS_WITH_AS(b.load(0, bad), doctest::Contains("positive determinant"),
                       batch::RevBatchError);
}
