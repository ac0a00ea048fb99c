#include "batch/RevTangent.hpp"

#include "batch/LaunchCheck.hpp"

#include "batch/FrozenTangentKernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace femxdem::batch {

double perturbation(const NumericalTangentOptions& o, const std::array<double, 4>& h) {
  if (o.epsilon > 0) return o.epsilon;
  double largest = 0;
  for (double x : h)
    largest = std::max(largest, std::abs(x));
  return std::max(o.epsRelative * largest, o.epsFloor);
}

template <class ExecSpace>
NumericalTangentResult numericalTangent(RevBatch<ExecSpace>& batch, const TangentLayout& layout,
                                        const std::vector<std::array<double, 4>>& h,
                                        const NumericalTangentOptions& o) {
  if (batch.size() != layout.numRevs()) {
    std::ostringstream m;
    m << "numericalTangent: the batch has " << batch.size() << " REVs, the layout needs "
      << layout.numRevs() << " (" << layout.points << " points x " << layout.stride() << ")";
    throw RevBatchError(m.str());
  }
  if (static_cast<int>(h.size()) != layout.points)
    throw RevBatchError("numericalTangent: one increment per Gauss point is needed");
  if (!(o.epsilon >= 0) || !(o.epsRelative >= 0) || !(o.epsFloor > 0))
    throw RevBatchError("numericalTangent: epsilon options must be >= 0 (epsFloor > 0)");
  if (!o.epsilonPerPoint.empty() &&
      (static_cast<int>(o.epsilonPerPoint.size()) != layout.points ||
       !std::all_of(o.epsilonPerPoint.begin(), o.epsilonPerPoint.end(),
                    [](double e) { return e > 0 && std::isfinite(e); })))
    throw RevBatchError("numericalTangent: epsilonPerPoint needs one positive eps per point");
  Kokkos::Profiling::pushRegion("femxdem::numericalTangent");
  NumericalTangentResult out;
  out.epsilon.resize(layout.points);
  std::vector<int> src, dst;
  std::vector<RevLoading> loading(layout.numRevs());
  const int signs = layout.differences == Differences::Central ? 2 : 1;
  for (int g = 0; g < layout.points; ++g) {
    const double eps = o.epsilonPerPoint.empty() ? perturbation(o, h[g]) : o.epsilonPerPoint[g];
    out.epsilon[g] = eps;
    if (!o.baseHoldsTrial) loading[layout.base(g)].dF = h[g]; // else: at rest, left alone
    for (int b = 0; b < 4; ++b)
      for (int s = 0; s < signs; ++s) {
        const int sign = s == 0 ? 1 : -1, slot = layout.perturbed(g, b, sign);
        src.push_back(layout.base(g)), dst.push_back(slot);
        loading[slot].dF = h[g];
        loading[slot].dF[b] += sign * eps;
      }
  }
  if (o.baseHoldsTrial) {
    const auto phase = batch.phases();
    for (int g = 0; g < layout.points; ++g)
      if (phase[layout.base(g)] != 0) {
        Kokkos::Profiling::popRegion();
        throw RevBatchError("numericalTangent: base REV " + std::to_string(layout.base(g)) +
                            " is not at rest in its trial state (baseHoldsTrial)");
      }
    batch.replicateCommitted(src, dst);
  } else
    batch.replicate(src, dst);
  batch.impose(loading);
  out.report = batch.advance(o.maxStepsPerRev, o.unjammed);
  if (out.report.notConverged) {
    Kokkos::Profiling::popRegion();
    std::ostringstream m;
    m << "numericalTangent: " << out.report.notConverged << " REVs (base or perturbed) did not "
      << "reach equilibrium within " << o.maxStepsPerRev << " steps";
    throw RevBatchError(m.str());
  }
  const auto st = batch.stresses();
  out.stress.resize(layout.points);
  out.tangent.resize(layout.points);
  for (int g = 0; g < layout.points; ++g) {
    const auto& s0 = st[layout.base(g)];
    out.stress[g] = s0;
    const double eps = out.epsilon[g];
    out.tangent[g] = Tangent{};
    if (o.unjammed.below(s0)) continue; // no network, no stiffness: a zero tangent
    for (int b = 0; b < 4; ++b) {
      const auto& sp = st[layout.perturbed(g, b, +1)];
      for (int a = 0; a < 4; ++a)
        out.tangent[g][4 * a + b] = signs == 1
                                        ? (sp[a] - s0[a]) / eps // eq. (5)
                                        : (sp[a] - st[layout.perturbed(g, b, -1)][a]) / (2 * eps);
    }
  }
  Kokkos::Profiling::popRegion();
  return out;
}

template <class ExecSpace>
FrozenTangentResult frozenTangent(const RevBatch<ExecSpace>& batch, const std::vector<int>& revs,
                                  const FrozenTangentOptions& o) {
  using Kernel = FrozenTangentKernel<ExecSpace>;
  using Mem = typename ExecSpace::memory_space;
  FrozenTangentResult out;
  const int m = static_cast<int>(revs.size());
  if (m == 0) return out;
  for (int r : revs)
    if (r < 0 || r >= batch.size() || batch.particleCount(r) == 0)
      throw RevBatchError("frozenTangent: REV " + std::to_string(r) + " is not loaded");
  Kokkos::Profiling::pushRegion("femxdem::frozenTangent");
  const int p = batch.config().maxParticles;
  auto work = [&](const char* label, int cols) {
    return typename Kernel::Work(std::string("femxdem::frozenTangent::") + label, m, cols);
  };
  Kernel k;
  k.v = batch.views();
  Kokkos::View<int*, Mem> revsDev("femxdem::frozenTangent::revs", m);
  {
    auto h = Kokkos::create_mirror_view(revsDev);
    for (int s = 0; s < m; ++s)
      h(s) = revs[s];
    Kokkos::deep_copy(revsDev, h);
  }
  k.revs = revsDev;
  k.x = work("x", 3 * p), k.r = work("r", 3 * p), k.z = work("z", 3 * p);
  k.p = work("p", 3 * p), k.q = work("q", 3 * p), k.b = work("b", 3 * p);
  k.dinv = work("dinv", 3 * p);
  k.active = typename Kernel::IWork("femxdem::frozenTangent::active", m, p);
  k.degree = typename Kernel::IWork("femxdem::frozenTangent::degree", m, p);
  k.dPdF = work("dPdF", 16);
  k.info = Kokkos::View<int**, Mem>("femxdem::frozenTangent::info", m, 4);
  k.residual = Kokkos::View<double*, Mem>("femxdem::frozenTangent::residual", m);
  const auto& params = batch.params();
  k.springs = {params.kn(), params.kt()};
  k.tolerance = o.tolerance;
  k.maxIterations = o.maxIterations > 0 ? o.maxIterations : 30 * p;
  k.maxNeighbours = batch.config().maxNeighbours;
  k.maxParticles = batch.config().maxParticles;
  const int teamSize = Kernel::kSerialTeam ? 1 : 128;
  const ExecSpace space;
  Kokkos::parallel_for("femxdem::frozenTangent::cg",
                       Kokkos::TeamPolicy<ExecSpace>(space, m, teamSize), k);
  space.fence();
  checkKernelLaunch("frozen tangent");
  auto A = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), k.dPdF);
  auto info = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), k.info);
  auto res = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), k.residual);
  const auto sigma = batch.stresses();
  const auto F = batch.deformationGradients();
  for (int s = 0; s < m; ++s) {
    Tangent a;
    for (int c = 0; c < 16; ++c)
      a[c] = A(s, c);
    out.dPdF.push_back(a);
    out.tangent.push_back(cauchyFromPiolaTangent(a, sigma[revs[s]], F[revs[s]]));
    out.iterations.push_back(info(s, 0));
    out.particles.push_back(info(s, 1));
    out.contacts.push_back(info(s, 2));
    out.residual.push_back(res(s));
    if (info(s, 3)) {
      Kokkos::Profiling::popRegion();
      std::ostringstream msg;
      msg << "frozenTangent: REV " << revs[s] << ": CG stopped at relative residual " << res(s)
          << " after " << info(s, 0) << " iterations (tolerance " << o.tolerance
          << "); the frozen contact network has a mechanism";
      throw RevBatchError(msg.str());
    }
  }
  Kokkos::Profiling::popRegion();
  return out;
}

template <class ExecSpace>
InitialTangent<ExecSpace>::InitialTangent(const RevBatch<ExecSpace>& batch,
                                          const TangentLayout& layout,
                                          const FrozenTangentOptions& options) {
  std::vector<int> bases(layout.points);
  for (int g = 0; g < layout.points; ++g)
    bases[g] = layout.base(g);
  tangent_ = frozenTangent(batch, bases, options).tangent;
}

Tangent cauchyFromPiolaTangent(const Tangent& A, const std::array<double, 4>& sigma,
                               const std::array<double, 4>& F) {
  // sigma = P F^T / J  =>  d sigma_ij = (dP_iK F_jK + P_iK dF_jK) / J - sigma_ij tr(F^-1 dF)
  const double J = F[0] * F[3] - F[1] * F[2];
  const double Fi[4] = {F[3] / J, -F[1] / J, -F[2] / J, F[0] / J};
  double P[4]; // P = J sigma F^-T: P_iK = J sigma_im Fi_Km
  for (int i = 0; i < 2; ++i)
    for (int K = 0; K < 2; ++K)
      P[2 * i + K] = J * (sigma[2 * i] * Fi[2 * K] + sigma[2 * i + 1] * Fi[2 * K + 1]);
  Tangent T{};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l) {
          const int a = 2 * i + j, b = 2 * k + l;
          double v = 0;
          for (int K = 0; K < 2; ++K)
            v += A[4 * (2 * i + K) + b] * F[2 * j + K];
          if (j == k) v += P[2 * i + l];
          T[4 * a + b] = v / J - sigma[a] * Fi[2 * l + k];
        }
  return T;
}

Tangent materialTangent(const Tangent& T) {
  Tangent C;
  for (int c = 0; c < 16; ++c)
    C[c] = -T[c];
  return C;
}

double frobenius(const Tangent& T) {
  double s = 0;
  for (double x : T)
    s += x * x;
  return std::sqrt(s);
}

// Smallest eigenvalue of the symmetric part of -T (tension positive) restricted to
// symmetric strains (xx, (xy+yx)/sqrt2, yy): < 0 means a Newton matrix built from it can
// be indefinite.
double minEigenSymmetricStrain(const Tangent& T) {
  const double r = std::sqrt(0.5);
  const double B[3][4] = {{1, 0, 0, 0}, {0, r, r, 0}, {0, 0, 0, 1}};
  double M[3][3];
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q) {
      double a = 0, b = 0;
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
          a -= B[p][i] * T[4 * i + j] * B[q][j], b -= B[q][i] * T[4 * i + j] * B[p][j];
      M[p][q] = 0.5 * (a + b);
    }
  for (int sweep = 0; sweep < 50; ++sweep) // cyclic Jacobi
    for (int p = 0; p < 3; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (std::abs(M[p][q]) < 1e-14 * (std::abs(M[p][p]) + std::abs(M[q][q]))) continue;
        const double th = 0.5 * std::atan2(2 * M[p][q], M[q][q] - M[p][p]);
        const double c = std::cos(th), s = std::sin(th);
        for (int k = 0; k < 3; ++k) {
          const double mkp = M[k][p], mkq = M[k][q];
          M[k][p] = c * mkp - s * mkq, M[k][q] = s * mkp + c * mkq;
        }
        for (int k = 0; k < 3; ++k) {
          const double mpk = M[p][k], mqk = M[q][k];
          M[p][k] = c * mpk - s * mqk, M[q][k] = s * mpk + c * mqk;
        }
      }
  return std::min({M[0][0], M[1][1], M[2][2]});
}

double relativeDifference(const Tangent& A, const Tangent& ref) {
  Tangent d;
  for (int c = 0; c < 16; ++c)
    d[c] = A[c] - ref[c];
  return frobenius(d) / frobenius(ref);
}

std::string formatTangent(const Tangent& T, double scale, const char* indent) {
  static const char* names[4] = {"xx", "xy", "yx", "yy"};
  std::ostringstream s;
  char buf[64];
  s << indent << "      ";
  for (int b = 0; b < 4; ++b) {
    std::snprintf(buf, sizeof buf, "  %12s", (std::string("d/dh_") + names[b]).c_str());
    s << buf;
  }
  s << "\n";
  for (int a = 0; a < 4; ++a) {
    s << indent << "s_" << names[a] << "  ";
    for (int b = 0; b < 4; ++b) {
      std::snprintf(buf, sizeof buf, "  %12.4f", T[4 * a + b] / scale);
      s << buf;
    }
    s << "\n";
  }
  return s.str();
}

#define FEMXDEM_INSTANTIATE_TANGENTS(E)                                                            \
  template NumericalTangentResult numericalTangent<E>(RevBatch<E>&, const TangentLayout&,          \
                                                      const std::vector<std::array<double, 4>>&,   \
                                                      const NumericalTangentOptions&);             \
  template FrozenTangentResult frozenTangent<E>(const RevBatch<E>&, const std::vector<int>&,       \
                                                const FrozenTangentOptions&);                      \
  template class InitialTangent<E>;

FEMXDEM_INSTANTIATE_TANGENTS(Kokkos::DefaultHostExecutionSpace)
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
FEMXDEM_INSTANTIATE_TANGENTS(Kokkos::Serial)
#endif
#ifdef KOKKOS_ENABLE_CUDA
FEMXDEM_INSTANTIATE_TANGENTS(Kokkos::Cuda)
#endif

} // namespace femxdem::batch
