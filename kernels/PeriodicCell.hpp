#pragma once
// Geometry of the bi-periodic cell (paper §3, Radjai & Dubois 2011). Particles are stored
// in reduced coordinates s in [0,1)^2; the physical position is x = H s, H = F H0 with the
// cell vectors as the columns of H. Affine motion is carried by H alone; particle velocities
// are the fluctuations about the affine field.
#include "kernels/Mat2.hpp"

#include <type_traits>

namespace femxdem::kernels {

// Nearest periodic image of a reduced-coordinate difference of two wrapped positions
// (so d in (-1, 1)): components in [-1/2, 1/2]. d + 3/2 lies in (1/2, 5/2), so truncating
// it gives the period count + 1 without floor(), which is a library call without SSE4.1
// (two conversions instead of two compares and two conversions). Valid as the physical
// minimum image while the interaction range stays below half the cell's perpendicular
// widths (checked where neighbour lists are built).
template <class Real> KOKKOS_INLINE_FUNCTION Real minimumImageByTruncation(Real d) {
  return d - Real(static_cast<int>(d + Real(1.5)) - 1);
}
// The same by rounding to the nearest integer with the shift c = 1.5 * 2^52 (double; 1.5 *
// 2^23 float): d + c rounds to an integer plus c, so (d + c) - c = rint(d), in two adds
// (the fp64 pipe) instead of a conversion to int and back (Cuda: F2I and I2F, 4 per pair).
// The two differ only within an ulp of |d| = 1/2 (which of the two images at distance
// 1/2 is taken); for the differences that matter, pairs within reach and displacements,
// |d| is far from 1/2 and both give the same bits (tests/dem/test_fixed_point_sum.cpp).
template <class Real> KOKKOS_INLINE_FUNCTION Real minimumImageByShift(Real d) {
  constexpr Real c = std::is_same<Real, float>::value ? Real(12582912.0)          // 1.5 * 2^23
                                                      : Real(6755399441055744.0); // 1.5 * 2^52
  return d - ((d + c) - c); // (IEEE order: no fast-math flag in any build)
}
// Cuda: by the shift; the host backends keep the truncation, as their SIMD passes do
// (kernels/PeriodicCellSimd.hpp: scalar and vector loops give the same bits).
template <class Real> KOKKOS_INLINE_FUNCTION Real minimumImage(Real d) {
#if defined(__CUDA_ARCH__)
  return minimumImageByShift(d);
#else
  return minimumImageByTruncation(d);
#endif
}

// Wrap a reduced coordinate that left [0, 1) by less than one period back into it. The
// DEM step guarantees that: a disc moving a tenth of its radius in one step stops the run
// as diverged before its position is updated.
template <class Real> KOKKOS_INLINE_FUNCTION Real wrapUnit(Real s) {
  s = s - Real(s >= Real(1)) + Real(s < Real(0));
  return s >= Real(1) ? Real(0) : s; // -tiny + 1 can round to exactly 1
}

// Distances between the two pairs of opposite cell edges: area / |h2| and area / |h1|
// (h1, h2 the columns of H). A cell list of n bins along reduced axis 1 has bins of
// physical thickness width1 / n.
template <class Real>
KOKKOS_INLINE_FUNCTION void perpendicularWidths(const Mat2<Real>& H, Real& width1, Real& width2) {
  using Kokkos::Experimental::fabs;
  using Kokkos::Experimental::sqrt;
  const Real area = fabs(H.det());
  width1 = area / sqrt(H.xy * H.xy + H.yy * H.yy);
  width2 = area / sqrt(H.xx * H.xx + H.yx * H.yx);
}

} // namespace femxdem::kernels
