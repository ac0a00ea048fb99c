// The host SIMD contact pass's disc records (kernels/PairForcesSimd.hpp): compiled with the
// DEM kernels' instruction set (femxdem_native), so that the vector paths the batch library
// runs are the ones checked here.
#if !defined(__CUDACC__)
#include "kernels/PairForcesSimd.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <random>
#include <vector>

using namespace femxdem;

namespace {
// discLanes against the rows it was packed from, for random disc indices (runs of one
// index included, as a block's pairs of one disc have): every lane must hold its disc's
// six values exactly (a copy, no arithmetic).
template <class V> void checkDiscLanes() {
  using Real = typename V::value_type;
  constexpr int W = static_cast<int>(V::size), n = 37;
  std::vector<Real> store(kernels::kDiscRecord * n + 16);
  Real* rec = reinterpret_cast<Real*>((reinterpret_cast<std::uintptr_t>(store.data()) + 63) &
                                      ~std::uintptr_t(63));
  std::vector<Real> rows(6 * n);
  for (int k = 0; k < 6 * n; ++k)
    rows[k] = Real(1 + k) / Real(7); // distinct values
  const kernels::DiscArrays<Real> rowsOf{&rows[0],     &rows[n],     &rows[2 * n],
                                         &rows[3 * n], &rows[4 * n], &rows[5 * n]};
  kernels::packDiscRecords(rowsOf, n, rec);
  std::mt19937 g(3);
  for (int trial = 0; trial < 50; ++trial) {
    alignas(64) std::int64_t index[W];
    for (int l = 0; l < W; ++l)
      index[l] = trial % 5 == 0 && l > 0 ? index[l - 1] : static_cast<std::int64_t>(g() % n);
    const auto d = kernels::discLanes<V>(rec, index);
    alignas(64) Real lanes[6][W];
    d.sx.store_aligned(lanes[0]), d.sy.store_aligned(lanes[1]), d.vx.store_aligned(lanes[2]);
    d.vy.store_aligned(lanes[3]), d.omega.store_aligned(lanes[4]);
    d.radius.store_aligned(lanes[5]);
    for (int f = 0; f < 6; ++f)
      for (int l = 0; l < W; ++l)
        CHECK(lanes[f][l] == rows[f * n + index[l]]);
  }
}
} // namespace

TEST_CASE("the host SIMD pass's disc records load every lane's disc") {
  // The build's double width (8 with AVX-512: two four-record transposes joined), four
  // lanes where AVX2 is there, and float (the element loop the other widths take).
  MESSAGE("double lanes: " << xsimd::batch<double>::size);
  checkDiscLanes<xsimd::batch<double>>();
#if XSIMD_WITH_AVX2
  checkDiscLanes<xsimd::batch<double, xsimd::avx2>>();
#endif
  checkDiscLanes<xsimd::batch<float>>();
}
#endif
