#pragma once
// 2x2 tensors for the bi-periodic cell: H (cell vectors as columns), F, the stress.
// Component order everywhere in femxdem: row-major (xx, xy, yx, yy).
#include <Kokkos_Core.hpp>

namespace femxdem::kernels {

template <class Real> struct Mat2 {
  Real xx{0}, xy{0}, yx{0}, yy{0};

  KOKKOS_INLINE_FUNCTION static Mat2 identity() { return {Real(1), Real(0), Real(0), Real(1)}; }
  KOKKOS_INLINE_FUNCTION Real det() const { return xx * yy - xy * yx; }
  KOKKOS_INLINE_FUNCTION Mat2 inverse() const {
    const Real inv = Real(1) / det();
    return {yy * inv, -xy * inv, -yx * inv, xx * inv};
  }
  KOKKOS_INLINE_FUNCTION Mat2 operator*(const Mat2& b) const {
    return {xx * b.xx + xy * b.yx, xx * b.xy + xy * b.yy, yx * b.xx + yy * b.yx,
            yx * b.xy + yy * b.yy};
  }
  KOKKOS_INLINE_FUNCTION Mat2 operator+(const Mat2& b) const {
    return {xx + b.xx, xy + b.xy, yx + b.yx, yy + b.yy};
  }
  KOKKOS_INLINE_FUNCTION Mat2 operator-(const Mat2& b) const {
    return {xx - b.xx, xy - b.xy, yx - b.yx, yy - b.yy};
  }
  KOKKOS_INLINE_FUNCTION Mat2 operator*(Real s) const { return {xx * s, xy * s, yx * s, yy * s}; }
  // y = M x
  KOKKOS_INLINE_FUNCTION void apply(Real x, Real y, Real& ox, Real& oy) const {
    ox = xx * x + xy * y;
    oy = yx * x + yy * y;
  }
  KOKKOS_INLINE_FUNCTION Real frobenius() const {
    return Kokkos::Experimental::sqrt(xx * xx + xy * xy + yx * yx + yy * yy);
  }
  KOKKOS_INLINE_FUNCTION Real operator[](int c) const {
    return c == 0 ? xx : (c == 1 ? xy : (c == 2 ? yx : yy));
  }
  KOKKOS_INLINE_FUNCTION Real& operator[](int c) {
    return c == 0 ? xx : (c == 1 ? xy : (c == 2 ? yx : yy));
  }
};

} // namespace femxdem::kernels
