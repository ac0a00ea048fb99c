// The fixed-point arithmetic of the Cuda disc sums (kernels/FixedPointSum.hpp), on the host:
// the split, the two 32-bit sums with their wrap-around, and the join must give the exact
// 64-bit sum of the shares in any order. Integers: exact equality is the only right test.
#include "kernels/FixedPointSum.hpp"
#include "kernels/PeriodicCell.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

using namespace femxdem::kernels;

namespace {
// What the kernel's two red.shared.add.u32 do to a disc's word: add lo into the low half
// and hi into the high half, each modulo 2^32, no carry between them.
std::uint64_t sumLikeTheKernel(const std::vector<std::int64_t>& shares) {
  std::uint32_t lo = 0, hi = 0;
  for (std::int64_t x : shares) {
    const FixedSplit s = splitFixed(x);
    lo += s.lo, hi += s.hi;
  }
  return (static_cast<std::uint64_t>(hi) << 32) | lo;
}
std::int64_t exactSum(const std::vector<std::int64_t>& shares) {
  std::int64_t s = 0;
  for (std::int64_t x : shares)
    s += x;
  return s;
}
constexpr std::int64_t k2To48 = std::int64_t(1) << 48;
} // namespace

TEST_CASE("a fixed-point share splits into lo + hi * 2^24 and joins back exactly") {
  for (std::int64_t x :
       {std::int64_t(0), std::int64_t(1), std::int64_t(-1), std::int64_t(1) << 24,
        -(std::int64_t(1) << 24), (std::int64_t(1) << 24) - 1, k2To48 - 1, -(k2To48 - 1),
        std::int64_t(123456789012345), -std::int64_t(98765432101)}) {
    const FixedSplit s = splitFixed(x);
    CHECK(s.lo < (1u << 24));
    CHECK(joinFixed((static_cast<std::uint64_t>(s.hi) << 32) | s.lo) == x);
  }
}

TEST_CASE("128 shares near the bound sum exactly, in any order") {
  // A disc's sum holds one share per listed pair (a few dozen); 128 shares of magnitude up
  // to 2^48 - 1 is the most RevBatch::advance's scale allows for (2^55).
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> share(-(k2To48 - 1), k2To48 - 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::int64_t> shares(1 + trial % 128);
    for (auto& x : shares)
      x = trial % 3 == 0 ? (trial % 2 ? k2To48 - 1 : -(k2To48 - 1)) : share(rng);
    const std::int64_t exact = exactSum(shares);
    CHECK(joinFixed(sumLikeTheKernel(shares)) == exact);
    std::shuffle(shares.begin(), shares.end(), rng);
    CHECK(joinFixed(sumLikeTheKernel(shares)) == exact);
  }
}

TEST_CASE("the scale maps the bound below 2^48 and has an exact inverse") {
  for (double bound : {1e-9, 0.75, 1.0, 2.0, 3.0, 4.0e3, 1.0e12}) {
    const double scale = fixedScaleBelow2To48(bound);
    CHECK(bound * scale < 0x1p48);
    CHECK(bound * scale >= 0x1p47); // the resolution is not wasted: within a factor 2
    CHECK((1 / scale) * scale == 1.0);
  }
}

TEST_CASE("the shift rounds a share as the conversion does, ties to even") {
  // The kernel's shares are value * scale with |value * scale| < 2^48 (the bound); the
  // shift is exact up to 2^51. std::llrint rounds half to even in the default mode, as
  // __double2ll_rn does on the GPU.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> wide(-0x1p48, 0x1p48), narrow(-4.0, 4.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const double v = trial % 2 ? wide(rng) : narrow(rng);
    CHECK(roundToInt64ByShift(v) == std::llrint(v));
  }
  for (double v : {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0x1p48 - 0.5, -(0x1p48 - 0.5),
                   0x1p48 - 1, -(0x1p48 - 1), 0x1p51 - 1, -(0x1p51 - 1), 1e-300, -1e-300,
                   0.49999999999999994, -0.49999999999999994}) {
    CHECK(roundToInt64ByShift(v) == std::llrint(v));
  }
  // The split taken straight from the shifted double's words (the kernel's addFixed).
  for (int trial = 0; trial < 20000; ++trial) {
    const double v = trial % 3 == 0 ? (trial % 2 ? 0x1p48 - 1 : -(0x1p48 - 1))
                                    : (trial % 2 ? wide(rng) : narrow(rng));
    const FixedSplit a = splitRoundedByShift(v), b = splitFixed(std::llrint(v));
    CHECK(a.lo == b.lo);
    CHECK(a.hi == b.hi);
  }
  CHECK(roundToInt64ByShift(2.5) == 2); // ties to even, not away from zero
  CHECK(roundToInt64ByShift(-3.5) == -4);
}

TEST_CASE("a negated split is the split of the negative share, also in the sums") {
  // The Cuda pair loop adds negatedSplit of j's share to i (addPairFixed) instead of a
  // second rounding: its join must be -x exactly, and 128 such parts (lo' up to 2^24) must
  // still sum exactly next to plain ones. Integers: exact equality.
  std::mt19937_64 rng(13);
  std::uniform_int_distribution<std::int64_t> share(-(k2To48 - 1), k2To48 - 1);
  for (std::int64_t x : {std::int64_t(0), std::int64_t(1), std::int64_t(-1), std::int64_t(1) << 24,
                         -(std::int64_t(1) << 24), k2To48 - 1, -(k2To48 - 1)}) {
    const FixedSplit n = negatedSplit(splitFixed(x));
    CHECK(n.lo <= (1u << 24));
    CHECK(joinFixed((static_cast<std::uint64_t>(n.hi) << 32) | n.lo) == -x);
  }
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::int64_t> shares(1 + trial % 128);
    std::uint32_t lo = 0, hi = 0;
    std::int64_t exact = 0;
    for (std::size_t k = 0; k < shares.size(); ++k) {
      // every lo part 0 in a third of the trials: the largest lo' (2^24) each time
      const std::int64_t x =
          trial % 3 == 0 ? (share(rng) >> 24) * (std::int64_t(1) << 24) : share(rng);
      const FixedSplit s = (trial + k) % 2 ? negatedSplit(splitFixed(x)) : splitFixed(x);
      exact += (trial + k) % 2 ? -x : x;
      lo += s.lo, hi += s.hi;
    }
    CHECK(joinFixed((static_cast<std::uint64_t>(hi) << 32) | lo) == exact);
  }
  // From the shifted double, as the kernel takes it: round(-v) = -round(v), ties to even.
  for (double v : {0.5, 1.5, 2.5, -2.5, 12345.5, 0x1p48 - 1, -(0x1p48 - 1), 3.25}) {
    const FixedSplit a = negatedSplit(splitRoundedByShift(v)), b = splitFixed(std::llrint(-v));
    CHECK(joinFixed((static_cast<std::uint64_t>(a.hi) << 32) | a.lo) ==
          joinFixed((static_cast<std::uint64_t>(b.hi) << 32) | b.lo));
  }
}

TEST_CASE("the minimum image by the shift gives the truncation's bits away from 1/2") {
  // Differences of two wrapped reduced coordinates lie in (-1, 1). Pairs within reach and
  // per-step displacements are far from |d| = 1/2 (a cell is wider than twice the reach,
  // RevBatch checks it); there the two must agree bitwise, and everywhere both must be a
  // nearest image, |result| <= 1/2, differing from d by an integer.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const double x = trial < 10 ? std::nextafter(1.0, 0.0) * (trial % 2 ? 1 : -1) : d(rng);
    const double shift = minimumImageByShift(x), trunc = minimumImageByTruncation(x);
    CHECK(std::fabs(shift) <= 0.5);
    CHECK(std::fabs(trunc) <= 0.5);
    CHECK(x - shift == std::round(x - shift));
    // (the truncation's d + 1.5 rounds up to the next integer only within an ulp of 2,
    // 4.4e-16, of |d| = 1/2; 1e-9 keeps the comparison far from that)
    if (std::fabs(std::fabs(x) - 0.5) > 1e-9) CHECK(shift == trunc);
  }
  const float xf = 0.75f; // the float shift (fp32 contacts take double differences, but
                          // the function is a template)
  CHECK(minimumImageByShift(xf) == -0.25f);
}
