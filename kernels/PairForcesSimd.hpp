#pragma once
// Host SIMD form of the per-pair contact computation of the DEM step (paper §3, DESIGN §2):
// a block of listed pairs (i, j) is evaluated in vector lanes (xsimd, the widest instruction
// set the build enables), then the caller scatters the forces onto the discs in scalar
// code, in the order of the scalar loop. Each lane performs the scalar loop's operations in
// the same order (CohesiveContactLaw, minimumImage, Mat2::apply), so with floating-point
// contraction off (the project's flags) a lane gives the same bits as the scalar code; the
// tests compare the two.
#include "kernels/CohesiveContactLaw.hpp"
#include "kernels/Mat2.hpp"

#include <xsimd/xsimd.hpp>

#include <cstdint>
#include <type_traits>
#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace femxdem::kernels {

// Structure-of-arrays block of pairs. Inputs: the discs i, j and the pair's history; the
// caller pads the block to a multiple of the vector width by repeating a real pair.
template <class Real, int B> struct PairBlock {
  static constexpr int kSize = B;
  alignas(64) std::int64_t i[B], j[B];
  alignas(64) Real ftPrev[B], cohesivePrev[B]; // history: f_t, cohesion flag (0 or 1)
  // Outputs. active: 1 if the pair passed the distance test (d <= r_i + r_j), so the scalar
  // loop adds its (possibly zero) force and counts it, else 0; fjx, fjy: the force on j;
  // ft: the new tangential force (torque r ft on both discs); cohesive: the new flag (0 or
  // 1). The scatter skips pairs with active 0 (a branch measured faster than adding zeros).
  alignas(64) Real active[B], fjx[B], fjy[B], ft[B], fn[B], lx[B], ly[B], cohesive[B];
};

template <class Real> struct DiscArrays { const Real *sx, *sy, *vx, *vy, *omega, *radius; };

// Lanes base[index[l]], with the hardware gather where the build has one (xsimd 8.1 falls
// back to an out-of-line element loop for AVX-512 here: 16 % of the step in a profile).
template <class V>
inline V gatherLanes(const typename V::value_type* base, const std::int64_t* index) {
  using Real = typename V::value_type;
  constexpr int W = static_cast<int>(V::size);
#if defined(__AVX512F__)
  if constexpr (std::is_same<Real, double>::value && W == 8)
    return V(_mm512_i64gather_pd(_mm512_load_si512(index), base, 8));
#endif
#if defined(__AVX2__)
  if constexpr (std::is_same<Real, double>::value && W == 4)
    return V(
        _mm256_i64gather_pd(base, _mm256_load_si256(reinterpret_cast<const __m256i*>(index)), 8));
#endif
  alignas(64) Real lanes[W];
  for (int l = 0; l < W; ++l)
    lanes[l] = base[index[l]];
  return V::load_aligned(lanes);
}

// Evaluates pairs [0, count) of the block, count rounded up to whole vectors (the caller
// has padded it).
template <class Real, int B>
inline void pairForcesSimd(PairBlock<Real, B>& b, int count, const DiscArrays<Real>& p,
                           const Mat2<Real>& H, const Mat2<Real>& Hdot, Real dt,
                           const CohesiveContactLaw<Real>& law) {
  using V = xsimd::batch<Real>;
  constexpr int W = static_cast<int>(V::size);
  static_assert(B % W == 0, "block size must be a multiple of the vector width");
  const V zero(Real(0)), one(Real(1)), half3(Real(1.5));
  const auto minimumImage = [&](const V& d) { return d - (xsimd::trunc(d + half3) - one); };
  for (int q = 0; q < count; q += W) {
    const std::int64_t *ii = b.i + q, *jj = b.j + q;
    const auto gather = [](const Real* base, const std::int64_t* index) {
      return gatherLanes<V>(base, index);
    };
    const V sxi = gather(p.sx, ii), syi = gather(p.sy, ii);
    const V sxj = gather(p.sx, jj), syj = gather(p.sy, jj);
    const V dsx = minimumImage(sxj - sxi), dsy = minimumImage(syj - syi);
    const V lx = V(H.xx) * dsx + V(H.xy) * dsy;
    const V ly = V(H.yx) * dsx + V(H.yy) * dsy;
    const V ri = gather(p.radius, ii), rj = gather(p.radius, jj);
    const V d2 = lx * lx + ly * ly, reach = ri + rj;
    const auto active = !(d2 > reach * reach);
    const V d = xsimd::sqrt(d2);
    const V delta = d - reach;
    const V nx = lx / d, ny = ly / d, tx = -ny, ty = nx;
    const V ax = V(Hdot.xx) * dsx + V(Hdot.xy) * dsy;
    const V ay = V(Hdot.yx) * dsx + V(Hdot.yy) * dsy;
    const V rvx = gather(p.vx, jj) - gather(p.vx, ii) + ax;
    const V rvy = gather(p.vy, jj) - gather(p.vy, ii) + ay;
    const V vt = rvx * tx + rvy * ty - gather(p.omega, ii) * ri - gather(p.omega, jj) * rj;
    // CohesiveContactLaw, lane by lane.
    const auto touching = !(delta > zero);
    const auto cohesive = touching & ((V::load_aligned(b.cohesivePrev + q) != zero) |
                                      xsimd::batch_bool<Real>(law.cohesionOnNewContacts));
    const V fel = V(-law.kn) * delta;
    const V ftTrial = V::load_aligned(b.ftPrev + q) + V(law.kt) * (vt * V(dt));
    const V cap = V(law.mu) * fel;
    V ft =
        xsimd::select(xsimd::abs(ftTrial) > cap, xsimd::select(ftTrial > zero, cap, -cap), ftTrial);
    ft = xsimd::select(touching, ft, zero);
    const V fn = xsimd::select(touching, fel + xsimd::select(cohesive, V(law.fc), zero), zero);
    const V fjx = fn * nx - ft * tx, fjy = fn * ny - ft * ty;
    xsimd::select(active, one, zero).store_aligned(b.active + q);
    xsimd::select(active, ft, zero).store_aligned(b.ft + q);
    xsimd::select(active & cohesive, one, zero).store_aligned(b.cohesive + q);
    fjx.store_aligned(b.fjx + q), fjy.store_aligned(b.fjy + q), fn.store_aligned(b.fn + q);
    lx.store_aligned(b.lx + q), ly.store_aligned(b.ly + q);
  }
}

} // namespace femxdem::kernels
