#pragma once
// Fixed-point sums of contact-force shares (the Cuda DEM kernel's disc sums,
// DemAdvanceKernel::addFixed). A share becomes the integer x = round(value * scale), with
// |x| < 2^48 by the choice of scale; x is split as x = hi * 2^24 + lo with 0 <= lo < 2^24
// (hi = floor(x / 2^24), |hi| <= 2^24), and a disc's lo and hi parts are summed separately
// in the two 32-bit halves of its word by native 32-bit integer atomics (shared-memory
// 64-bit and floating-point atomic adds are compare-and-swap loops on sm_90). No carry
// passes between the halves: 256 lo parts fit in 32 bits, and a disc takes one share per
// listed pair. The hi half adds modulo 2^32, which is exact while the true hi sum stays in
// int32: 128 shares of |hi| <= 2^24 do (their sum lies in [-2^31, 2^31 - 128]). The sum is
// exact and independent of the order.
#include <Kokkos_Core.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace femxdem::kernels {

struct FixedSplit {
  std::uint32_t lo; // x mod 2^24
  std::uint32_t hi; // floor(x / 2^24) as a two's-complement 32-bit word
};

// round(v) as an integer for |v| < 2^51, half to even (as __double2ll_rn, and std::llrint
// in the default rounding mode): v + 1.5 * 2^52 lies in [2^52, 2^53), where the doubles are
// the integers, so its bit pattern minus that of 1.5 * 2^52 is round(v). One fp64 add and
// one 64-bit integer subtraction instead of a conversion (Cuda: F2I.S64.F64, one per
// share, 6 per pair and step in the contact loop). A share is value * scale with scale a
// power of two, so the product is exact and a fused multiply-add gives the same integer.
KOKKOS_INLINE_FUNCTION std::int64_t roundToInt64ByShift(double v) {
  constexpr double c = 6755399441055744.0; // 1.5 * 2^52
  constexpr std::int64_t cBits = 0x4338000000000000;
  const double shifted = v + c;
#if defined(__CUDA_ARCH__)
  return __double_as_longlong(shifted) - cBits;
#else
  std::int64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  return bits - cBits;
#endif
}

KOKKOS_INLINE_FUNCTION FixedSplit splitFixed(std::int64_t x) {
  return {static_cast<std::uint32_t>(x) & 0xFFFFFFu,
          static_cast<std::uint32_t>(static_cast<std::int32_t>(x >> 24))};
}

// splitFixed(roundToInt64ByShift(v)) straight from the two 32-bit words of the shifted
// double y = v + 1.5 * 2^52, whose bits are x + 0x4338000000000000 (x = round(v)): the low
// word of the constant is 0, so x's low word is y's and lo = (y's low word) mod 2^24; and
// hi = x >> 24 = (y's 64 bits >> 24) - 0x4338000000000000 >> 24, whose low 32 bits are a
// funnel shift of y's two words minus 0x38000000 (mod 2^32). On Cuda a shift and an add
// instead of a 64-bit subtraction, a 64-bit shift and the split (measured: 12 + 7 + 6
// instructions per warp and pair).
KOKKOS_INLINE_FUNCTION FixedSplit splitRoundedByShift(double v) {
  const double shifted = v + 6755399441055744.0; // 1.5 * 2^52
#if defined(__CUDA_ARCH__)
  const std::uint32_t low = static_cast<std::uint32_t>(__double2loint(shifted));
  const std::uint32_t high = static_cast<std::uint32_t>(__double2hiint(shifted));
  return {low & 0xFFFFFFu, __funnelshift_l(low, high, 8) - 0x38000000u};
#else
  std::uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  const auto low = static_cast<std::uint32_t>(bits);
  return {low & 0xFFFFFFu, static_cast<std::uint32_t>(bits >> 24) - 0x38000000u};
#endif
}

// The split of -x from that of x = hi * 2^24 + lo: -x = (-hi - 1) * 2^24 + (2^24 - lo), so
// lo' = 2^24 - lo in (0, 2^24] (2^24 where lo = 0) and hi' = ~hi; two integer operations
// instead of a second rounding. A lo' of 2^24 keeps the word's bound: 255 such parts still
// fit the low half's 32 bits, and a disc takes at most 128 shares (the header comment);
// |hi'| <= 2^24 + 1, so 128 hi' parts stay in int32.
KOKKOS_INLINE_FUNCTION FixedSplit negatedSplit(FixedSplit s) {
  return {0x1000000u - s.lo, ~s.hi};
}

// The sum held by a word whose low half summed lo parts and whose high half hi parts.
KOKKOS_INLINE_FUNCTION std::int64_t joinFixed(std::uint64_t word) {
  const std::int64_t hi = static_cast<std::int32_t>(static_cast<std::uint32_t>(word >> 32));
  return hi * (std::int64_t(1) << 24) + static_cast<std::int64_t>(word & 0xFFFFFFFFull);
}

// The power of two that maps [-bound, bound] into (-2^48, 2^48): 2^(48 - e) for
// bound < 2^e. Its inverse is exact, so a sum reads back as sum * (1 / scale).
inline double fixedScaleBelow2To48(double bound) {
  int e = 0;
  std::frexp(bound, &e); // 2^(e-1) <= bound < 2^e
  return std::ldexp(1.0, 48 - e);
}

} // namespace femxdem::kernels
