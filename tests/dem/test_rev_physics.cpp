// RevBatch on many-particle REVs: energy, time-step limit, batching, backends,
// commit/restore and mixed stress/strain control.
#include "TestStates.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

using namespace femxdem;
using Host = Kokkos::DefaultHostExecutionSpace;

namespace {

// A frictionless, cohesionless dense-ish packing: the loose packing compressed by hand
// into overlap, with random velocities; nothing dissipates when damping is off.
batch::RevState elasticGas(std::uint64_t seed, double vscale) {
  batch::RevParams p;
  p.mu = 0, p.pstar = 0;
  auto s = batch::generateLoosePacking(p, 64, seed, 0.6);
  const double shrink = 0.95; // packing fraction 0.66: many contacts at any time
  for (auto* a : {&s.x, &s.y})
    for (double& v : *a)
      v *= shrink;
  for (double& h : s.H)
    h *= shrink;
  s.H0 = s.H;
  std::mt19937_64 g(seed + 7);
  std::normal_distribution<double> n(0.0, vscale);
  for (int i = 0; i < s.numParticles(); ++i)
    s.vx[i] = n(g), s.vy[i] = n(g);
  return s;
}

template <class Exec>
double runEnergy(const batch::RevState& s, double dtFactor, int steps, double* e0) {
  auto c = test::undamped();
  c.dtFactor = dtFactor;
  c.allowUnstableTimeStep = true;
  auto b = test::makeBatch<Exec>(1, s.numParticles(), s.params, c);
  b.load(0, s);
  b.advance(1);
  *e0 = test::totalEnergy(b.extract(0));
  b.impose({batch::RevLoading{}});
  b.advance(steps);
  return test::totalEnergy(b.extract(0));
}

// Three different REVs: different sizes, seeds and loadings.
std::vector<batch::RevState> threeRevs() {
  std::vector<batch::RevState> out;
  const int sizes[3] = {40, 64, 50};
  for (int k = 0; k < 3; ++k) {
    auto s = batch::generateLoosePacking(test::tableOne(), sizes[k], 11 + k, 0.5);
    out.push_back(s);
  }
  return out;
}

const std::vector<std::array<double, 4>> kIncrements = {
    {0, 0, 0, -1e-3}, {2e-4, 5e-4, 0, -2e-4}, {0, 0, 0, 0}};

template <class Exec>
std::vector<batch::RevState> prepareAndDeform(const std::vector<batch::RevState>& start,
                                              const std::vector<int>& which,
                                              const batch::DemControls& controls = {}) {
  int cap = 0;
  for (int k : which)
    cap = std::max(cap, start[k].numParticles());
  auto b = test::makeBatch<Exec>(static_cast<int>(which.size()), cap, test::tableOne(), controls);
  for (std::size_t r = 0; r < which.size(); ++r)
    b.load(static_cast<int>(r), start[which[r]]);
  batch::prepareIsotropic(b, 2000000);
  std::vector<std::array<double, 4>> inc;
  for (int k : which)
    inc.push_back(kIncrements[k]);
  b.imposeIncrement(inc);
  b.advance(2000000);
  std::vector<batch::RevState> out;
  for (std::size_t r = 0; r < which.size(); ++r)
    out.push_back(b.extract(static_cast<int>(r)));
  return out;
}

void checkIdentical(const batch::RevState& a, const batch::RevState& b) {
  REQUIRE(a.numParticles() == b.numParticles());
  for (int i = 0; i < a.numParticles(); ++i) {
    CHECK(a.x[i] == b.x[i]);
    CHECK(a.y[i] == b.y[i]);
  }
  for (int c = 0; c < 4; ++c)
    CHECK(a.stress[c] == b.stress[c]);
  CHECK(a.ci.size() == b.ci.size());
}

} // namespace

TEST_CASE_TEMPLATE("energy is conserved with damping off and blows up past the stability limit",
                   Exec, FEMXDEM_BACKENDS) {
  const auto s = elasticGas(3, 0.3);
  // Leapfrog conserves a shadow energy: no drift, only a bounded error. Measured with
  // velocities half a step behind the positions, that error is O(dt) (measured here:
  // 9.8e-3 at dt_factor 0.2 over 20000 steps, 4.7e-4 at 0.05 over 40000); at 0.05 a bound
  // of 5e-3 excludes a secular drift while leaving the O(dt) offset room.
  double e0 = 0;
  const double e1 = runEnergy<Exec>(s, 0.05, 40000, &e0);
  MESSAGE("relative energy change at dt_factor 0.05: " << (e1 - e0) / e0);
  CHECK(std::abs(e1 - e0) / e0 < 5e-3);
  // Far past the limit the explicit scheme is unstable: energy grows without bound or the
  // run stops with a divergence error; either way the failure is visible.
  bool visible = false;
  try {
    double f0 = 0;
    const double f1 = runEnergy<Exec>(s, 3.0, 2000, &f0);
    visible = !(f1 < 10 * f0);
  } catch (const batch::RevBatchError& e) {
    visible = std::string(e.what()).find("diverged") != std::string::npos;
  }
  CHECK(visible);
}

TEST_CASE("the default time step factor above the limit is refused") {
  batch::DemControls c;
  c.dtFactor = 0.8;
  CHECK_THROWS_WITH_AS(test::makeBatch<Host>(1, 10, test::tableOne(), c),
                       doctest::Contains("stability limit"), batch::RevBatchError);
  c.dtFactor = std::nan("");
  CHECK_THROWS_AS(test::makeBatch<Host>(1, 10, test::tableOne(), c), batch::RevBatchError);
}

TEST_CASE_TEMPLATE("a batch of different REVs gives each REV the result it gets alone", Exec,
                   FEMXDEM_BACKENDS) {
  const auto start = threeRevs();
  const auto together = prepareAndDeform<Exec>(start, {0, 1, 2});
  for (int k = 0; k < 3; ++k) {
    const auto alone = prepareAndDeform<Exec>(start, {k});
    // One REV is one thread's sequential work on the host and one team's on Cuda, whose
    // force sums are in fixed point (exact in any order): identical to the bit.
    checkIdentical(together[k], alone[0]);
  }
}

#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
TEST_CASE("OpenMP equals Serial") {
  const auto start = threeRevs();
  const auto omp = prepareAndDeform<Kokkos::OpenMP>(start, {0, 1, 2});
  const auto ser = prepareAndDeform<Kokkos::Serial>(start, {0, 1, 2});
  MESSAGE("OpenMP threads: " << Kokkos::OpenMP::concurrency());
  // Same per-REV arithmetic in the same order whatever thread runs it: bitwise.
  for (int k = 0; k < 3; ++k)
    checkIdentical(omp[k], ser[k]);
}
#endif

TEST_CASE("the host SIMD contact and motion passes give the scalar loop's bits") {
  // The kernel option host_simd=0 selects the scalar loop. Each vector lane does the scalar
  // operations in the same order and the build turns FMA contraction off, so preparation
  // and deformation must agree to the bit (40 and 50 discs: vector tails and padded blocks).
  // The SIMD pass takes its pairs from the compact pair arrays by default, from a walk
  // over the discs' slots with host_compact_pairs=0, and falls back to that walk
  // for a REV that lists more pairs than the arrays hold (one pair per disc of capacity:
  // a packed REV's half lists hold about 2 to 3.5 per disc): the same pairs in the same
  // order, so all four agree. fp32 contacts too: their pass takes the float operations in
  // float lanes and rounds to float where the scalar code converts.
  const auto start = threeRevs();
  for (auto precision : {batch::ContactPrecision::fp64, batch::ContactPrecision::fp32}) {
    CAPTURE(static_cast<int>(precision));
    batch::DemControls c;
    c.contactPrecision = precision;
    auto variant = [&](auto set) {
      batch::DemControls v = c;
      set(v.kernel);
      return prepareAndDeform<Host>(start, {0, 1, 2}, v);
    };
    const auto scalar = variant([](batch::KernelOptions& k) { k.hostSimd = 0; });
    const auto simd = prepareAndDeform<Host>(start, {0, 1, 2}, c);
    const auto walk = variant([](batch::KernelOptions& k) { k.hostCompactPairs = 0; });
    const auto fallback = variant([](batch::KernelOptions& k) { k.pairsPerDisc = 1; });
    for (const auto* other : {&simd, &walk, &fallback})
      for (int k = 0; k < 3; ++k) {
        const auto& x = (*other)[k];
        checkIdentical(x, scalar[k]);
        REQUIRE(x.ft.size() == scalar[k].ft.size());
        for (std::size_t q = 0; q < x.ft.size(); ++q)
          CHECK(x.ft[q] == scalar[k].ft[q]);
        CHECK(x.vx == scalar[k].vx);
      }
  }
}

TEST_CASE_TEMPLATE("restore goes back to the committed state exactly", Exec, FEMXDEM_BACKENDS) {
  auto s = batch::generateLoosePacking(test::tableOne(), 50, 5, 0.5);
  auto b = test::makeBatch<Exec>(1, 50, test::tableOne(), batch::DemControls{});
  b.load(0, s);
  batch::prepareIsotropic(b, 2000000);
  b.advance(100000);
  b.commit();
  const auto committed = b.extract(0);
  b.imposeIncrement({{0, 0, 0, -1e-3}});
  b.advance(2000000);
  const auto first = b.stresses()[0];
  b.restore();
  checkIdentical(b.extract(0), committed);
  b.imposeIncrement({{0, 0, 0, -1e-3}});
  b.advance(2000000);
  const auto second = b.stresses()[0];
  for (int c = 0; c < 4; ++c)
    CHECK(first[c] == second[c]);        // deterministic replay
  CHECK(first[3] > committed.stress[3]); // vertical compression raised sigma_yy
}

TEST_CASE_TEMPLATE("mixed control: sigma_xx held at sigma0 while yy is strained", Exec,
                   FEMXDEM_BACKENDS) {
  auto s = batch::generateLoosePacking(test::tableOne(), 80, 9, 0.5);
  auto b = test::makeBatch<Exec>(1, 80, test::tableOne(), batch::DemControls{});
  b.load(0, s);
  batch::prepareIsotropic(b, 2000000);
  batch::RevLoading l;
  l.dF = {0, 0, 0, -2e-3};
  l.stressMask = 1u | 2u; // xx and xy stress-controlled: sigma_xx = sigma0, sigma_xy = 0
  l.stressTarget = {1.0, 0, 0, 0};
  b.impose({l});
  const auto rep = b.advance(4000000);
  CHECK(rep.notConverged == 0);
  const auto st = b.stresses()[0];
  const auto F = b.deformationGradients()[0];
  // Equilibrium criterion: |sigma - target| <= stressTol sigma0 = 1e-4.
  CHECK(std::abs(st[0] - 1.0) <= 1e-4);
  CHECK(std::abs(st[1]) <= 1e-4);
  CHECK(F[3] == doctest::Approx(1 - 2e-3).epsilon(1e-12)); // exactly the imposed strain
  CHECK(F[0] > 1.0);   // the cell bulged laterally to keep sigma_xx = sigma0
  CHECK(st[3] > 1.05); // and the vertical stress rose (deviatoric loading)
}

namespace {
// One prepared 100-disc REV (host) under four different small elastic increments, on a
// backend and in a contact precision of its own.
const std::vector<std::array<double, 4>> kFourIncrements = {
    {0, 0, 0, -5e-4}, {5e-4, 0, 0, 0}, {0, 3e-4, 3e-4, 0}, {2e-4, 0, 0, -4e-4}};

const batch::RevState& preparedHundred() {
  static const batch::RevState base = [] {
    auto loose = batch::generateLoosePacking(test::tableOne(), 100, 21, 0.5);
    auto prep = test::makeBatch<Host>(1, 100, test::tableOne(), batch::DemControls{});
    prep.load(0, loose);
    batch::prepareIsotropic(prep, 4000000);
    return prep.extract(0);
  }();
  return base;
}

template <class Exec>
std::vector<std::array<double, 4>> deformFour(batch::ContactPrecision precision,
                                              const batch::KernelOptions& kernel = {}) {
  batch::DemControls c;
  c.contactPrecision = precision;
  c.kernel = kernel;
  auto b = test::makeBatch<Exec>(4, 100, test::tableOne(), c);
  for (int r = 0; r < 4; ++r)
    b.load(r, preparedHundred());
  b.imposeIncrement(kFourIncrements);
  b.advance(4000000);
  return b.stresses();
}

double largestDifference(const std::vector<std::array<double, 4>>& a,
                         const std::vector<std::array<double, 4>>& b) {
  double worst = 0;
  for (std::size_t r = 0; r < a.size(); ++r)
    for (int c = 0; c < 4; ++c)
      worst = std::max(worst, std::abs(a[r][c] - b[r][c]));
  return worst;
}
} // namespace

// Both tests below compare two runs whose trajectories differ by round-off, amplified by
// the DEM's chaotic dynamics; both end at equilibrium within the same tolerances
// (unbalanced < 1e-4, |sigma - target| < 1e-4 sigma0). Small elastic increments keep the
// contact network, so the equilibria coincide to about the unbalanced-force tolerance
// times the stress: we allow 2e-3 sigma0.
TEST_CASE("fp32 contact geometry agrees with fp64 on the same REVs and increments") {
  // fp32 rounds each branch vector to 6e-8 of its length (overlaps are 1e-3 of it: 6e-5
  // of the normal force), the state and the contact history stay fp64.
  const auto fp64 = deformFour<Host>(batch::ContactPrecision::fp64);
  const auto fp32 = deformFour<Host>(batch::ContactPrecision::fp32);
  const double worst = largestDifference(fp32, fp64);
  MESSAGE("host: largest |sigma_fp32 - sigma_fp64| / sigma0 = " << worst);
  CHECK(worst < 2e-3);
  CHECK(worst > 0); // the fp32 path did run: float branches change the trajectory
}

TEST_CASE("the pair loop (threads over listed pairs) agrees with the disc loop") {
  // The loop meant for Cuda, run on the host: the team scan of the counts, the compact
  // pair list and its decoding, and forces added pair by pair (another summation order
  // than the disc loop's, hence the same tolerance as above).
  const auto discs = deformFour<Host>(batch::ContactPrecision::fp64);
  batch::KernelOptions pairLoop;
  pairLoop.pairLoop = 1;
  const auto pairs = deformFour<Host>(batch::ContactPrecision::fp64, pairLoop);
  const auto pairs32 = deformFour<Host>(batch::ContactPrecision::fp32, pairLoop);
  const double worst = largestDifference(pairs, discs), worst32 = largestDifference(pairs32, discs);
  MESSAGE("host: largest |sigma_pairs - sigma_discs| / sigma0 = " << worst << " (fp64), " << worst32
                                                                  << " (fp32)");
  CHECK(worst < 2e-3);
  CHECK(worst32 < 2e-3);
  CHECK(worst > 0); // the pair loop did run: its summation order changes the trajectory
}

TEST_CASE("the pair loop asked for where disc indices pass 15 bits is an error") {
  // The pair word holds j in 15 bits: a batch sized for REVs of 32769 discs runs the disc
  // loop by itself, and pair_loop=1 there is refused with a message, not ignored.
  batch::DemControls pairLoop;
  pairLoop.kernel.pairLoop = 1;
  auto asked = test::makeBatch<Host>(1, 32769, test::tableOne(), pairLoop);
  auto b = test::makeBatch<Host>(1, 32769, test::tableOne(), batch::DemControls{});
  for (auto* x : {&asked, &b}) {
    x->load(0, preparedHundred());
    x->imposeIncrement({kFourIncrements[0]});
  }
  CHECK_THROWS_WITH_AS(asked.advance(10), doctest::Contains("pair_loop=1"), batch::RevBatchError);
  CHECK(b.advance(10).particleSteps > 0);
}

TEST_CASE("a REV listing more pairs than the compact pair arrays hold runs the disc loop") {
  // One pair per disc of capacity: every REV lists about 3.5 per disc, so the pair loop
  // falls back to the disc loop on the slots for the whole run, with the disc loop's bits.
  const auto discs = deformFour<Host>(batch::ContactPrecision::fp64);
  batch::KernelOptions k;
  k.pairLoop = 1;
  k.pairsPerDisc = 1;
  const auto fallback = deformFour<Host>(batch::ContactPrecision::fp64, k);
  k.pairsPerDisc = 0;
  CHECK_THROWS_WITH_AS(deformFour<Host>(batch::ContactPrecision::fp64, k),
                       doctest::Contains("pairs_per_disc=0"), batch::RevBatchError);
  CHECK(largestDifference(fallback, discs) == 0);
}

#ifdef KOKKOS_ENABLE_CUDA
TEST_CASE("Cuda and the host agree on the same REVs and increments") {
  // The Cuda team sums contact forces with atomics in another order (and, with the pair
  // loop, both discs of a pair by atomics).
  // The Cuda disc sums are fixed-point integers (fixed_forces=0: fp64 atomics),
  // and the contact normal comes from a reciprocal square root: round-off, like the order
  // of the sums, and within the same tolerance.
  const auto cpu = deformFour<Host>(batch::ContactPrecision::fp64);
  for (int fixed : {1, 0})
    for (int pairLoop : {0, 1}) {
      batch::KernelOptions k;
      k.fixedForces = fixed;
      k.pairLoop = pairLoop;
      const auto gpu = deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp64, k);
      const auto gpu32 = deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp32, k);
      const double worst = largestDifference(gpu, cpu), worst32 = largestDifference(gpu32, cpu);
      MESSAGE("fixed-point forces " << fixed << ", pair loop " << pairLoop
                                    << ": largest |sigma_cuda - sigma_host| / sigma0 = " << worst
                                    << " (fp64), " << worst32 << " (fp32 contacts)");
      CHECK(worst < 2e-3);
      CHECK(worst32 < 2e-3);
    }
}

TEST_CASE("Cuda with fixed-point force sums repeats a run bitwise") {
  // Integer sums do not depend on the order of the atomics, and the cell lists are sorted,
  // so the pairs' order and the team reductions are fixed: two runs give the same bits
  // (with fp64 atomics they differ by round-off, amplified by the dynamics), in both
  // contact precisions. (The fixed-point kernel has no warp sums of disc i's share: they
  // were slower there; asking for them is an error.)
  // Also with the REVs in global scratch (REVs too large for shared memory), where the
  // sums are plain 64-bit integers of the same shares: the same values as the split sums
  // in shared memory, so the same bits (a run on an H100 showed no difference).
  batch::KernelOptions fixed;
  fixed.fixedForces = 1;
  for (auto precision : {batch::ContactPrecision::fp64, batch::ContactPrecision::fp32}) {
    const auto first = deformFour<Kokkos::Cuda>(precision, fixed);
    const auto second = deformFour<Kokkos::Cuda>(precision, fixed);
    CHECK(largestDifference(first, second) == 0);
  }
  batch::KernelOptions warp = fixed;
  warp.warpSums = 1;
  CHECK_THROWS_WITH_AS(deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp64, warp),
                       doctest::Contains("fixed_forces=0"), batch::RevBatchError);
  const auto inShared = deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp64, fixed);
  batch::KernelOptions global = fixed;
  global.cudaGlobalScratch = 1;
  const auto inGlobal = deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp64, global);
  const auto inGlobalAgain = deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp64, global);
  CHECK(largestDifference(inGlobal, inGlobalAgain) == 0);
  MESSAGE("global against shared scratch: " << largestDifference(inGlobal, inShared) << " sigma0");
  CHECK(largestDifference(inGlobal, inShared) == 0);
  batch::KernelOptions atomics;
  atomics.fixedForces = 0;
  const auto a = deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp64, atomics);
  const auto b = deformFour<Kokkos::Cuda>(batch::ContactPrecision::fp64, atomics);
  MESSAGE("fp64 atomics: two runs differ by " << largestDifference(a, b) << " sigma0");
  CHECK(largestDifference(a, b) < 2e-3); // the tolerance of the test above, same reason
}
#endif
