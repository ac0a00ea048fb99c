// Microbenchmark behind the host SIMD pass's disc records (docs/performance.md, "Disc
// records instead of gathers"): the cost of loading the six fields (sx, sy, vx, vy, omega,
// radius) of both discs of each listed pair into 8 double lanes, nothing else, for a
// 400-disc REV's worth of pairs (816, two per disc, partners within 30 discs, all in L1).
// The records variant is the pass's own code (kernels::packDiscRecords, discLanes); the
// others are the alternatives it was chosen from. Each variant sums j - i of every field,
// so that the loads cannot be dropped; all five sums must agree (exit 1 if not).
//   build/release/perf/disc_loads [rounds = 5] [sweeps = 20000]
// Needs AVX-512 with -march=native (the development machine's Zen 4 cores); elsewhere it
// says so and exits 77 (CTest: skipped).
#include "kernels/PairForcesSimd.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace kernels = femxdem::kernels;

#if defined(__AVX512F__)
namespace {
constexpr int kDiscs = 400, kPairs = 816;
int sweeps = 20000;
alignas(64) double rows[6][kDiscs]; // the REV's rows (structure of arrays)
alignas(64) double records[kDiscs][kernels::kDiscRecord];
alignas(64) std::int64_t pairI[kPairs], pairJ[kPairs];

// Eight whole records (8 x 8 doubles) transposed in three stages of two-source permutes.
void eightRecords(const std::int64_t* ix, __m512d out[8]) {
  __m512d r[8], t[8], u[8];
  for (int l = 0; l < 8; ++l)
    r[l] = _mm512_load_pd(records[ix[l]]);
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = _mm512_unpacklo_pd(r[2 * k], r[2 * k + 1]);
    t[2 * k + 1] = _mm512_unpackhi_pd(r[2 * k], r[2 * k + 1]);
  }
  const __m512i p0 = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i p1 = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  for (int k = 0; k < 2; ++k)
    for (int h = 0; h < 2; ++h) {
      u[4 * k + h] = _mm512_permutex2var_pd(t[4 * k + h], p0, t[4 * k + 2 + h]);
      u[4 * k + 2 + h] = _mm512_permutex2var_pd(t[4 * k + h], p1, t[4 * k + 2 + h]);
    }
  const __m512i q0 = _mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0);
  const __m512i q1 = _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4);
  for (int h = 0; h < 4; ++h) {
    out[h] = _mm512_permutex2var_pd(u[h], q0, u[4 + h]);
    out[4 + h] = _mm512_permutex2var_pd(u[h], q1, u[4 + h]);
  }
}

double total(const __m512d acc[6]) {
  double s = 0;
  for (int f = 0; f < 6; ++f)
    s += _mm512_reduce_add_pd(acc[f]);
  return s;
}

// Nanoseconds per pair of one variant, whose loop body loads the 8 pairs from q on.
template <class Body> double nsPerPair(Body body, double& sum) {
  __m512d acc[6] = {};
  const auto t0 = std::chrono::steady_clock::now();
  for (int sweep = 0; sweep < sweeps; ++sweep)
    for (int q = 0; q < kPairs; q += 8)
      body(q, acc);
  const auto t1 = std::chrono::steady_clock::now();
  sum = total(acc);
  return std::chrono::duration<double>(t1 - t0).count() / (double(sweeps) * kPairs) * 1e9;
}
} // namespace
#endif

int main(int argc, char** argv) {
#if !defined(__AVX512F__)
  (void)argc, (void)argv;
  std::printf("disc_loads needs AVX-512 (a build with -march=native on such a CPU)\n");
  return 77;
#else
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 5;
  if (argc > 2) sweeps = std::atoi(argv[2]);
  std::mt19937 g(1);
  for (int f = 0; f < 6; ++f)
    for (int k = 0; k < kDiscs; ++k)
      rows[f][k] = g() * 1e-9;
  kernels::packDiscRecords(
      kernels::DiscArrays<double>{rows[0], rows[1], rows[2], rows[3], rows[4], rows[5]}, kDiscs,
      &records[0][0]);
  int p = 0;
  for (int i = 0; i < kDiscs && p < kPairs; ++i)
    for (int c = 0; c < 2 && p < kPairs; ++c, ++p)
      pairI[p] = i, pairJ[p] = (i + 1 + g() % 30) % kDiscs;
  for (; p < kPairs; ++p)
    pairI[p] = kDiscs - 1, pairJ[p] = 0;
  const auto add = [](__m512d& a, __m512d j, __m512d i) {
    a = _mm512_add_pd(a, _mm512_sub_pd(j, i));
  };
  for (int round = 0; round < rounds; ++round) {
    double s[5];
    const double gather8 = nsPerPair(
        [&](int q, __m512d acc[6]) {
          const __m512i ii = _mm512_load_si512(pairI + q), jj = _mm512_load_si512(pairJ + q);
          for (int f = 0; f < 6; ++f)
            add(acc[f], _mm512_i64gather_pd(jj, rows[f], 8), _mm512_i64gather_pd(ii, rows[f], 8));
        },
        s[0]);
    const double gather4 = nsPerPair(
        [&](int q, __m512d acc[6]) {
          for (int f = 0; f < 6; ++f) {
            __m256d lane[2][2];
            for (int h = 0; h < 2; ++h) {
              const __m256i ii =
                  _mm256_load_si256(reinterpret_cast<const __m256i*>(pairI + q + 4 * h));
              const __m256i jj =
                  _mm256_load_si256(reinterpret_cast<const __m256i*>(pairJ + q + 4 * h));
              lane[0][h] = _mm256_i64gather_pd(rows[f], ii, 8);
              lane[1][h] = _mm256_i64gather_pd(rows[f], jj, 8);
            }
            add(acc[f], _mm512_insertf64x4(_mm512_castpd256_pd512(lane[1][0]), lane[1][1], 1),
                _mm512_insertf64x4(_mm512_castpd256_pd512(lane[0][0]), lane[0][1], 1));
          }
        },
        s[1]);
    const double stack = nsPerPair(
        [&](int q, __m512d acc[6]) {
          for (int f = 0; f < 6; ++f) {
            alignas(64) double li[8], lj[8];
            for (int l = 0; l < 8; ++l)
              li[l] = rows[f][pairI[q + l]], lj[l] = rows[f][pairJ[q + l]];
            add(acc[f], _mm512_load_pd(lj), _mm512_load_pd(li));
          }
        },
        s[2]);
    const double eight = nsPerPair(
        [&](int q, __m512d acc[6]) {
          __m512d ri[8], rj[8];
          eightRecords(pairI + q, ri), eightRecords(pairJ + q, rj);
          for (int f = 0; f < 6; ++f)
            add(acc[f], rj[f], ri[f]);
        },
        s[3]);
    const double four = nsPerPair(
        [&](int q, __m512d acc[6]) {
          using V = xsimd::batch<double>;
          const auto di = kernels::discLanes<V>(&records[0][0], pairI + q);
          const auto dj = kernels::discLanes<V>(&records[0][0], pairJ + q);
          const V* vi[6] = {&di.sx, &di.sy, &di.vx, &di.vy, &di.omega, &di.radius};
          const V* vj[6] = {&dj.sx, &dj.sy, &dj.vx, &dj.vy, &dj.omega, &dj.radius};
          for (int f = 0; f < 6; ++f)
            add(acc[f], *vj[f], *vi[f]);
        },
        s[4]);
    const bool same = s[0] == s[1] && s[0] == s[2] && s[0] == s[3] && s[0] == s[4];
    std::printf("ns per pair: 8-lane gathers %.2f | 4-lane gathers %.2f | scalar loads %.2f | "
                "8x8 record transpose %.2f | two 4-record transposes %.2f | sums %s\n",
                gather8, gather4, stack, eight, four, same ? "agree" : "DIFFER");
    if (!same) return 1;
  }
  return 0;
#endif
}
