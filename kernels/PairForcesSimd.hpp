#pragma once
// Host SIMD form of the per-pair contact computation of the DEM step (paper §3; docs/design.md,
// "The REV and its contact law"): a block of listed pairs (i, j) is evaluated in vector lanes
// (xsimd, the widest instruction set the build enables), then the caller scatters the forces onto
// the discs in scalar code, in the order of the scalar loop. Each lane performs the scalar loop's
// operations in the same order (CohesiveContactLaw, minimumImage, Mat2::apply), so with
// floating-point contraction off (the project's flags) a lane gives the same bits as the scalar
// code; the tests compare the two.
#include "kernels/CohesiveContactLaw.hpp"
#include "kernels/Mat2.hpp"
#include "kernels/PeriodicCellSimd.hpp"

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

// The discs' state as records of kDiscRecord values, disc k at rec[kDiscRecord k] = (sx, sy,
// vx, vy, omega, radius, two values never read), 32-byte aligned, copied from the rows before
// a step's pair pass (packDiscRecords): a vector of pairs then loads each disc's record with
// two vector loads and transposes, where it took six gathers per disc (12 per pair, the
// most of the pass in perf annotate). On this machine's Zen 4 cores the loads alone
// (perf/disc_loads.cpp) take 4.9 ns per pair by AVX-512 gathers, 1.2 ns by records.
constexpr int kDiscRecord = 8;
template <class Real> inline void packDiscRecords(const DiscArrays<Real>& p, int n, Real* rec) {
  for (int k = 0; k < n; ++k) {
    Real* r = rec + kDiscRecord * k;
    r[0] = p.sx[k], r[1] = p.sy[k], r[2] = p.vx[k], r[3] = p.vy[k], r[4] = p.omega[k];
    r[5] = p.radius[k];
  }
}

// One side of a vector of pairs: lane l holds disc index[l]'s (sx, sy, vx, vy, omega,
// radius), the values of the records as stored.
template <class V> struct DiscLanes { V sx, sy, vx, vy, omega, radius; };
template <class V>
inline DiscLanes<V> discLanes(const typename V::value_type* rec, const std::int64_t* index) {
  using Real = typename V::value_type;
  constexpr int W = static_cast<int>(V::size);
#if defined(__AVX2__)
#if defined(__AVX512F__)
  constexpr bool eight = W == 8;
#else
  constexpr bool eight = false;
#endif
  if constexpr (std::is_same<Real, double>::value && (W == 4 || eight)) {
    // Four records: (sx, sy, vx, vy) by a 4x4 transpose of their first halves, (omega,
    // radius) by two unpacks of their second halves' low pairs.
    const auto four = [rec](const std::int64_t* ix, __m256d out[6]) {
      const double *r0 = rec + kDiscRecord * ix[0], *r1 = rec + kDiscRecord * ix[1];
      const double *r2 = rec + kDiscRecord * ix[2], *r3 = rec + kDiscRecord * ix[3];
      const __m256d a = _mm256_load_pd(r0), b = _mm256_load_pd(r1);
      const __m256d c = _mm256_load_pd(r2), d = _mm256_load_pd(r3);
      const __m256d ab0 = _mm256_unpacklo_pd(a, b), ab1 = _mm256_unpackhi_pd(a, b);
      const __m256d cd0 = _mm256_unpacklo_pd(c, d), cd1 = _mm256_unpackhi_pd(c, d);
      out[0] = _mm256_permute2f128_pd(ab0, cd0, 0x20);
      out[1] = _mm256_permute2f128_pd(ab1, cd1, 0x20);
      out[2] = _mm256_permute2f128_pd(ab0, cd0, 0x31);
      out[3] = _mm256_permute2f128_pd(ab1, cd1, 0x31);
      const __m256d ac =
          _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(r0 + 4)), _mm_load_pd(r2 + 4), 1);
      const __m256d bd =
          _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(r1 + 4)), _mm_load_pd(r3 + 4), 1);
      out[4] = _mm256_unpacklo_pd(ac, bd), out[5] = _mm256_unpackhi_pd(ac, bd);
    };
    __m256d lo[6];
    four(index, lo);
    if constexpr (W == 4) {
      return {V(lo[0]), V(lo[1]), V(lo[2]), V(lo[3]), V(lo[4]), V(lo[5])};
    } else { // (eight: AVX-512)
#if defined(__AVX512F__)
      __m256d hi[6];
      four(index + 4, hi);
      const auto join = [](__m256d l, __m256d h) {
        return V(_mm512_insertf64x4(_mm512_castpd256_pd512(l), h, 1));
      };
      return {join(lo[0], hi[0]), join(lo[1], hi[1]), join(lo[2], hi[2]),
              join(lo[3], hi[3]), join(lo[4], hi[4]), join(lo[5], hi[5])};
#endif
    }
  }
#endif
  alignas(64) Real lanes[6][W];
  for (int l = 0; l < W; ++l)
    for (int f = 0; f < 6; ++f)
      lanes[f][l] = rec[kDiscRecord * index[l] + f];
  return {V::load_aligned(lanes[0]), V::load_aligned(lanes[1]), V::load_aligned(lanes[2]),
          V::load_aligned(lanes[3]), V::load_aligned(lanes[4]), V::load_aligned(lanes[5])};
}

// CohesiveContactLaw, lane by lane, in the scalar law's operations and order: the
// tangential force ft and the normal force fn (zero where the pair does not touch, delta >
// 0) and the new cohesion flag, from the overlap delta, the tangential velocity vt and the
// pair's history (ftPrev, cohesivePrev 0 or 1).
template <class V> struct LawLanes {
  V ft, fn;
  xsimd::batch_bool<typename V::value_type> cohesive;
};
template <class V>
inline LawLanes<V> contactLawLanes(const V& delta, const V& vt, const V& ftPrev,
                                   const V& cohesivePrev, typename V::value_type dt,
                                   const CohesiveContactLaw<typename V::value_type>& law) {
  using Real = typename V::value_type;
  const V zero(Real(0));
  const auto touching = !(delta > zero);
  const V fel = V(-law.kn) * delta;
  const V ftTrial = ftPrev + V(law.kt) * (vt * V(dt));
  const V cap = V(law.mu) * fel;
  const auto sliding = xsimd::abs(ftTrial) > cap;
  const auto kept = (cohesivePrev != zero) | xsimd::batch_bool<Real>(law.cohesionOnNewContacts);
  const auto cohesive =
      touching & (law.bondBreaksOnSliding && !law.cohesionOnNewContacts ? kept & !sliding : kept);
  const V ft = xsimd::select(sliding, xsimd::select(ftTrial > zero, cap, -cap), ftTrial);
  return {xsimd::select(touching, ft, zero),
          xsimd::select(touching, fel + xsimd::select(cohesive, V(law.fc), zero), zero), cohesive};
}

// Evaluates pairs [0, count) of the block, count rounded up to whole vectors (the caller
// has padded it).
template <class Real, int B>
inline void pairForcesSimd(PairBlock<Real, B>& b, int count, const Real* rec, const Mat2<Real>& H,
                           const Mat2<Real>& Hdot, Real dt, const CohesiveContactLaw<Real>& law) {
  using V = xsimd::batch<Real>;
  constexpr int W = static_cast<int>(V::size);
  static_assert(B % W == 0, "block size must be a multiple of the vector width");
  const V zero(Real(0)), one(Real(1));
  for (int q = 0; q < count; q += W) {
    const DiscLanes<V> di = discLanes<V>(rec, b.i + q), dj = discLanes<V>(rec, b.j + q);
    const V dsx = minimumImageLanes(dj.sx - di.sx), dsy = minimumImageLanes(dj.sy - di.sy);
    const V lx = V(H.xx) * dsx + V(H.xy) * dsy;
    const V ly = V(H.yx) * dsx + V(H.yy) * dsy;
    const V ri = di.radius, rj = dj.radius;
    const V d2 = lx * lx + ly * ly, reach = ri + rj;
    const auto active = !(d2 > reach * reach);
    const V d = xsimd::sqrt(d2);
    const V delta = d - reach;
    const V nx = lx / d, ny = ly / d, tx = -ny, ty = nx;
    const V ax = V(Hdot.xx) * dsx + V(Hdot.xy) * dsy;
    const V ay = V(Hdot.yx) * dsx + V(Hdot.yy) * dsy;
    const V rvx = dj.vx - di.vx + ax;
    const V rvy = dj.vy - di.vy + ay;
    const V vt = rvx * tx + rvy * ty - di.omega * ri - dj.omega * rj;
    const auto [ft, fn, cohesive] = contactLawLanes(delta, vt, V::load_aligned(b.ftPrev + q),
                                                    V::load_aligned(b.cohesivePrev + q), dt, law);
    const V fjx = fn * nx - ft * tx, fjy = fn * ny - ft * ty;
    xsimd::select(active, one, zero).store_aligned(b.active + q);
    xsimd::select(active, ft, zero).store_aligned(b.ft + q);
    xsimd::select(active & cohesive, one, zero).store_aligned(b.cohesive + q);
    fjx.store_aligned(b.fjx + q), fjy.store_aligned(b.fjy + q), fn.store_aligned(b.fn + q);
    lx.store_aligned(b.lx + q), ly.store_aligned(b.ly + q);
  }
}

// Lanes a block's pair count is padded to: whole vectors of the state (Real) and of the
// contact (PairReal) precision.
template <class Real, class PairReal> constexpr int pairBlockLanes() {
  constexpr int w = static_cast<int>(xsimd::batch<Real>::size);
  constexpr int wp = static_cast<int>(xsimd::batch<PairReal>::size);
  return w > wp ? w : wp;
}

// fp32 contacts with a double state (DemAdvanceKernel<Exec, double, float>::pairForce):
// the same pairs, the float operations in float lanes (twice the double lanes), the double
// ones (the position and velocity differences, the contact law with its f_t history) in
// double lanes, in stages over the block through float copies; each value is rounded to
// float where the scalar code converts it, so a lane gives the scalar loop's bits.
template <int B> struct PairScratchFloat {
  alignas(64) double dsx[B], dsy[B], dvx[B], dvy[B], wi[B], wj[B], ri[B], rj[B];
  alignas(64) float dsxF[B], dsyF[B], dvxF[B], dvyF[B], wiF[B], wjF[B], riF[B], rjF[B];
  alignas(64) float deltaF[B], vtF[B], nx[B], ny[B], lxF[B], lyF[B], activeF[B], fnF[B], ftF[B];
  alignas(64) float fjxF[B], fjyF[B];
  alignas(64) double delta[B], vt[B];
};

template <int B>
inline void pairForcesSimd(PairBlock<double, B>& b, PairScratchFloat<B>& s, int count,
                           const double* rec, const Mat2<double>& H, const Mat2<double>& Hdot,
                           double dt, const CohesiveContactLaw<double>& law) {
  using V = xsimd::batch<double>;
  using F = xsimd::batch<float>;
  constexpr int W = static_cast<int>(V::size), WF = static_cast<int>(F::size);
  static_assert(B % W == 0 && B % WF == 0, "block size must be a multiple of the vector widths");
  const auto toFloat = [count](const double* in, float* out) {
    for (int q = 0; q < count; ++q)
      out[q] = static_cast<float>(in[q]);
  };
  const auto toDouble = [count](const float* in, double* out) {
    for (int q = 0; q < count; ++q)
      out[q] = static_cast<double>(in[q]);
  };
  // 1. double lanes: the minimum-image differences of the reduced positions, the velocity
  // differences, the spins and radii of both discs.
  for (int q = 0; q < count; q += W) {
    const DiscLanes<V> di = discLanes<V>(rec, b.i + q), dj = discLanes<V>(rec, b.j + q);
    minimumImageLanes(dj.sx - di.sx).store_aligned(s.dsx + q);
    minimumImageLanes(dj.sy - di.sy).store_aligned(s.dsy + q);
    (dj.vx - di.vx).store_aligned(s.dvx + q), (dj.vy - di.vy).store_aligned(s.dvy + q);
    di.omega.store_aligned(s.wi + q), dj.omega.store_aligned(s.wj + q);
    di.radius.store_aligned(s.ri + q), dj.radius.store_aligned(s.rj + q);
  }
  toFloat(s.dsx, s.dsxF), toFloat(s.dsy, s.dsyF), toFloat(s.dvx, s.dvxF), toFloat(s.dvy, s.dvyF);
  toFloat(s.wi, s.wiF), toFloat(s.wj, s.wjF), toFloat(s.ri, s.riF), toFloat(s.rj, s.rjF);
  // 2. float lanes: branch, distance test, normal, overlap, tangential relative velocity.
  const F hxx(static_cast<float>(H.xx)), hxy(static_cast<float>(H.xy));
  const F hyx(static_cast<float>(H.yx)), hyy(static_cast<float>(H.yy));
  const F gxx(static_cast<float>(Hdot.xx)), gxy(static_cast<float>(Hdot.xy));
  const F gyx(static_cast<float>(Hdot.yx)), gyy(static_cast<float>(Hdot.yy));
  for (int q = 0; q < count; q += WF) {
    const F dsx = F::load_aligned(s.dsxF + q), dsy = F::load_aligned(s.dsyF + q);
    const F lx = hxx * dsx + hxy * dsy, ly = hyx * dsx + hyy * dsy;
    const F ri = F::load_aligned(s.riF + q), rj = F::load_aligned(s.rjF + q);
    const F d2 = lx * lx + ly * ly, reach = ri + rj;
    const auto active = !(d2 > reach * reach);
    const F d = xsimd::sqrt(d2);
    const F nx = lx / d, ny = ly / d, tx = -ny, ty = nx;
    const F ax = gxx * dsx + gxy * dsy, ay = gyx * dsx + gyy * dsy;
    const F rvx = F::load_aligned(s.dvxF + q) + ax, rvy = F::load_aligned(s.dvyF + q) + ay;
    const F vt =
        rvx * tx + rvy * ty - F::load_aligned(s.wiF + q) * ri - F::load_aligned(s.wjF + q) * rj;
    (d - reach).store_aligned(s.deltaF + q), vt.store_aligned(s.vtF + q);
    nx.store_aligned(s.nx + q), ny.store_aligned(s.ny + q);
    lx.store_aligned(s.lxF + q), ly.store_aligned(s.lyF + q);
    xsimd::select(active, F(1.0f), F(0.0f)).store_aligned(s.activeF + q);
  }
  toDouble(s.deltaF, s.delta), toDouble(s.vtF, s.vt);
  toDouble(s.lxF, b.lx), toDouble(s.lyF, b.ly), toDouble(s.activeF, b.active);
  // 3. double lanes: CohesiveContactLaw with the f_t history, as in the fp64 pass.
  {
    const V zero(0.0), one(1.0);
    for (int q = 0; q < count; q += W) {
      const V delta = V::load_aligned(s.delta + q), vt = V::load_aligned(s.vt + q);
      const auto active = V::load_aligned(b.active + q) != zero;
      const auto [ft, fn, cohesive] = contactLawLanes(delta, vt, V::load_aligned(b.ftPrev + q),
                                                      V::load_aligned(b.cohesivePrev + q), dt, law);
      fn.store_aligned(b.fn + q), xsimd::select(active, ft, zero).store_aligned(b.ft + q);
      xsimd::select(active & cohesive, one, zero).store_aligned(b.cohesive + q);
    }
  }
  toFloat(b.fn, s.fnF), toFloat(b.ft, s.ftF);
  // 4. float lanes: the force on j, +fn n - ft t (of an open pair, zero and unused: the
  // scatter skips it).
  for (int q = 0; q < count; q += WF) {
    const F nx = F::load_aligned(s.nx + q), ny = F::load_aligned(s.ny + q), tx = -ny, ty = nx;
    const F fn = F::load_aligned(s.fnF + q), ft = F::load_aligned(s.ftF + q);
    (fn * nx - ft * tx).store_aligned(s.fjxF + q), (fn * ny - ft * ty).store_aligned(s.fjyF + q);
  }
  toDouble(s.fjxF, b.fjx), toDouble(s.fjyF, b.fjy);
}

} // namespace femxdem::kernels
