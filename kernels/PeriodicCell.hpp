#pragma once
// Geometry of the bi-periodic cell (paper §3, Radjai & Dubois 2011). Particles are stored
// in reduced coordinates s in [0,1)^2; the physical position is x = H s, H = F H0 with the
// cell vectors as the columns of H. Affine motion is carried by H alone; particle velocities
// are the fluctuations about the affine field.
#include "kernels/Mat2.hpp"

namespace femxdem::kernels {

// Nearest periodic image of a reduced-coordinate difference of two wrapped positions
// (so d in (-1, 1)): components in [-1/2, 1/2]. d + 3/2 lies in (1/2, 5/2), so truncating
// it gives the period count + 1 without floor(), which is a library call without SSE4.1
// (two conversions instead of two compares and two conversions). Valid as the physical
// minimum image while the interaction range stays below half the cell's perpendicular
// widths (checked where neighbour lists are built).
template <class Real> KOKKOS_INLINE_FUNCTION Real minimumImage(Real d) {
  return d - Real(static_cast<int>(d + Real(1.5)) - 1);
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
