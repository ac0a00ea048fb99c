#pragma once
// Host SIMD forms of kernels/PeriodicCell.hpp, for the host passes (PairForcesSimd.hpp,
// MotionSimd.hpp): the same operations in vector lanes, so scalar and vector loops give
// the same bits.
#include <xsimd/xsimd.hpp>

namespace femxdem::kernels {

// minimumImageByTruncation (the host's minimumImage) in lanes.
template <class V> inline V minimumImageLanes(const V& d) {
  using Real = typename V::value_type;
  return d - (xsimd::trunc(d + V(Real(1.5))) - V(Real(1)));
}

} // namespace femxdem::kernels
