#pragma once
// Hand-built REV states and small helpers shared by the DEM tests.
#include "batch/RevBatch.hpp"
#include "batch/RevPreparation.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

// Every execution space the build enables, for the physics cases that must hold on each:
// TEST_CASE_TEMPLATE("...", Exec, FEMXDEM_BACKENDS). The host build runs such a case on
// Serial and OpenMP, the Cuda build (ctest --preset cuda) on Serial and Cuda, so that one
// test file checks the GPU path with the same physics and the same tolerances. Each case
// carries the backend in its name: "...<OpenMP>".
#ifndef KOKKOS_ENABLE_SERIAL
#error "the DEM tests need Kokkos' Serial backend (every femxdem build enables it)"
#endif
#ifdef KOKKOS_ENABLE_OPENMP
#define FEMXDEM_BACKEND_OPENMP , Kokkos::OpenMP
#else
#define FEMXDEM_BACKEND_OPENMP
#endif
#ifdef KOKKOS_ENABLE_CUDA
#define FEMXDEM_BACKEND_CUDA , Kokkos::Cuda
#else
#define FEMXDEM_BACKEND_CUDA
#endif
#define FEMXDEM_BACKENDS Kokkos::Serial FEMXDEM_BACKEND_OPENMP FEMXDEM_BACKEND_CUDA

TYPE_TO_STRING_AS("Serial", Kokkos::Serial);
#ifdef KOKKOS_ENABLE_OPENMP
TYPE_TO_STRING_AS("OpenMP", Kokkos::OpenMP);
#endif
#ifdef KOKKOS_ENABLE_CUDA
TYPE_TO_STRING_AS("Cuda", Kokkos::Cuda);
#endif

namespace femxdem::test {

constexpr double kPi = 3.14159265358979323846;

// Table 1 parameters with sigma0 = 1, a = 1: k_n = k_t = 1000, mu = 0.5, f_c = -1.
inline batch::RevParams tableOne() {
  return batch::RevParams{};
}

inline batch::RevState handState(const batch::RevParams& p, std::array<double, 4> H,
                                 std::vector<double> x, std::vector<double> y,
                                 std::vector<double> r) {
  batch::RevState s;
  s.params = p;
  s.H = H, s.H0 = H, s.F = {1, 0, 0, 1};
  s.x = std::move(x), s.y = std::move(y), s.r = std::move(r);
  const std::size_t n = s.r.size();
  s.vx.assign(n, 0), s.vy.assign(n, 0), s.omega.assign(n, 0);
  return s;
}

inline double mass(const batch::RevParams& p, double r) {
  return p.density * kPi * r * r;
}

// Controls for hand tests: no damping, so that one step is plain leapfrog.
inline batch::DemControls undamped() {
  batch::DemControls c;
  c.localDamping = 0;
  return c;
}

template <class Exec>
batch::RevBatch<Exec> makeBatch(int revs, int maxParticles, const batch::RevParams& p,
                                const batch::DemControls& c) {
  typename batch::RevBatch<Exec>::Config cfg;
  cfg.numRevs = revs;
  cfg.maxParticles = maxParticles;
  cfg.params = p;
  cfg.controls = c;
  return batch::RevBatch<Exec>(cfg);
}

// Kinetic energy (translation + rotation) and elastic energy of the normal springs.
inline double totalEnergy(const batch::RevState& s) {
  double e = 0;
  for (int i = 0; i < s.numParticles(); ++i) {
    const double m = mass(s.params, s.r[i]);
    e += 0.5 * m * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) +
         0.5 * (0.5 * m * s.r[i] * s.r[i]) * s.omega[i] * s.omega[i];
  }
  const double kn = s.params.kn();
  for (std::size_t c = 0; c < s.ci.size(); ++c) {
    const double fel = s.fn[c] - (s.cohesive[c] ? s.params.fc() : 0.0);
    e += 0.5 * fel * fel / kn + 0.5 * s.ft[c] * s.ft[c] / s.params.kt();
  }
  return e;
}

} // namespace femxdem::test
