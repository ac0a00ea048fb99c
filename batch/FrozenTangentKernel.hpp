#pragma once
// The frozen-contact elastic tangent of a batch of REVs (docs/design.md, "Tangents of the REV"),
// one team per REV like the DEM kernel. The contact set of the current configuration (touching
// pairs) is frozen and every contact becomes the pair of springs of
// kernels/FrozenContactSprings.hpp. For each of the 4 unit displacement-gradient increments dF =
// e_c (row-major xx, xy, yx, yy) the non-affine particle displacements and rotations x = (u_x, u_y,
// th) that restore equilibrium solve K x = b (b: the out-of-balance generalised forces of the
// affine motion), by a Jacobi-preconditioned matrix-free CG. Then
//   dP_iJ / dF_c = (1/S0) sum_c df_i L_J                              (first Piola-Kirchhoff)
// with L = H0 ds the reference branch vector and S0 = det H0: P = (1/S0) sum f (x) L is the
// Love-Weber stress (eq. 2) pulled back, and K symmetric makes dP/dF major-symmetric.
//
// Rattlers (fewer than 2 contacts) are removed with their contacts, repeatedly, until every
// remaining particle has at least 2 contacts with remaining particles: a disc held by one
// spring relaxes it completely, so its contact carries no incremental force. The uniform
// translation of the remaining particles (the periodic null space) is removed by keeping
// the translational part of every CG direction at zero mean.
#include "batch/DemAdvanceKernel.hpp"
#include "batch/RevBatchData.hpp"
#include "kernels/FrozenContactSprings.hpp"
#include "kernels/PeriodicCell.hpp"

namespace femxdem::batch {

template <class Exec> struct FrozenTangentKernel {
  using Real = double;
  using Mem = typename Exec::memory_space;
  using Views = RevBatchViews<Mem, Real>;
  using Member = typename Kokkos::TeamPolicy<Exec>::member_type;
  using M2 = kernels::Mat2<Real>;
  using Work = Kokkos::View<Real**, Kokkos::LayoutRight, Mem>; // (slot, 3 * particle + dof)
  using IWork = Kokkos::View<int**, Kokkos::LayoutRight, Mem>; // (slot, particle)
  static constexpr bool kSerialTeam = TeamIsOneThread<Exec>::value;

  Views v;
  Kokkos::View<const int*, Mem> revs; // slot -> REV of the batch
  Work x, r, z, p, q, b, dinv;
  IWork active, degree;
  Work dPdF;                         // (slot, 16): dP_a / dF_c at [4 a + c]
  Kokkos::View<int**, Mem> info;     // (slot, 4): CG iterations (max), particles, contacts, failed
  Kokkos::View<Real*, Mem> residual; // largest relative CG residual of the 4 solves
  kernels::FrozenContactSprings<Real> springs;
  Real tolerance;
  int maxIterations;
  int maxNeighbours;
  int maxParticles; // with maxNeighbours: the slot layout of RevBatchViews::slotIndex

  template <class T> KOKKOS_INLINE_FUNCTION static void add(T& dst, T val) {
    if constexpr (kSerialTeam) {
      dst += val;
    } else {
      Kokkos::atomic_add(&dst, val);
    }
  }

  // Calls f(j, nx, ny, Lx, Ly) for every touching pair (i, j), i < j, of disc i with an
  // active listed neighbour j (the caller checks that i is active): (nx, ny) the unit
  // branch i -> j in the current cell H, (Lx, Ly) the branch in the reference cell H0.
  template <class F>
  KOKKOS_INLINE_FUNCTION void contactsOf(int rev, int slot, int i, const M2& H, const M2& H0,
                                         const F& f) const {
    const int count = v.nbCount(rev, i);
    const Real si = v.sx(rev, i), ti = v.sy(rev, i), ri = v.radius(rev, i);
    for (int k = 0; k < count; ++k) {
      const int j = v.nbJ(rev, Views::slotIndex(i, k, maxParticles, maxNeighbours));
      if (!active(slot, j)) continue;
      const Real dsx = kernels::minimumImage(v.sx(rev, j) - si);
      const Real dsy = kernels::minimumImage(v.sy(rev, j) - ti);
      Real lx, ly, Lx, Ly;
      H.apply(dsx, dsy, lx, ly);
      const Real d = Kokkos::Experimental::sqrt(lx * lx + ly * ly);
      if (d - ri - v.radius(rev, j) > Real(0)) continue; // open: not a contact
      H0.apply(dsx, dsy, Lx, Ly);
      f(j, lx / d, ly / d, Lx, Ly);
    }
  }

  // Calls f(i, j, nx, ny, Lx, Ly) for every touching pair i < j with both ends active.
  template <class F>
  KOKKOS_INLINE_FUNCTION void forEachContact(const Member& team, int rev, int slot, int n,
                                             const M2& H, const M2& H0, const F& f) const {
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
      if (!active(slot, i)) return;
      contactsOf(rev, slot, i, H, H0,
                 [&](int j, Real nx, Real ny, Real Lx, Real Ly) { f(i, j, nx, ny, Lx, Ly); });
    });
    team.team_barrier();
  }

  KOKKOS_INLINE_FUNCTION Real dot(const Member& team, int slot, int n, const Work& a,
                                  const Work& c) const {
    Real s = 0;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, 3 * n),
        [&](int k, Real& acc) { acc += a(slot, k) * c(slot, k); }, s);
    return s;
  }

  // Zero-mean translational part over the active particles (removes the periodic
  // translation mode).
  KOKKOS_INLINE_FUNCTION void project(const Member& team, int slot, int n, int nActive,
                                      const Work& a) const {
    Real mx = 0, my = 0;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, n),
        [&](int i, Real& acc) { acc += active(slot, i) ? a(slot, 3 * i) : Real(0); }, mx);
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, n),
        [&](int i, Real& acc) { acc += active(slot, i) ? a(slot, 3 * i + 1) : Real(0); }, my);
    mx /= nActive, my /= nActive;
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
      if (active(slot, i)) a(slot, 3 * i) -= mx, a(slot, 3 * i + 1) -= my;
    });
    team.team_barrier();
  }

  // out = K in (K: the Hessian of the spring energy, symmetric positive semi-definite).
  KOKKOS_INLINE_FUNCTION void apply(const Member& team, int rev, int slot, int n, const M2& H,
                                    const M2& H0, const Work& in, const Work& out) const {
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n), [&](int k) { out(slot, k) = 0; });
    team.team_barrier();
    forEachContact(team, rev, slot, n, H, H0, [&](int i, int j, Real nx, Real ny, Real, Real) {
      const auto f = springs(
          nx, ny, v.radius(rev, i), v.radius(rev, j), in(slot, 3 * j) - in(slot, 3 * i),
          in(slot, 3 * j + 1) - in(slot, 3 * i + 1), in(slot, 3 * i + 2), in(slot, 3 * j + 2));
      // K x = -(generalised forces of the springs stretched by x)
      add(out(slot, 3 * i), f.fjx), add(out(slot, 3 * i + 1), f.fjy);
      add(out(slot, 3 * i + 2), -f.tqi);
      add(out(slot, 3 * j), -f.fjx), add(out(slot, 3 * j + 1), -f.fjy);
      add(out(slot, 3 * j + 2), -f.tqj);
    });
  }

  KOKKOS_INLINE_FUNCTION void operator()(const Member& team) const {
    const int slot = team.league_rank(), rev = revs(slot);
    const int n = v.numParticles(rev);
    const M2 F{v.cellF(rev, 0), v.cellF(rev, 1), v.cellF(rev, 2), v.cellF(rev, 3)};
    const M2 H0{v.cellH0(rev, 0), v.cellH0(rev, 1), v.cellH0(rev, 2), v.cellH0(rev, 3)};
    const M2 H = F * H0;
    const Real S0 = Kokkos::Experimental::fabs(H0.det());

    // Rattlers out, repeatedly.
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) { active(slot, i) = 1; });
    team.team_barrier();
    int nActive = n;
    for (int round = 0; round < n; ++round) {
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) { degree(slot, i) = 0; });
      team.team_barrier();
      forEachContact(team, rev, slot, n, H, H0, [&](int i, int j, Real, Real, Real, Real) {
        add(degree(slot, i), 1), add(degree(slot, j), 1);
      });
      int removed = 0;
      Kokkos::parallel_reduce(
          Kokkos::TeamThreadRange(team, n),
          [&](int i, int& acc) {
            if (active(slot, i) && degree(slot, i) < 2) active(slot, i) = 0, acc += 1;
          },
          removed);
      team.team_barrier();
      nActive -= removed;
      if (removed == 0) break;
    }
    int contacts = 0;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, n),
        [&](int i, int& acc) { acc += active(slot, i) ? degree(slot, i) : 0; }, contacts);
    contacts /= 2;

    // Jacobi preconditioner.
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n), [&](int k) { dinv(slot, k) = 0; });
    team.team_barrier();
    forEachContact(team, rev, slot, n, H, H0, [&](int i, int j, Real nx, Real ny, Real, Real) {
      Real a, c, t;
      springs.diagonal(nx, ny, v.radius(rev, i), a, c, t);
      add(dinv(slot, 3 * i), a), add(dinv(slot, 3 * i + 1), c), add(dinv(slot, 3 * i + 2), t);
      springs.diagonal(nx, ny, v.radius(rev, j), a, c, t);
      add(dinv(slot, 3 * j), a), add(dinv(slot, 3 * j + 1), c), add(dinv(slot, 3 * j + 2), t);
    });
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n), [&](int k) {
      const Real d = dinv(slot, k);
      dinv(slot, k) = active(slot, k / 3) && d > Real(0) ? Real(1) / d : Real(0);
    });
    team.team_barrier();

    int maxIt = 0, failed = 0;
    Real worst = 0;
    for (int c = 0; c < 4; ++c) {
      M2 dF;
      dF[c] = 1;
      // b: generalised forces of the affine motion dF L with the particles held.
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n),
                           [&](int k) { b(slot, k) = 0, x(slot, k) = 0; });
      team.team_barrier();
      forEachContact(
          team, rev, slot, n, H, H0, [&](int i, int j, Real nx, Real ny, Real Lx, Real Ly) {
            Real ax, ay;
            dF.apply(Lx, Ly, ax, ay);
            const auto f = springs(nx, ny, v.radius(rev, i), v.radius(rev, j), ax, ay, 0, 0);
            add(b(slot, 3 * i), -f.fjx), add(b(slot, 3 * i + 1), -f.fjy);
            add(b(slot, 3 * i + 2), f.tqi);
            add(b(slot, 3 * j), f.fjx), add(b(slot, 3 * j + 1), f.fjy);
            add(b(slot, 3 * j + 2), f.tqj);
          });
      // Projected, preconditioned CG on K x = b, x0 = 0.
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n), [&](int k) {
        r(slot, k) = b(slot, k);
        z(slot, k) = dinv(slot, k) * b(slot, k);
      });
      team.team_barrier();
      const Real bb = dot(team, slot, n, b, b);
      int it = 0;
      Real rr = bb;
      if (bb > Real(0) && nActive > 0) {
        project(team, slot, n, nActive, z);
        Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n),
                             [&](int k) { p(slot, k) = z(slot, k); });
        team.team_barrier();
        Real rz = dot(team, slot, n, r, z);
        for (; it < maxIterations && rr > tolerance * tolerance * bb; ++it) {
          apply(team, rev, slot, n, H, H0, p, q);
          const Real pq = dot(team, slot, n, p, q);
          if (!(pq > Real(0))) break; // a mechanism of the frozen network
          const Real alpha = rz / pq;
          Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n), [&](int k) {
            x(slot, k) += alpha * p(slot, k);
            r(slot, k) -= alpha * q(slot, k);
            z(slot, k) = dinv(slot, k) * r(slot, k);
          });
          team.team_barrier();
          project(team, slot, n, nActive, z);
          rr = dot(team, slot, n, r, r);
          const Real rzNew = dot(team, slot, n, r, z);
          const Real beta = rzNew / rz;
          rz = rzNew;
          Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 3 * n),
                               [&](int k) { p(slot, k) = z(slot, k) + beta * p(slot, k); });
          team.team_barrier();
        }
      }
      const Real rel = bb > Real(0) ? Kokkos::Experimental::sqrt(rr / bb) : Real(0);
      if (rel > tolerance) failed = 1;
      worst = rel > worst ? rel : worst;
      maxIt = it > maxIt ? it : maxIt;

      // dP = (1/S0) sum df (x) L with the relaxed motion.
      StepSums<Real> sums;
      Kokkos::parallel_reduce(
          Kokkos::TeamThreadRange(team, n),
          [&](int i, StepSums<Real>& acc) {
            if (!active(slot, i)) return;
            const Real ri = v.radius(rev, i);
            contactsOf(rev, slot, i, H, H0, [&](int j, Real nx, Real ny, Real Lx, Real Ly) {
              Real ax, ay;
              dF.apply(Lx, Ly, ax, ay);
              const auto f =
                  springs(nx, ny, ri, v.radius(rev, j), ax + x(slot, 3 * j) - x(slot, 3 * i),
                          ay + x(slot, 3 * j + 1) - x(slot, 3 * i + 1), x(slot, 3 * i + 2),
                          x(slot, 3 * j + 2));
              acc.s[0] += f.fjx * Lx, acc.s[1] += f.fjx * Ly;
              acc.s[2] += f.fjy * Lx, acc.s[3] += f.fjy * Ly;
            });
          },
          Kokkos::Sum<StepSums<Real>>(sums));
      Kokkos::single(Kokkos::PerTeam(team), [&]() {
        for (int a = 0; a < 4; ++a)
          dPdF(slot, 4 * a + c) = sums.s[a] / S0;
      });
      team.team_barrier();
    }
    Kokkos::single(Kokkos::PerTeam(team), [&]() {
      info(slot, 0) = maxIt, info(slot, 1) = nActive, info(slot, 2) = contacts;
      info(slot, 3) = failed;
      residual(slot) = worst;
    });
  }
};

} // namespace femxdem::batch
