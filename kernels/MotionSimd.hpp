#pragma once
// Host SIMD form of the DEM step's motion update (leapfrog with Cundall local damping,
// docs/rev-engine.md "Damping"), over discs [begin, end) in vector lanes, the operations of the
// scalar update of batch/DemAdvanceKernel.hpp in the same order (same bits with contraction off).
#include "kernels/Mat2.hpp"
#include "kernels/PeriodicCellSimd.hpp"

#include <xsimd/xsimd.hpp>

namespace femxdem::kernels {

template <class Real> struct DiscMotion {
  Real *sx, *sy, *vx, *vy, *omega, *fx, *fy, *torque;
  const Real *radius, *invMass, *invInertia, *sxBuild, *syBuild;
};

template <class Real> struct MotionFlags {
  bool runaway = false; // a disc moved more than a tenth of its radius in one step
  bool rebuild = false; // a disc moved past the neighbour list's displacement limit
};

// end - begin must be a multiple of the vector width. netForce (when asked) adds
// |f| + |torque| / r of each disc in disc order.
template <class Real>
inline void integrateSimd(const DiscMotion<Real>& p, int begin, int end, Real damping, Real dt,
                          const Mat2<Real>& H, const Mat2<Real>& Hinv, Real dispLimit2,
                          Real* netForce, MotionFlags<Real>& flags) {
  using V = xsimd::batch<Real>;
  constexpr int W = static_cast<int>(V::size);
  const V zero(Real(0)), one(Real(1)), vdt(dt), vdamp(damping);
  const auto sign = [&](const V& x) {
    return xsimd::select(x > zero, one, xsimd::select(x < zero, -one, zero));
  };
  const auto wrapUnit = [&](const V& s) {
    const V w = s - xsimd::select(s >= one, one, zero) + xsimd::select(s < zero, one, zero);
    return xsimd::select(w >= one, zero, w);
  };
  for (int i = begin; i < end; i += W) {
    V Fx = V::load_unaligned(p.fx + i), Fy = V::load_unaligned(p.fy + i);
    V T = V::load_unaligned(p.torque + i);
    zero.store_unaligned(p.fx + i), zero.store_unaligned(p.fy + i);
    zero.store_unaligned(p.torque + i);
    const V ri = V::load_unaligned(p.radius + i);
    if (netForce) {
      alignas(64) Real lanes[W];
      (xsimd::sqrt(Fx * Fx + Fy * Fy) + xsimd::abs(T) / ri).store_aligned(lanes);
      for (int l = 0; l < W; ++l)
        *netForce += lanes[l];
    }
    V vx = V::load_unaligned(p.vx + i), vy = V::load_unaligned(p.vy + i);
    V w = V::load_unaligned(p.omega + i);
    Fx = Fx - vdamp * xsimd::abs(Fx) * sign(vx);
    Fy = Fy - vdamp * xsimd::abs(Fy) * sign(vy);
    T = T - vdamp * xsimd::abs(T) * sign(w);
    vx = vx + Fx * V::load_unaligned(p.invMass + i) * vdt;
    vy = vy + Fy * V::load_unaligned(p.invMass + i) * vdt;
    w = w + T * V::load_unaligned(p.invInertia + i) * vdt;
    vx.store_unaligned(p.vx + i), vy.store_unaligned(p.vy + i), w.store_unaligned(p.omega + i);
    const V step2 = (vx * vx + vy * vy) * vdt * vdt;
    const auto calm = step2 < V(Real(0.01)) * ri * ri; // false for NaN too
    if (!xsimd::all(calm)) flags.runaway = true;
    const V mx0 = vx * vdt, my0 = vy * vdt;
    const V dsx = V(Hinv.xx) * mx0 + V(Hinv.xy) * my0;
    const V dsy = V(Hinv.yx) * mx0 + V(Hinv.yy) * my0;
    const V sx0 = V::load_unaligned(p.sx + i), sy0 = V::load_unaligned(p.sy + i);
    const V sx = xsimd::select(calm, wrapUnit(sx0 + dsx), sx0);
    const V sy = xsimd::select(calm, wrapUnit(sy0 + dsy), sy0);
    sx.store_unaligned(p.sx + i), sy.store_unaligned(p.sy + i);
    const V bx = minimumImageLanes(sx - V::load_unaligned(p.sxBuild + i));
    const V by = minimumImageLanes(sy - V::load_unaligned(p.syBuild + i));
    const V mx = V(H.xx) * bx + V(H.xy) * by, my = V(H.yx) * bx + V(H.yy) * by;
    if (xsimd::any(calm & (mx * mx + my * my > V(dispLimit2)))) flags.rebuild = true;
  }
}

} // namespace femxdem::kernels
