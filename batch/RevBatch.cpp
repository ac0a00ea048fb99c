#include "batch/RevBatch.hpp"

#include "batch/DemAdvanceKernel.hpp"
#include "batch/LaunchCheck.hpp"
#include "io/Hdf5File.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <type_traits>

namespace femxdem::batch {
namespace {

constexpr double kPi = 3.14159265358979323846;

template <class T> using HostRow = Kokkos::View<T*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>;

// Copy one REV's row of a (rev, item) View to or from a host vector.
template <class V> auto downloadRow(const V& v, int rev, std::size_t count) {
  using T = typename V::non_const_value_type;
  std::vector<T> out(v.extent(1));
  auto row = Kokkos::subview(v, rev, Kokkos::ALL());
  Kokkos::deep_copy(HostRow<T>(out.data(), out.size()), row);
  out.resize(count);
  return out;
}
template <class V, class T> void uploadRow(const V& v, int rev, std::vector<T> data) {
  data.resize(v.extent(1), T{});
  auto row = Kokkos::subview(v, rev, Kokkos::ALL());
  Kokkos::deep_copy(row, HostRow<T>(data.data(), data.size()));
}
template <class V> auto downloadAll(const V& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  return h;
}

bool finite4(const std::array<double, 4>& a) {
  return std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); });
}

std::array<double, 4> mul(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  return {a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3], a[2] * b[0] + a[3] * b[2],
          a[2] * b[1] + a[3] * b[3]};
}
std::array<double, 4> inverse(const std::array<double, 4>& a) {
  const double d = a[0] * a[3] - a[1] * a[2];
  return {a[3] / d, -a[1] / d, -a[2] / d, a[0] / d};
}

// One team per (src, dst) pair copies every row of the REV's state (issue 5: the perturbed
// copies of the numerical tangent start from the base REV's exact state).
template <class ExecSpace> struct ReplicateKernel {
  using Views = RevBatchViews<typename ExecSpace::memory_space, double>;
  using Member = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  using Index = Kokkos::View<const int*, typename ExecSpace::memory_space>;
  Views from, to; // REV src(t) of `from` is copied into REV dst(t) of `to`
  Index src, dst;

  template <class V>
  KOKKOS_INLINE_FUNCTION static void row(const Member& team, const V& a, const V& b, int i, int j) {
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, static_cast<int>(a.extent(1))),
                         [&](int k) { b(j, k) = a(i, k); });
  }
  KOKKOS_INLINE_FUNCTION void operator()(const Member& team) const {
    const int a = src(team.league_rank()), b = dst(team.league_rank());
    const Views& f = from;
    const Views& t = to;
    row(team, f.sx, t.sx, a, b), row(team, f.sy, t.sy, a, b), row(team, f.vx, t.vx, a, b);
    row(team, f.vy, t.vy, a, b), row(team, f.omega, t.omega, a, b), row(team, f.fx, t.fx, a, b);
    row(team, f.fy, t.fy, a, b), row(team, f.torque, t.torque, a, b);
    row(team, f.radius, t.radius, a, b), row(team, f.invMass, t.invMass, a, b);
    row(team, f.invInertia, t.invInertia, a, b), row(team, f.sxBuild, t.sxBuild, a, b);
    row(team, f.syBuild, t.syBuild, a, b), row(team, f.binOf, t.binOf, a, b);
    row(team, f.binList, t.binList, a, b), row(team, f.binCount, t.binCount, a, b);
    row(team, f.binStart, t.binStart, a, b), row(team, f.nbCount, t.nbCount, a, b);
    row(team, f.nbJ, t.nbJ, a, b), row(team, f.nbFt, t.nbFt, a, b);
    row(team, f.nbFlag, t.nbFlag, a, b), row(team, f.cellF, t.cellF, a, b);
    row(team, f.cellH0, t.cellH0, a, b), row(team, f.cellHBuild, t.cellHBuild, a, b);
    row(team, f.rateF, t.rateF, a, b), row(team, f.targetF, t.targetF, a, b);
    row(team, f.targetStress, t.targetStress, a, b), row(team, f.stress, t.stress, a, b);
    Kokkos::single(Kokkos::PerTeam(team), [&]() {
      t.numParticles(b) = f.numParticles(a), t.maxRadius(b) = f.maxRadius(a);
      t.timeStep(b) = f.timeStep(a), t.servoGain(b) = f.servoGain(a);
      t.stressMask(b) = f.stressMask(a), t.phase(b) = f.phase(a);
      t.stepsLeft(b) = f.stepsLeft(a), t.stepsTaken(b) = f.stepsTaken(a);
      t.unbalanced(b) = f.unbalanced(a), t.rebuildFlag(b) = f.rebuildFlag(a);
      t.errorFlags(b) = f.errorFlags(a);
    });
  }
};

} // namespace

template <class ExecSpace> struct RevBatch<ExecSpace>::Impl {
  using Views = RevBatchViews<typename ExecSpace::memory_space, double>;
  Views cur, committed;
  bool hasCommit = false;
  double mu = 0.5;
  bool cohesionOnNew = false;
  double servoInertialCap = 0;
  double unbalancedTol = 0, stressTol = 0;
  std::vector<double> timeStep;  // per REV, host copy
  std::vector<double> servoGain; // per REV: the default set by load()
  std::vector<int> particleCount;
};

template <class ExecSpace>
RevBatch<ExecSpace>::RevBatch(const Config& config, ExecSpace space)
    : config_(config), space_(space), impl_(std::make_unique<Impl>()) {
  const auto& c = config_.controls;
  const auto& p = config_.params;
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (config_.numRevs < 1) throw RevBatchError("RevBatch: numRevs must be at least 1");
  if (config_.maxParticles < 2) throw RevBatchError("RevBatch: maxParticles must be at least 2");
  if (config_.maxParticles > kMaxParticlesPerRev)
    throw RevBatchError("RevBatch: maxParticles must be at most " +
                        std::to_string(kMaxParticlesPerRev));
  if (config_.maxNeighbours < 4 ||
      config_.maxNeighbours > DemAdvanceKernel<ExecSpace, double>::kMaxNeighbours)
    throw RevBatchError("RevBatch: maxNeighbours must be in [4, 24]");
  if (!positive(p.sigma0) || !positive(p.kappa) || !positive(p.knOverKt) || !positive(p.density))
    throw RevBatchError("RevBatch: sigma0, kappa, kn_kt and density must be positive numbers");
  if (!(p.mu >= 0) || !(p.pstar >= 0) || !std::isfinite(p.mu) || !std::isfinite(p.pstar))
    throw RevBatchError("RevBatch: mu and pstar must be finite and non-negative");
  if (!positive(c.dtFactor) ||
      (c.dtFactor > DemControls::kMaxDtFactor && !c.allowUnstableTimeStep)) {
    std::ostringstream m;
    m << "time step factor " << c.dtFactor << " is outside (0, " << DemControls::kMaxDtFactor
      << "]: dt = factor * sqrt(m_min / k) must stay under the stability limit of the "
         "contact springs; use --dt-factor 0.2";
    throw RevBatchError(m.str());
  }
  if (!(c.localDamping >= 0 && c.localDamping < 1))
    throw RevBatchError("local damping must be in [0, 1)");
  if (!positive(c.inertialNumber) || c.inertialNumber > 1e-2)
    throw RevBatchError("inertial number must be in (0, 1e-2]; quasi-static needs < 1e-4");
  if (!positive(c.unbalancedTol) || !positive(c.stressTol) || c.checkEvery < 1 ||
      c.stepsPerLaunch < 1 || !positive(c.servoTransits) || !positive(c.maxServoInertial))
    throw RevBatchError("DEM controls: tolerances, servo and step counts must be positive");
  if (!(std::isfinite(c.skin) && c.skin >= 0)) {
    std::ostringstream m;
    m << "DEM controls: Verlet skin " << c.skin
      << " is not a number >= 0; give the skin in mean diameters (--skin), or 0 for the "
         "backend's default ("
      << defaultSkin() << " here)";
    throw RevBatchError(m.str());
  }
  impl_->mu = p.mu;
  impl_->servoInertialCap = c.maxServoInertial;
  impl_->unbalancedTol = c.unbalancedTol;
  impl_->stressTol = c.stressTol;
  impl_->cur.allocate(config_.numRevs, config_.maxParticles, config_.maxNeighbours);
  impl_->particleCount.assign(config_.numRevs, 0);
  impl_->timeStep.assign(config_.numRevs, 0.0);
  impl_->servoGain.assign(config_.numRevs, 0.0);
  auto H = downloadAll(impl_->cur.cellF);
  for (int r = 0; r < config_.numRevs; ++r)
    H(r, 0) = H(r, 3) = 1;
  Kokkos::deep_copy(impl_->cur.cellF, H);
  Kokkos::deep_copy(impl_->cur.cellH0, H);
  Kokkos::deep_copy(impl_->cur.cellHBuild, H);
  Kokkos::deep_copy(impl_->cur.relaxAfter, 1);
}

template <class ExecSpace> RevBatch<ExecSpace>::~RevBatch() = default;

template <class ExecSpace> double RevBatch<ExecSpace>::timeStep(int rev) const {
  checkRev(rev);
  return impl_->timeStep[rev];
}

template <class ExecSpace> double RevBatch<ExecSpace>::strainRate() const {
  const auto& p = config_.params;
  return config_.controls.inertialNumber * std::sqrt(p.sigma0 / p.density) / p.meanDiameter;
}

template <class ExecSpace> double RevBatch<ExecSpace>::defaultSkin() {
  return TeamIsOneThread<ExecSpace>::value ? DemControls::kHostSkin : DemControls::kCudaSkin;
}

template <class ExecSpace> double RevBatch<ExecSpace>::skin() const {
  return config_.controls.skin > 0 ? config_.controls.skin : defaultSkin();
}

template <class ExecSpace> void RevBatch<ExecSpace>::checkRev(int rev) const {
  if (rev < 0 || rev >= config_.numRevs) {
    std::ostringstream m;
    m << "REV index " << rev << " outside the batch of " << config_.numRevs;
    throw RevBatchError(m.str());
  }
}

template <class ExecSpace> void RevBatch<ExecSpace>::load(int rev, const RevState& s) {
  checkRev(rev);
  const int n = s.numParticles();
  const auto& p = config_.params;
  std::ostringstream where;
  where << "REV " << rev << ": ";
  if (n < 2) throw RevBatchError(where.str() + "needs at least 2 particles");
  if (n > config_.maxParticles) {
    std::ostringstream m;
    m << where.str() << n << " particles exceed the batch capacity " << config_.maxParticles;
    throw RevBatchError(m.str());
  }
  if (s.x.size() != s.r.size() || s.y.size() != s.r.size())
    throw RevBatchError(where.str() + "x, y and r must have the same length");
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); };
  if (!close(s.params.kn(), p.kn()) || !close(s.params.kt(), p.kt()) ||
      !close(s.params.sigma0, p.sigma0) || std::abs(s.params.fc() - p.fc()) > 1e-9 * p.sigma0)
    throw RevBatchError(where.str() + "contact parameters (kn, kt, sigma0, fc) differ from "
                                      "the batch's; all REVs of a batch share them");
  if (!finite4(s.H) || !finite4(s.H0) || !finite4(s.F))
    throw RevBatchError(where.str() + "cell matrices contain NaN or infinity");
  const double det = s.H[0] * s.H[3] - s.H[1] * s.H[2];
  if (!(det > 0))
    throw RevBatchError(where.str() + "cell matrix H must have a positive determinant");
  const auto Hinv = inverse(s.H);
  std::vector<double> sx(n), sy(n), invM(n), invI(n), vx(n, 0), vy(n, 0), w(n, 0);
  double rmax = 0, minMass = 0;
  for (int i = 0; i < n; ++i) {
    if (!(s.r[i] > 0) || !std::isfinite(s.r[i]) || !std::isfinite(s.x[i]) ||
        !std::isfinite(s.y[i])) {
      std::ostringstream m;
      m << where.str() << "particle " << i << " has radius " << s.r[i] << " at (" << s.x[i] << ", "
        << s.y[i] << "): radii must be positive and coordinates finite";
      throw RevBatchError(m.str());
    }
    sx[i] = s.x[i] * Hinv[0] + s.y[i] * Hinv[1];
    sy[i] = s.x[i] * Hinv[2] + s.y[i] * Hinv[3];
    sx[i] -= std::floor(sx[i]), sy[i] -= std::floor(sy[i]);
    if (sx[i] >= 1) sx[i] = 0;
    if (sy[i] >= 1) sy[i] = 0;
    const double m = p.density * kPi * s.r[i] * s.r[i];
    invM[i] = 1 / m;
    invI[i] = 1 / (0.5 * m * s.r[i] * s.r[i]);
    rmax = std::max(rmax, s.r[i]);
    if (s.vx.size() == s.r.size()) vx[i] = s.vx[i], vy[i] = s.vy[i], w[i] = s.omega[i];
    minMass = i == 0 ? m : std::min(minMass, m);
  }
  // Loaded contacts become the particles' neighbour slots; the first rebuild keeps them.
  const int cap = config_.maxNeighbours;
  const std::size_t slots = static_cast<std::size_t>(config_.maxParticles) * cap;
  std::vector<int> count(n, 0), nbJ(slots, 0);
  std::vector<double> nbFt(nbJ.size(), 0);
  std::vector<std::uint8_t> nbFlag(nbJ.size(), 0);
  for (std::size_t c = 0; c < s.ci.size(); ++c) {
    int i = s.ci[c], j = s.cj[c];
    if (i < 0 || j < 0 || i >= n || j >= n || i == j) {
      std::ostringstream m;
      m << where.str() << "contact " << c << " names particles " << i << " and " << j
        << ", outside [0, " << n << ")";
      throw RevBatchError(m.str());
    }
    if (i > j) std::swap(i, j); // f_t is unchanged by the swap (n and t both flip)
    if (count[i] >= cap)
      throw RevBatchError(where.str() + "a particle has more contacts than "
                                        "the neighbour capacity");
    const std::size_t slot = Impl::Views::slotIndex(i, count[i]++, config_.maxParticles, cap);
    nbJ[slot] = j;
    nbFt[slot] = c < s.ft.size() ? s.ft[c] : 0;
    nbFlag[slot] = c < s.cohesive.size() && s.cohesive[c] ? 1 : 0;
  }
  auto& v = impl_->cur;
  uploadRow(v.sx, rev, sx), uploadRow(v.sy, rev, sy);
  uploadRow(v.vx, rev, vx), uploadRow(v.vy, rev, vy), uploadRow(v.omega, rev, w);
  uploadRow(v.radius, rev, s.r), uploadRow(v.invMass, rev, invM);
  uploadRow(v.invInertia, rev, invI);
  uploadRow(v.sxBuild, rev, sx), uploadRow(v.syBuild, rev, sy);
  uploadRow(v.nbCount, rev, count), uploadRow(v.nbJ, rev, nbJ);
  uploadRow(v.nbFt, rev, nbFt), uploadRow(v.nbFlag, rev, nbFlag);
  const std::vector<double> F(s.F.begin(), s.F.end()), H0(s.H0.begin(), s.H0.end());
  uploadRow(v.cellF, rev, F), uploadRow(v.cellH0, rev, H0), uploadRow(v.targetF, rev, F);
  const std::vector<double> H(s.H.begin(), s.H.end());
  uploadRow(v.cellHBuild, rev, H);
  uploadRow(v.stress, rev, std::vector<double>(s.stress.begin(), s.stress.end()));
  auto setScalar = [rev](auto view, auto value) {
    Kokkos::deep_copy(Kokkos::subview(view, rev), value);
  };
  setScalar(v.numParticles, n);
  setScalar(v.maxRadius, rmax);
  setScalar(v.phase, 2); // equilibrium of a loaded state is not known: first relax/check it
  setScalar(v.rebuildFlag, 1);
  setScalar(v.errorFlags, 0);
  setScalar(v.stressMask, 0);
  setScalar(v.relaxAfter, 1);
  setScalar(v.unbalanced, -1.0); // unknown until the REV has been advanced
  impl_->particleCount[rev] = n;
  // Each REV steps with its own stable time step and servo, so that a REV in a batch
  // gets exactly the result it gets alone.
  const auto& ctl = config_.controls;
  const double dt = ctl.dtFactor * std::sqrt(minMass / std::max(p.kn(), p.kt()));
  const double modulus = 0.5 * p.kn(), wave = std::sqrt(modulus / p.density);
  const double gain = 1.0 / (modulus * ctl.servoTransits * std::sqrt(det) / wave);
  setScalar(v.timeStep, dt);
  setScalar(v.servoGain, gain);
  impl_->timeStep[rev] = dt;
  impl_->servoGain[rev] = gain;
  // F and H must agree: H = F H0.
  const auto FH0 = mul(s.F, s.H0);
  for (int c = 0; c < 4; ++c)
    if (std::abs(FH0[c] - s.H[c]) > 1e-9 * std::sqrt(det))
      throw RevBatchError(where.str() + "cell H differs from F * H0");
}

template <class ExecSpace> RevState RevBatch<ExecSpace>::extract(int rev) const {
  checkRev(rev);
  const auto& v = impl_->cur;
  const int n = impl_->particleCount[rev];
  RevState s;
  s.params = config_.params;
  s.params.mu = impl_->mu;
  auto F = downloadRow(v.cellF, rev, 4), H0 = downloadRow(v.cellH0, rev, 4);
  std::copy(F.begin(), F.end(), s.F.begin());
  std::copy(H0.begin(), H0.end(), s.H0.begin());
  s.H = mul(s.F, s.H0);
  const auto sx = downloadRow(v.sx, rev, n), sy = downloadRow(v.sy, rev, n);
  s.r = downloadRow(v.radius, rev, n);
  s.vx = downloadRow(v.vx, rev, n), s.vy = downloadRow(v.vy, rev, n);
  s.omega = downloadRow(v.omega, rev, n);
  s.x.resize(n), s.y.resize(n);
  for (int i = 0; i < n; ++i) {
    s.x[i] = s.H[0] * sx[i] + s.H[1] * sy[i];
    s.y[i] = s.H[2] * sx[i] + s.H[3] * sy[i];
  }
  const int cap = config_.maxNeighbours;
  const auto count = downloadRow(v.nbCount, rev, n);
  const std::size_t slots = static_cast<std::size_t>(config_.maxParticles) * cap;
  const auto nbJ = downloadRow(v.nbJ, rev, slots);
  const auto nbFt = downloadRow(v.nbFt, rev, slots);
  const auto nbFlag = downloadRow(v.nbFlag, rev, slots);
  const double kn = config_.params.kn(), fc = config_.params.fc();
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < count[i]; ++k) {
      const std::size_t slot = Impl::Views::slotIndex(i, k, config_.maxParticles, cap);
      const int j = nbJ[slot];
      double dsx = sx[j] - sx[i], dsy = sy[j] - sy[i];
      dsx -= std::floor(dsx + 0.5), dsy -= std::floor(dsy + 0.5);
      const double lx = s.H[0] * dsx + s.H[1] * dsy, ly = s.H[2] * dsx + s.H[3] * dsy;
      const double delta = std::sqrt(lx * lx + ly * ly) - s.r[i] - s.r[j];
      if (delta > 0) continue;
      s.ci.push_back(i), s.cj.push_back(j);
      s.ft.push_back(nbFt[slot]);
      s.cohesive.push_back(nbFlag[slot] & 1);
      s.fn.push_back(-kn * delta + ((nbFlag[slot] & 1) ? fc : 0.0));
    }
  const auto st = downloadRow(v.stress, rev, 4);
  std::copy(st.begin(), st.end(), s.stress.begin());
  return s;
}

template <class ExecSpace> void RevBatch<ExecSpace>::setFriction(double mu) {
  if (!(mu >= 0) || !std::isfinite(mu)) throw RevBatchError("friction mu must be finite and >= 0");
  impl_->mu = mu;
}
template <class ExecSpace> void RevBatch<ExecSpace>::setCohesionOnNewContacts(bool on) {
  impl_->cohesionOnNew = on;
}
template <class ExecSpace> void RevBatch<ExecSpace>::setServoInertialCap(double inertial) {
  if (!(inertial > 0) || !std::isfinite(inertial))
    throw RevBatchError("servo rate cap must be a positive inertial number");
  impl_->servoInertialCap = inertial;
}
template <class ExecSpace> void RevBatch<ExecSpace>::setServoGain(double gain) {
  if (!(gain > 0) || !std::isfinite(gain))
    throw RevBatchError("servo gain must be a positive finite number");
  Kokkos::deep_copy(impl_->cur.servoGain, gain);
}
template <class ExecSpace>
void RevBatch<ExecSpace>::setEquilibriumTolerances(double unbalanced, double stress) {
  if (!(unbalanced > 0) || !(stress > 0) || !std::isfinite(unbalanced) || !std::isfinite(stress))
    throw RevBatchError("equilibrium tolerances must be positive finite numbers");
  impl_->unbalancedTol = unbalanced;
  impl_->stressTol = stress;
}
template <class ExecSpace> void RevBatch<ExecSpace>::resetServoGain() {
  Kokkos::deep_copy(impl_->cur.servoGain,
                    HostRow<const double>(impl_->servoGain.data(), impl_->servoGain.size()));
}
template <class ExecSpace> void RevBatch<ExecSpace>::stopMotion() {
  Kokkos::deep_copy(impl_->cur.vx, 0.0);
  Kokkos::deep_copy(impl_->cur.vy, 0.0);
  Kokkos::deep_copy(impl_->cur.omega, 0.0);
}

template <class ExecSpace>
void RevBatch<ExecSpace>::imposeIncrement(const std::vector<std::array<double, 4>>& dF) {
  std::vector<RevLoading> loading(dF.size());
  for (std::size_t r = 0; r < dF.size(); ++r)
    loading[r].dF = dF[r];
  impose(loading);
}

template <class ExecSpace> void RevBatch<ExecSpace>::impose(const std::vector<RevLoading>& L) {
  if (static_cast<int>(L.size()) != config_.numRevs)
    throw RevBatchError("impose: one loading per REV is needed");
  auto& v = impl_->cur;
  auto F = downloadAll(v.cellF);
  auto phase = downloadAll(v.phase);
  auto rate = downloadAll(v.rateF), targetF = downloadAll(v.targetF);
  auto targetS = downloadAll(v.targetStress);
  auto mask = downloadAll(v.stressMask);
  auto relax = downloadAll(v.relaxAfter);
  auto left = downloadAll(v.stepsLeft), taken = downloadAll(v.stepsTaken);
  const double epsDot = strainRate();
  for (int r = 0; r < config_.numRevs; ++r) {
    const auto& l = L[r];
    if (!finite4(l.dF) || !finite4(l.stressTarget)) {
      std::ostringstream m;
      m << "REV " << r << ": imposed increment or stress target is NaN or infinite";
      throw RevBatchError(m.str());
    }
    double largest = 0;
    for (int c = 0; c < 4; ++c)
      if (!(l.stressMask & (1u << c))) largest = std::max(largest, std::abs(l.dF[c]));
    mask(r) = static_cast<int>(l.stressMask & 15u);
    relax(r) = l.relax ? 1 : 0;
    taken(r) = 0;
    if (impl_->particleCount[r] == 0) { // empty slot of the batch
      phase(r) = 0;
      continue;
    }
    if (largest == 0 && mask(r) == 0 && phase(r) == 0) continue; // at equilibrium: free
    const std::int64_t steps =
        largest > 0 ? static_cast<std::int64_t>(std::ceil(largest / (epsDot * impl_->timeStep[r])))
                    : 0;
    for (int c = 0; c < 4; ++c) {
      targetF(r, c) = F(r, c) + l.dF[c];
      rate(r, c) = steps > 0 ? l.dF[c] / (steps * impl_->timeStep[r]) : 0.0;
      targetS(r, c) = l.stressTarget[c];
    }
    left(r) = steps;
    phase(r) = steps > 0 ? 1 : 2;
  }
  Kokkos::deep_copy(v.phase, phase), Kokkos::deep_copy(v.rateF, rate);
  Kokkos::deep_copy(v.targetF, targetF), Kokkos::deep_copy(v.targetStress, targetS);
  Kokkos::deep_copy(v.stressMask, mask), Kokkos::deep_copy(v.stepsLeft, left);
  Kokkos::deep_copy(v.relaxAfter, relax);
  Kokkos::deep_copy(v.stepsTaken, taken);
}

template <class ExecSpace> AdvanceReport RevBatch<ExecSpace>::advance(std::int64_t maxSteps) {
  using Kernel = DemAdvanceKernel<ExecSpace, double>;
  Kokkos::Profiling::pushRegion("femxdem::RevBatch::advance");
  const auto t0 = std::chrono::steady_clock::now();
  const auto& c = config_.controls;
  const auto& p = config_.params;
  if (std::none_of(impl_->particleCount.begin(), impl_->particleCount.end(),
                   [](int n) { return n > 0; }))
    throw RevBatchError("advance: no REV has been loaded");
  Kernel k;
  k.v = impl_->cur;
  k.law = {p.kn(),
           p.kt(),
           impl_->mu,
           p.fc(),
           impl_->cohesionOnNew,
           config_.controls.bondBreaksOnSliding};
  k.damping = c.localDamping;
  k.skin = skin() * p.meanDiameter;
  k.servoMaxRate = impl_->servoInertialCap * std::sqrt(p.sigma0 / p.density) / p.meanDiameter;
  k.unbalancedTol = impl_->unbalancedTol;
  k.stressTolAbs = impl_->stressTol * p.sigma0;
  k.maxNeighbours = config_.maxNeighbours;
  k.maxParticles = config_.maxParticles;
  k.scratchLevel = 0;
  k.checkEvery = c.checkEvery;
  k.stepsPerLaunch = static_cast<int>(std::min<std::int64_t>(c.stepsPerLaunch, maxSteps));

  // The variants and knobs the caller chose (batch/KernelOptions.hpp), checked here: their
  // limits depend on the backend and the batch.
  const KernelOptions& ko = c.kernel;
  // One team per REV; on Cuda 128 threads unless cuda_team_size says otherwise (a tuning
  // knob for benchmarks: perf/gpu/device_check.sh times several).
  int teamSize = 1;
  if (!Kernel::kSerialTeam) {
    teamSize = ko.cudaTeamSize;
    if (teamSize < 32 || teamSize > 1024 || teamSize % 32 != 0)
      throw RevBatchError("kernel option cuda_team_size=" + std::to_string(teamSize) +
                          ": a multiple of 32 in [32, 1024]");
  }
  // Work split of the contact loop: threads over listed pairs (Cuda default: 6.0e9 against
  // 4.7e9 particle-steps/s over discs on an H200, docs/performance.md) or over discs
  // (pair_loop=0). On the host the SIMD pass is the default; pair_loop=1 runs the pair loop
  // there instead, to test it.
  // The pair word holds j in 15 bits (RevBatchViews::pairIJ): REVs of more discs run the
  // disc loop (the same physics), and asking for the pair loop there is an error.
  constexpr int kPairWordDiscs = 1 << 15; // j's 15 bits in the pair word
  k.pairLoop = !Kernel::kSerialTeam && config_.maxParticles <= kPairWordDiscs;
  if (ko.pairLoop >= 0) {
    k.pairLoop = ko.pairLoop != 0;
    if (k.pairLoop && config_.maxParticles > kPairWordDiscs)
      throw RevBatchError("kernel option pair_loop=1: the pair loop holds disc indices below " +
                          std::to_string(kPairWordDiscs) + ", and this batch has REVs of up to " +
                          std::to_string(config_.maxParticles) +
                          " discs; leave it out (the disc loop runs them)");
  }
  // Host: host_simd=0 runs the scalar contact loop instead of the SIMD pass (same bits; for
  // benchmarks and the test that compares them).
  k.hostSimd = ko.hostSimd != 0;
  // Host: the SIMD pass (fp64 or fp32 contacts) takes the listed pairs from the compact pair
  // arrays (the pair loop's, listed at each rebuild) instead of walking the discs' slots each
  // step (docs/performance.md); host_compact_pairs=0 walks the slots (same bits; for
  // benchmarks and the test that compares them).
  k.hostCompactPairs = Kernel::kSerialTeam && k.hostSimd && !k.pairLoop &&
                       config_.maxParticles <= kPairWordDiscs && ko.hostCompactPairs != 0;
  // The compact pair arrays hold pairsPerDisc pairs per disc of the REV: half lists of a
  // dense packing list about 3.5 (docs/performance.md), so the default 8 leaves a margin
  // of 2 and costs 8 x 13 bytes per disc; a REV that lists more runs the disc loop until
  // its next rebuild. pairs_per_disc changes it (a test forces that fallback).
  const int pairsPerDisc = ko.pairsPerDisc;
  if (pairsPerDisc < 1 || pairsPerDisc > config_.maxNeighbours)
    throw RevBatchError("kernel option pairs_per_disc=" + std::to_string(pairsPerDisc) +
                        ": in [1, the neighbour capacity " + std::to_string(config_.maxNeighbours) +
                        "]");
  const std::size_t pairSlots = static_cast<std::size_t>(config_.maxParticles) * pairsPerDisc;
  // The Cuda pair loop indexes the pair arrays with 32-bit element indices.
  if (k.pairLoop &&
      static_cast<double>(config_.numRevs) * static_cast<double>(pairSlots) >= 4294967296.0)
    throw RevBatchError("advance: the pair loop's arrays would hold " +
                        std::to_string(config_.numRevs) + " x " + std::to_string(pairSlots) +
                        " pairs, over 2^32; split the batch or lower the kernel option "
                        "pairs_per_disc");
  if (k.pairArrays() && impl_->cur.pairIJ.extent(1) != pairSlots) {
    auto& cur = impl_->cur;
    const auto alloc = [&](auto& view, const char* label) {
      view = std::decay_t<decltype(view)>(std::string("femxdem::RevBatch::") + label,
                                          config_.numRevs, pairSlots);
    };
    alloc(cur.pairIJ, "pairIJ"), alloc(cur.pairK, "pairK"), alloc(cur.pairFt, "pairFt");
    k.v = cur;
  }
  k.pairCapacity = static_cast<int>(pairSlots);
  // Cuda: the discs' force sums in fixed point (DemAdvanceKernel::addFixed; native integer
  // atomics instead of fp64 compare-and-swap loops). One contact's force is at most
  // (1 + mu) k_n 2 r_max + |f_c| (an overlap can not exceed the two radii, Coulomb caps f_t
  // at mu f_el, so |f_t| is under it too: the torque words sum f_t, DemAdvanceKernel::
  // forceScale); the scale maps that bound below 2^48, so a share's integer fits the split
  // of addFixed and a disc's sum of up to 128 such shares stays below 2^55. Resolution: 2^-48
  // (3.6e-15) of the bound, about 5e-12 of a quasi-static contact force with Table 1's k_n
  // (docs/performance.md). The Cuda default (7.19e9 against 6.23e9 particle-steps/s with fp64
  // atomics on an H100, 9.27e9 without the warp sums); fixed_forces=0 turns it off.
  if (!Kernel::kSerialTeam) k.fixedForces = ko.fixedForces != 0;
  // Cuda: the share of shared memory in the SM's on-chip memory for the DEM kernel
  // (setSharedMemoryCarveout); the rest is L1, which then holds the pair records of the
  // REVs resident on an SM. Default (-1): the smallest share that still holds as many
  // blocks as the registers allow (400 discs: 4 blocks of 40.8 KB, 164 of 228 KB, L1 92
  // KB instead of 28; +4.2 %, 1.652e10 against 1.585e10 particle-steps/s, and +15 % without
  // the pair-record load-ahead, on an H100, docs/performance.md).
  // cuda_shared_carveout=P: P % (1..100); 0: Kokkos' choice, the most shared memory.
  const int sharedCarveout = ko.cudaSharedCarveout;
  if (sharedCarveout < -1 || sharedCarveout > 100)
    throw RevBatchError("kernel option cuda_shared_carveout=" + std::to_string(sharedCarveout) +
                        ": a percentage in [0, 100] (or -1: fitted to the resident blocks)");
  // Warp sums of i's shares (addShareOfI): they pay off only against compare-and-swap
  // loops, i.e. with fp64 atomics; with the native integer adds of the fixed-point sums
  // they cost 22 % (7.19e9 against 9.27e9 particle-steps/s, H100), and the fixed-point
  // kernel has none (its pair loop then adds i's share without selects). Default: on with
  // fp64 atomics; warp_sums=0 turns them off there.
  k.warpSumsI = !k.fixedForces;
  if (ko.warpSums >= 0) {
    k.warpSumsI = ko.warpSums != 0;
    if (k.warpSumsI && k.fixedForces && !Kernel::kSerialTeam)
      throw RevBatchError("kernel option warp_sums=1 needs fixed_forces=0: the kernel with "
                          "fixed-point force sums has no warp sums (they were slower there)");
  }
  // warp_sums_early_stop=1: those sums in as many shuffle rounds as the warp's longest run
  // of equal i needs (a vote per round) instead of 5 (6.49e9 against 6.23e9 particle-steps/s
  // with fp64 atomics on an H100, docs/performance.md).
  k.warpSumsEarlyStop = ko.warpSumsEarlyStop != 0;
  if (k.fixedForces) {
    auto rmaxHost = Kokkos::create_mirror_view(impl_->cur.maxRadius);
    Kokkos::deep_copy(rmaxHost, impl_->cur.maxRadius);
    double rmax = 0;
    for (std::size_t r = 0; r < rmaxHost.extent(0); ++r)
      rmax = std::max(rmax, rmaxHost(r));
    const double forceBound = (1 + k.law.mu) * k.law.kn * 2 * rmax + std::fabs(k.law.fc);
    if (!std::isfinite(forceBound))
      throw RevBatchError("advance: the contact force bound (1 + mu) k_n 2 r_max + |f_c| is " +
                          std::to_string(forceBound) + "; check k_n, mu and the radii");
    if (forceBound > 0 && rmax > 0) { // else no REV has discs: nothing to sum
      k.forceScale = kernels::fixedScaleBelow2To48(forceBound);
      k.invForceScale = 1 / k.forceScale; // exact
    }
  }
  // Cuda register budget (a tuning knob, like the team size): cuda_min_blocks = b asks the
  // compiler for at least b resident blocks of 128 threads per SM (launch bounds), i.e. at
  // most 65536 / (128 b) registers per thread (b = 2: blocks of up to 256 threads, 128
  // registers); 0 leaves it free. Default 4 (128 registers): left free the kernel takes 218
  // registers, 2 blocks per SM, and runs 1.7x slower (docs/performance.md). REVs in global
  // scratch (over about 460 discs) keep the default budget whatever b is.
  const int minBlocks = ko.cudaMinBlocks;
  if (!Kernel::kSerialTeam) {
    if (minBlocks != 0 && (minBlocks < 2 || minBlocks > 6))
      throw RevBatchError("kernel option cuda_min_blocks=" + std::to_string(minBlocks) +
                          ": 0 or in [2, 6]");
    if (minBlocks != 0 && teamSize > (minBlocks == 2 ? 256 : 128))
      throw RevBatchError("kernel option cuda_min_blocks=" + std::to_string(minBlocks) +
                          " needs cuda_team_size <= 128 (<= 256 with 2)");
  }
  AdvanceReport report;
  const int n = config_.numRevs;
  auto phase = Kokkos::create_mirror_view(impl_->cur.phase);
  auto errors = Kokkos::create_mirror_view(impl_->cur.errorFlags);
  auto taken = Kokkos::create_mirror_view(impl_->cur.stepsTaken);
  Kokkos::deep_copy(taken, impl_->cur.stepsTaken);
  std::vector<std::int64_t> takenBefore(taken.data(), taken.data() + n);
  for (;;) {
    Kokkos::deep_copy(phase, impl_->cur.phase);
    int active = 0;
    for (int r = 0; r < n; ++r)
      active += phase(r) > 0;
    if (active == 0) break;
    // Cuda: where a REV's particles live (team scratch level 0, shared memory, where they
    // fit: 400 discs take 35.2 KB of records, 3.2 KB of float build positions and 0.5 KB of
    // loading, step cells and flags of the 40 KB); the team's scratch bytes.
    const auto placeInScratch = [&](auto& kernel) {
      const auto sharedMax =
          static_cast<std::size_t>(Kokkos::TeamPolicy<ExecSpace>::scratch_size_max(0));
      const std::size_t bytes = Kernel::scratchBytes(config_.maxParticles);
      kernel.scratchLevel = bytes <= sharedMax ? 0 : 1;
      // cuda_global_scratch=1: the REVs' particles in global scratch even when they fit in
      // shared memory (what REVs over about 460 discs get), to test that path.
      if (ko.cudaGlobalScratch != 0) kernel.scratchLevel = 1;
      return bytes;
    };
    // A Cuda launch: the scratch level is the kernel's work tag (DemAdvanceKernel's
    // InScratchLevel), so each level is a kernel of its own.
    const auto launch = [&](auto bounds, auto tag, auto& kernel, std::size_t bytes) {
      Kokkos::TeamPolicy<ExecSpace, decltype(bounds), decltype(tag)> policy(space_, n, teamSize);
      policy = policy.set_scratch_size(kernel.scratchLevel, Kokkos::PerTeam(bytes));
      using Policy = decltype(policy);
      using Functor = std::decay_t<decltype(kernel)>;
      // Before the launch, and after it: Kokkos sets its cache preference at a kernel's
      // first launch, which may replace the carveout set before.
      // (At level 1 the team scratch is in global memory, and the L1 gets nearly all.)
      int carveout = sharedCarveout;
      const std::size_t dynamicBytes =
          (kernel.scratchLevel == 0 ? bytes : 0) + sizeof(double) * (teamSize + 2); // (Kokkos')
      if (carveout != 0)
        carveout = setSharedMemoryCarveout<Policy, Functor>(carveout, teamSize, dynamicBytes);
      Kokkos::parallel_for("femxdem::RevBatch::advance::dem_steps", policy, kernel);
      if (carveout != 0) setSharedMemoryCarveout<Policy, Functor>(carveout);
    };
    const auto launchBounded = [&](auto& kernel) {
      if constexpr (Kernel::kSerialTeam) {
        Kokkos::TeamPolicy<ExecSpace> policy(space_, n, teamSize);
        Kokkos::parallel_for("femxdem::RevBatch::advance::dem_steps", policy, kernel);
      } else {
        const std::size_t bytes = placeInScratch(kernel);
        // The force sums are part of the work tag: fp64 atomics (fixed_forces=0, a
        // slower path kept for comparison) run with the default register budget only.
        const auto fallback = [&](auto tag) {
          if (teamSize <= 128)
            launch(Kokkos::LaunchBounds<128, 4>{}, tag, kernel, bytes);
          else
            launch(Kokkos::LaunchBounds<>{}, tag, kernel, bytes);
        };
        if (!kernel.fixedForces) {
          if (kernel.scratchLevel == 1)
            fallback(InScratchLevel<1, false>{});
          else
            fallback(InScratchLevel<0, false>{});
          return;
        }
        if (kernel.scratchLevel == 1) { // large REVs: the default register budget only
          fallback(InScratchLevel<1>{});
          return;
        }
        const InScratchLevel<0> shared;
        switch (minBlocks) {
        case 2:
          launch(Kokkos::LaunchBounds<256, 2>{}, shared, kernel, bytes);
          break;
        case 3:
          launch(Kokkos::LaunchBounds<128, 3>{}, shared, kernel, bytes);
          break;
        case 4:
          launch(Kokkos::LaunchBounds<128, 4>{}, shared, kernel, bytes);
          break;
        case 5:
          launch(Kokkos::LaunchBounds<128, 5>{}, shared, kernel, bytes);
          break;
        case 6:
          launch(Kokkos::LaunchBounds<128, 6>{}, shared, kernel, bytes);
          break;
        default:
          launch(Kokkos::LaunchBounds<>{}, shared, kernel, bytes);
        }
      }
    };
    // Host copies: on the host backends the mirrors alias the batch's own Views.
    std::vector<std::int64_t> takenPrev(taken.data(), taken.data() + n);
    std::vector<int> phasePrev(phase.data(), phase.data() + n);
    if (c.contactPrecision == ContactPrecision::fp32) {
      DemAdvanceKernel<ExecSpace, double, float> k32(k);
      launchBounded(k32);
      k.scratchLevel = k32.scratchLevel;
    } else {
      launchBounded(k);
    }
    space_.fence();
    try {
      checkKernelLaunch("advance");
    } catch (...) {
      Kokkos::Profiling::popRegion();
      throw;
    }
    ++report.launches;
    Kokkos::deep_copy(errors, impl_->cur.errorFlags);
    Kokkos::deep_copy(taken, impl_->cur.stepsTaken);
    // Every REV that was active takes at least one step per launch; if none did, the kernel
    // did not run and looping again would never end.
    bool progressed = false;
    for (int r = 0; r < n; ++r)
      progressed = progressed || (phasePrev[r] > 0 && taken(r) > takenPrev[r]);
    if (!progressed && std::none_of(errors.data(), errors.data() + n, [](int e) { return e; })) {
      Kokkos::Profiling::popRegion();
      std::ostringstream m;
      m << "advance: a kernel launch advanced no REV (the backend did not run the DEM kernel; "
        << Kernel::scratchBytes(config_.maxParticles) << " bytes of team scratch at level "
        << k.scratchLevel << ", team size " << teamSize << "); nothing can converge";
      throw RevBatchError(m.str());
    }
    for (int r = 0; r < n; ++r) {
      if (errors(r) == 0) continue;
      std::ostringstream m;
      m << "REV " << r << ": ";
      if (errors(r) & kDiverged)
        m << "the DEM diverged (a disc moved over a tenth of its radius in one step, or "
             "NaN); reduce --dt-factor or the loading rate (--inertial)";
      else if (errors(r) & kNeighbourOverflow)
        m << "a particle has more than " << config_.maxNeighbours
          << " neighbours; check for strongly overlapping discs or reduce the skin";
      else if (errors(r) & kCellTooSmall)
        m << "the interaction range exceeds half the cell width: the cell is too small or "
             "too distorted for this particle size (use more particles)";
      Kokkos::Profiling::popRegion();
      throw RevBatchError(m.str());
    }
    bool changed = false;
    Kokkos::deep_copy(phase, impl_->cur.phase);
    for (int r = 0; r < n; ++r)
      if (taken(r) - takenBefore[r] >= maxSteps) {
        if (phase(r) > 0) {
          phase(r) = -1; // halted at the step limit, not at equilibrium
          ++report.notConverged;
          report.halted.push_back(r);
          changed = true;
        }
      }
    if (changed) Kokkos::deep_copy(impl_->cur.phase, phase);
  }
  for (int r = 0; r < n; ++r) {
    const std::int64_t s = taken(r) - takenBefore[r];
    report.revSteps += s;
    report.particleSteps += s * impl_->particleCount[r];
    report.maxStepsOneRev = std::max(report.maxStepsOneRev, s);
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Kokkos::Profiling::popRegion();
  return report;
}

template <class ExecSpace> void RevBatch<ExecSpace>::commit() {
  if (!impl_->hasCommit) {
    impl_->committed.allocate(config_.numRevs, config_.maxParticles, config_.maxNeighbours);
    impl_->hasCommit = true;
  }
  impl_->committed.copyStateFrom(impl_->cur);
}

template <class ExecSpace> void RevBatch<ExecSpace>::restore() {
  if (!impl_->hasCommit) throw RevBatchError("restore: nothing was committed");
  impl_->cur.copyStateFrom(impl_->committed);
}

template <class ExecSpace>
std::vector<std::array<double, 4>> RevBatch<ExecSpace>::stresses() const {
  auto h = downloadAll(impl_->cur.stress);
  std::vector<std::array<double, 4>> out(config_.numRevs);
  for (int r = 0; r < config_.numRevs; ++r)
    for (int c = 0; c < 4; ++c)
      out[r][c] = h(r, c);
  return out;
}

template <class ExecSpace>
std::vector<std::array<double, 4>> RevBatch<ExecSpace>::deformationGradients() const {
  auto h = downloadAll(impl_->cur.cellF);
  std::vector<std::array<double, 4>> out(config_.numRevs);
  for (int r = 0; r < config_.numRevs; ++r)
    for (int c = 0; c < 4; ++c)
      out[r][c] = h(r, c);
  return out;
}

template <class ExecSpace> std::vector<int> RevBatch<ExecSpace>::phases() const {
  auto h = downloadAll(impl_->cur.phase);
  return std::vector<int>(h.data(), h.data() + config_.numRevs);
}

template <class ExecSpace> void RevBatch<ExecSpace>::resume(const std::vector<int>& revs) {
  auto phase = downloadAll(impl_->cur.phase);
  auto left = downloadAll(impl_->cur.stepsLeft);
  for (int r : revs) {
    checkRev(r);
    if (phase(r) == -1) phase(r) = left(r) > 0 ? 1 : 2; // the phase it was halted in
  }
  Kokkos::deep_copy(impl_->cur.phase, phase);
}

template <class ExecSpace>
AdvanceReport RevBatch<ExecSpace>::advance(std::int64_t maxStepsPerRev, const UnjammedRule& rule) {
  if (rule.checkSteps <= 0) return advance(maxStepsPerRev);
  const std::int64_t check = std::min(rule.checkSteps, maxStepsPerRev);
  auto rep = advance(check);
  // Of the halted REVs, the unjammed ones stay as they are; the others are left halted.
  auto sort = [&](AdvanceReport& r) {
    if (r.halted.empty()) return;
    const auto sigma = stresses();
    const auto left = downloadAll(impl_->cur.stepsLeft); // <= 0: its increment is imposed
    std::vector<int> jammed;
    for (int slot : r.halted)
      if (left(slot) <= 0 && rule.below(sigma[slot]))
        r.unjammed.push_back(slot);
      else
        jammed.push_back(slot);
    r.halted = jammed;
    r.notConverged = static_cast<int>(jammed.size());
  };
  sort(rep);
  if (rep.notConverged && check < maxStepsPerRev) {
    resume(rep.halted);
    auto more = advance(maxStepsPerRev - check);
    sort(more);
    rep.launches += more.launches;
    rep.revSteps += more.revSteps;
    rep.particleSteps += more.particleSteps;
    rep.maxStepsOneRev = check + more.maxStepsOneRev; // the slowest went on
    rep.notConverged = more.notConverged;
    rep.halted = more.halted;
    rep.unjammed.insert(rep.unjammed.end(), more.unjammed.begin(), more.unjammed.end());
    rep.seconds += more.seconds;
  }
  return rep;
}

template <class ExecSpace> RevSummary RevBatch<ExecSpace>::summary(int rev) const {
  RevSummary s = summarize(extract(rev));
  auto u = downloadAll(impl_->cur.unbalanced);
  s.unbalanced = u(rev);
  return s;
}

template <class ExecSpace>
void RevBatch<ExecSpace>::replicate(const std::vector<int>& src, const std::vector<int>& dst) {
  copyRevs(src, dst, false);
}

template <class ExecSpace>
void RevBatch<ExecSpace>::replicateCommitted(const std::vector<int>& src,
                                             const std::vector<int>& dst) {
  if (!impl_->hasCommit) throw RevBatchError("replicateCommitted: nothing was committed");
  copyRevs(src, dst, true);
}

template <class ExecSpace>
void RevBatch<ExecSpace>::copyRevs(const std::vector<int>& src, const std::vector<int>& dst,
                                   bool fromCommitted) {
  if (src.size() != dst.size()) throw RevBatchError("replicate: src and dst differ in length");
  if (src.empty()) return;
  std::vector<char> isDst(config_.numRevs, 0);
  for (int d : dst) {
    checkRev(d);
    if (isDst[d]) throw RevBatchError("replicate: a destination REV appears twice");
    isDst[d] = 1;
  }
  for (int s : src) {
    checkRev(s);
    if (isDst[s]) throw RevBatchError("replicate: a REV is both a source and a destination");
  }
  Kokkos::Profiling::pushRegion("femxdem::RevBatch::replicate");
  using Kernel = ReplicateKernel<ExecSpace>;
  using Mem = typename ExecSpace::memory_space;
  const int m = static_cast<int>(src.size());
  Kokkos::View<int*, Mem> s(
      Kokkos::view_alloc(space_, Kokkos::WithoutInitializing, "femxdem::RevBatch::replicate::src"),
      m);
  Kokkos::View<int*, Mem> d(
      Kokkos::view_alloc(space_, Kokkos::WithoutInitializing, "femxdem::RevBatch::replicate::dst"),
      m);
  Kokkos::deep_copy(space_, s, HostRow<const int>(src.data(), src.size()));
  Kokkos::deep_copy(space_, d, HostRow<const int>(dst.data(), dst.size()));
  // From the committed state, the fields that commit() does not keep (forces, bins, the
  // loading, step counters) come from the last commit's copy too: advance() recomputes the
  // first two and impose() sets the others, as after restore().
  Kernel k{fromCommitted ? impl_->committed : impl_->cur, impl_->cur, s, d};
  const int teamSize = DemAdvanceKernel<ExecSpace, double>::kSerialTeam ? 1 : 128;
  Kokkos::parallel_for("femxdem::RevBatch::replicate::copy_rows",
                       Kokkos::TeamPolicy<ExecSpace>(space_, m, teamSize), k);
  space_.fence();
  checkKernelLaunch("replicate");
  for (int k2 = 0; k2 < m; ++k2) {
    impl_->particleCount[dst[k2]] = impl_->particleCount[src[k2]];
    impl_->timeStep[dst[k2]] = impl_->timeStep[src[k2]];
    impl_->servoGain[dst[k2]] = impl_->servoGain[src[k2]];
  }
  Kokkos::Profiling::popRegion();
}

template <class ExecSpace> auto RevBatch<ExecSpace>::views() const -> const Views& {
  return impl_->cur;
}
template <class ExecSpace> int RevBatch<ExecSpace>::particleCount(int rev) const {
  checkRev(rev);
  return impl_->particleCount[rev];
}

RevSummary summarize(const RevState& s) {
  RevSummary out;
  const int n = s.numParticles();
  out.particles = n;
  out.contacts = static_cast<int>(s.ci.size());
  std::vector<int> deg(n, 0);
  double area = 0;
  for (int i = 0; i < n; ++i)
    area += kPi * s.r[i] * s.r[i];
  out.packingFraction = area / std::abs(s.H[0] * s.H[3] - s.H[1] * s.H[2]);
  double sum = 0;
  out.minFn = out.contacts ? 1e300 : 0;
  out.maxFn = out.contacts ? -1e300 : 0;
  for (int c = 0; c < out.contacts; ++c) {
    deg[s.ci[c]]++, deg[s.cj[c]]++;
    out.cohesiveContacts += s.cohesive[c] != 0;
    out.tensileContacts += s.fn[c] < 0;
    out.minFn = std::min(out.minFn, s.fn[c]);
    out.maxFn = std::max(out.maxFn, s.fn[c]);
    sum += s.fn[c];
  }
  out.meanFn = out.contacts ? sum / out.contacts : 0;
  int kept = 0, keptContacts = 0;
  for (int i = 0; i < n; ++i)
    (deg[i] < 2 ? out.rattlers : kept)++;
  for (int c = 0; c < out.contacts; ++c)
    keptContacts += deg[s.ci[c]] >= 2 && deg[s.cj[c]] >= 2;
  out.coordination = kept ? 2.0 * keptContacts / kept : 0;
  out.coordinationAll = n ? 2.0 * out.contacts / n : 0;
  out.stress = s.stress;
  out.F = s.F;
  return out;
}

} // namespace femxdem::batch

// ---- Raw batch checkpoint (restart of a FEM x DEM run bit for bit) ----------------------

namespace femxdem::batch {
namespace {

constexpr std::int64_t kCheckpointVersion = 1;

template <class V> auto flat(const V& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  using T = typename V::non_const_value_type;
  return std::vector<T>(h.data(), h.data() + h.size()); // LayoutRight: (rev, item) row-major
}

// Dimensions of a View as HDF5 dims.
template <class V> std::vector<std::uint64_t> dimsOf(const V& v) {
  std::vector<std::uint64_t> d{static_cast<std::uint64_t>(v.extent(0))};
  if (V::rank > 1) d.push_back(static_cast<std::uint64_t>(v.extent(1)));
  return d;
}

template <class V, class T> void fill(const V& v, const std::vector<T>& data) {
  auto h = Kokkos::create_mirror_view(v);
  std::copy(data.begin(), data.end(), h.data());
  Kokkos::deep_copy(v, h);
}

} // namespace

template <class ExecSpace>
void RevBatch<ExecSpace>::writeCheckpoint(io::Hdf5File& f, const std::string& group) const {
  const auto& v = impl_->cur;
  const std::string g = group + "/";
  f.createGroup(group);
  f.writeAttribute(group, "format_version", kCheckpointVersion);
  f.writeAttribute(group, "num_revs", static_cast<std::int64_t>(config_.numRevs));
  f.writeAttribute(group, "max_particles", static_cast<std::int64_t>(config_.maxParticles));
  f.writeAttribute(group, "max_neighbours", static_cast<std::int64_t>(config_.maxNeighbours));
  f.writeAttribute(group, "kn", config_.params.kn());
  f.writeAttribute(group, "kt", config_.params.kt());
  f.writeAttribute(group, "fc", config_.params.fc());
  f.writeAttribute(group, "sigma0", config_.params.sigma0);
  f.writeAttribute(group, "mu", impl_->mu);
  f.writeAttribute(group, "cohesion_on_new", static_cast<std::int64_t>(impl_->cohesionOnNew));
  f.writeAttribute(group, "servo_inertial_cap", impl_->servoInertialCap);
  auto put = [&](const char* name, const auto& view) {
    f.write(g + name, flat(view), dimsOf(view));
  };
  put("sx", v.sx), put("sy", v.sy), put("vx", v.vx), put("vy", v.vy), put("omega", v.omega);
  put("radius", v.radius), put("inv_mass", v.invMass), put("inv_inertia", v.invInertia);
  put("sx_build", v.sxBuild), put("sy_build", v.syBuild), put("nb_count", v.nbCount);
  put("num_particles", v.numParticles), put("max_radius", v.maxRadius);
  put("time_step", v.timeStep), put("servo_gain", v.servoGain);
  put("cell_F", v.cellF), put("cell_H0", v.cellH0), put("cell_H_build", v.cellHBuild);
  put("stress", v.stress), put("unbalanced", v.unbalanced), put("rebuild_flag", v.rebuildFlag);
  put("phase", v.phase), put("error_flags", v.errorFlags);
  // Neighbour slots packed in their slot order (REV, particle, k < nbCount): the entries past
  // nbCount are never read (a rebuild looks only at k < nbCount), so they are not stored.
  // The slot Views are read through host mirrors (on the host backends the Views
  // themselves), not copied into vectors: at 80,000 REVs they are about 10 GB, of which
  // the used slots are a sixth.
  const auto count = flat(v.nbCount), np = flat(v.numParticles);
  const auto nbJ = downloadAll(v.nbJ);
  const auto nbFt = downloadAll(v.nbFt);
  const auto nbFlag = downloadAll(v.nbFlag);
  const int P = config_.maxParticles, cap = config_.maxNeighbours;
  const std::size_t slots = static_cast<std::size_t>(P) * cap;
  std::size_t used = 0;
  for (int r = 0; r < config_.numRevs; ++r)
    for (int i = 0; i < np[r]; ++i)
      used += static_cast<std::size_t>(count[static_cast<std::size_t>(r) * P + i]);
  std::vector<std::int32_t> j(used);
  std::vector<double> ft(used);
  std::vector<std::uint8_t> flag(used);
  std::size_t e = 0;
  for (int r = 0; r < config_.numRevs; ++r)
    for (int i = 0; i < np[r]; ++i)
      for (int k = 0; k < count[static_cast<std::size_t>(r) * P + i]; ++k, ++e) {
        const std::size_t s = r * slots + Impl::Views::slotIndex(i, k, P, cap);
        j[e] = nbJ.data()[s], ft[e] = nbFt.data()[s], flag[e] = nbFlag.data()[s];
      }
  f.write(g + "nb_j", j), f.write(g + "nb_ft", ft), f.write(g + "nb_flag", flag);
}

template <class ExecSpace>
void RevBatch<ExecSpace>::readCheckpoint(const io::Hdf5File& f, const std::string& group) {
  const std::string g = group + "/";
  auto bad = [&](const std::string& what) {
    throw RevBatchError(f.path() + ": batch checkpoint " + group + ": " + what);
  };
  if (f.readAttributeInt(group, "format_version") != kCheckpointVersion)
    bad("format version " + std::to_string(f.readAttributeInt(group, "format_version")) +
        " is not " + std::to_string(kCheckpointVersion));
  auto sameInt = [&](const char* name, int mine) {
    const auto theirs = f.readAttributeInt(group, name);
    if (theirs != mine)
      bad(std::string(name) + " = " + std::to_string(theirs) + " but this batch has " +
          std::to_string(mine));
  };
  sameInt("num_revs", config_.numRevs);
  sameInt("max_particles", config_.maxParticles);
  sameInt("max_neighbours", config_.maxNeighbours);
  for (auto [name, mine] : {std::pair<const char*, double>{"kn", config_.params.kn()},
                            {"kt", config_.params.kt()},
                            {"fc", config_.params.fc()},
                            {"sigma0", config_.params.sigma0}})
    if (f.readAttributeDouble(group, name) != mine)
      bad(std::string("contact parameter ") + name + " differs from this batch's");
  auto& v = impl_->cur;
  auto get = [&](const char* name, const auto& view) {
    using T = typename std::decay_t<decltype(view)>::non_const_value_type;
    std::vector<std::uint64_t> d;
    std::vector<T> data;
    if constexpr (std::is_same<T, double>::value)
      data = f.readDoubles(g + name, &d);
    else
      data = f.readInts(g + name, &d);
    if (d != dimsOf(view)) bad(std::string(name) + " has the wrong dimensions");
    fill(view, data);
  };
  get("sx", v.sx), get("sy", v.sy), get("vx", v.vx), get("vy", v.vy), get("omega", v.omega);
  get("radius", v.radius), get("inv_mass", v.invMass), get("inv_inertia", v.invInertia);
  get("sx_build", v.sxBuild), get("sy_build", v.syBuild), get("nb_count", v.nbCount);
  get("num_particles", v.numParticles), get("max_radius", v.maxRadius);
  get("time_step", v.timeStep), get("servo_gain", v.servoGain);
  get("cell_F", v.cellF), get("cell_H0", v.cellH0), get("cell_H_build", v.cellHBuild);
  get("stress", v.stress), get("unbalanced", v.unbalanced), get("rebuild_flag", v.rebuildFlag);
  get("phase", v.phase), get("error_flags", v.errorFlags);
  const auto count = flat(v.nbCount);
  const auto np = flat(v.numParticles);
  const auto j = f.readInts(g + "nb_j");
  const auto ft = f.readDoubles(g + "nb_ft");
  const auto flag = f.readBytes(g + "nb_flag");
  const int P = config_.maxParticles, cap = config_.maxNeighbours;
  const std::size_t slots = static_cast<std::size_t>(P) * cap;
  std::vector<std::int32_t> nbJ(config_.numRevs * slots, 0);
  std::vector<double> nbFt(nbJ.size(), 0.0);
  std::vector<std::uint8_t> nbFlag(nbJ.size(), 0);
  std::size_t e = 0;
  for (int r = 0; r < config_.numRevs; ++r) {
    if (np[r] < 0 || np[r] > P) bad("a REV has more particles than the capacity");
    for (int i = 0; i < np[r]; ++i) {
      const int c = count[static_cast<std::size_t>(r) * P + i];
      if (c < 0 || c > cap) bad("a neighbour count is outside [0, max_neighbours]");
      for (int k = 0; k < c; ++k, ++e) {
        if (e >= j.size() || ft.size() != j.size() || flag.size() != j.size())
          bad("the packed neighbour lists are shorter than the counts say");
        if (j[e] <= i || j[e] >= np[r]) bad("a neighbour index is outside (i, numParticles)");
        const std::size_t s = r * slots + Impl::Views::slotIndex(i, k, P, cap);
        nbJ[s] = j[e], nbFt[s] = ft[e], nbFlag[s] = flag[e];
      }
    }
  }
  if (e != j.size()) bad("the packed neighbour lists are longer than the counts say");
  fill(v.nbJ, nbJ), fill(v.nbFt, nbFt), fill(v.nbFlag, nbFlag);
  impl_->mu = f.readAttributeDouble(group, "mu");
  impl_->cohesionOnNew = f.readAttributeInt(group, "cohesion_on_new") != 0;
  impl_->servoInertialCap = f.readAttributeDouble(group, "servo_inertial_cap");
  const auto dt = flat(v.timeStep);
  for (int r = 0; r < config_.numRevs; ++r)
    impl_->particleCount[r] = np[r], impl_->timeStep[r] = dt[r];
  commit();
}

// After every member's definition: an explicit instantiation of the class instantiates
// the members defined before it, and nvcc refuses a member instantiated twice.
template class RevBatch<Kokkos::DefaultHostExecutionSpace>;
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
template class RevBatch<Kokkos::Serial>;
#endif
#ifdef KOKKOS_ENABLE_CUDA
template class RevBatch<Kokkos::Cuda>;
#endif

} // namespace femxdem::batch
