#include "batch/RevPreparation.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace femxdem::batch {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Uniform double in [0,1) from 53 random bits (identical on every platform).
double unit(std::mt19937_64& g) {
  return static_cast<double>(g() >> 11) * 0x1.0p-53;
}
} // namespace

RevState generateLoosePacking(const RevParams& params, int n, std::uint64_t seed, double phi) {
  if (n < 16) {
    std::ostringstream m;
    m << "--particles " << n << " is too small for a REV: use at least 16 (the paper uses 400)";
    throw RevBatchError(m.str());
  }
  if (n > kMaxParticlesPerRev) {
    std::ostringstream m;
    m << "--particles " << n << " is more than one REV can hold: at most " << kMaxParticlesPerRev
      << " discs (the paper uses 400)";
    throw RevBatchError(m.str());
  }
  if (!(params.radiusRatio >= 1) || !std::isfinite(params.radiusRatio))
    throw RevBatchError("radius ratio R_max/R_min must be a finite number >= 1");
  if (!(params.meanDiameter > 0) || !std::isfinite(params.meanDiameter))
    throw RevBatchError("mean diameter must be positive");
  if (!(phi > 0.05 && phi <= 0.6))
    throw RevBatchError("initial packing fraction must be in (0.05, 0.6]");
  std::mt19937_64 rng(seed);
  // Uniform radii with mean radius a/2: R_min + R_max = a.
  const double rmin = params.meanDiameter / (1 + params.radiusRatio);
  const double rmax = rmin * params.radiusRatio;
  RevState s;
  s.params = params;
  s.seed = seed;
  s.r.resize(n);
  double area = 0;
  for (int i = 0; i < n; ++i) {
    s.r[i] = rmin + (rmax - rmin) * unit(rng);
    area += kPi * s.r[i] * s.r[i];
  }
  const double L = std::sqrt(area / phi);
  s.H = {L, 0, 0, L};
  s.H0 = s.H;
  s.F = {1, 0, 0, 1};
  // Random sequential addition, largest first, on a periodic grid of bins of size >= 2 R_max.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i)
    order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return s.r[a] > s.r[b]; });
  const int nbFit = static_cast<int>(L / (2 * rmax));
  const int nb = nbFit >= 3 ? nbFit : 1; // a 3x3 stencil needs 3 distinct bins per axis
  const double bin = L / nb;
  std::vector<std::vector<int>> bins(static_cast<std::size_t>(nb) * nb);
  s.x.assign(n, 0), s.y.assign(n, 0);
  auto wrapd = [L](double d) { return d - L * std::floor(d / L + 0.5); };
  for (int i : order) {
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double x = L * unit(rng), y = L * unit(rng);
      const int bx = std::min(nb - 1, static_cast<int>(x / bin));
      const int by = std::min(nb - 1, static_cast<int>(y / bin));
      bool free = true;
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dx = -1; dx <= 1 && free; ++dx) {
          const auto& b = bins[((bx + dx + nb) % nb) + nb * ((by + dy + nb) % nb)];
          for (int j : b) {
            const double ex = wrapd(s.x[j] - x), ey = wrapd(s.y[j] - y);
            const double rr = s.r[i] + s.r[j];
            if (ex * ex + ey * ey < rr * rr) {
              free = false;
              break;
            }
          }
          if (nb == 1) dx = dy = 2; // one bin holds everything: one pass is enough
        }
      if (free) {
        s.x[i] = x, s.y[i] = y;
        bins[bx + nb * by].push_back(i);
        placed = true;
      }
    }
    if (!placed) throw RevBatchError("random placement failed: lower the initial packing fraction");
  }
  s.vx.assign(n, 0), s.vy.assign(n, 0), s.omega.assign(n, 0);
  return s;
}

void validatePacking(const RevState& s, double maxOverlap, PackingSource source) {
  const bool csv = source == PackingSource::Csv;
  const int n = s.numParticles();
  if (n < 16) {
    std::ostringstream m;
    m << "packing has " << n << " discs: a REV needs at least 16";
    throw RevBatchError(m.str());
  }
  if (n > kMaxParticlesPerRev) {
    std::ostringstream m;
    m << "packing has " << n << " discs: a REV holds at most " << kMaxParticlesPerRev;
    throw RevBatchError(m.str());
  }
  if (s.x.size() != s.r.size() || s.y.size() != s.r.size())
    throw RevBatchError("packing: x, y and r columns differ in length");
  const double det = s.H[0] * s.H[3] - s.H[1] * s.H[2];
  if (!(det > 0) || !std::isfinite(det))
    throw RevBatchError(csv ? "packing: the cell must have positive, finite size (--cell LX,LY)"
                            : "the cell matrix H must have a positive, finite determinant");
  double rmax = 0;
  for (int i = 0; i < n; ++i) {
    if (!(s.r[i] > 0) || !std::isfinite(s.r[i]) || !std::isfinite(s.x[i]) ||
        !std::isfinite(s.y[i])) {
      std::ostringstream m;
      m << "packing: disc " << i;
      if (csv) m << " (line " << i + 2 << " of a CSV with header)";
      m << " has r = " << s.r[i] << ", x = " << s.x[i] << ", y = " << s.y[i]
        << ": radii must be positive, coordinates finite";
      throw RevBatchError(m.str());
    }
    rmax = std::max(rmax, s.r[i]);
  }
  // Overlaps, all pairs through a bin grid in reduced coordinates.
  const auto& H = s.H;
  const double Hi[4] = {H[3] / det, -H[1] / det, -H[2] / det, H[0] / det};
  std::vector<double> sx(n), sy(n);
  for (int i = 0; i < n; ++i) {
    sx[i] = Hi[0] * s.x[i] + Hi[1] * s.y[i];
    sy[i] = Hi[2] * s.x[i] + Hi[3] * s.y[i];
    sx[i] -= std::floor(sx[i]), sy[i] -= std::floor(sy[i]);
  }
  const double w1 = det / std::hypot(H[1], H[3]), w2 = det / std::hypot(H[0], H[2]);
  if (2 * rmax > 0.5 * std::min(w1, w2))
    throw RevBatchError(csv ? "packing: the cell is smaller than four of its largest discs "
                              "across; use a larger cell or more discs"
                            : "the cell is narrower than four of its largest discs across (a "
                              "REV deformed further than its cell can follow)");
  const int n1 = std::max(1, static_cast<int>(w1 / (2 * rmax)));
  const int n2 = std::max(1, static_cast<int>(w2 / (2 * rmax)));
  std::vector<std::vector<int>> bins(static_cast<std::size_t>(n1) * n2);
  auto binOf = [&](int i) {
    return std::min(n1 - 1, static_cast<int>(sx[i] * n1)) +
           n1 * std::min(n2 - 1, static_cast<int>(sy[i] * n2));
  };
  for (int i = 0; i < n; ++i)
    bins[binOf(i)].push_back(i);
  for (int i = 0; i < n; ++i) {
    const int b = binOf(i), b1 = b % n1, b2 = b / n1;
    for (int d2 = (n2 < 3 ? 0 : -1); d2 <= (n2 < 3 ? 0 : 1); ++d2)
      for (int d1 = (n1 < 3 ? 0 : -1); d1 <= (n1 < 3 ? 0 : 1); ++d1) {
        const int c1 = n1 < 3 ? -1 : (b1 + d1 + n1) % n1;
        const int c2 = n2 < 3 ? -1 : (b2 + d2 + n2) % n2;
        for (std::size_t bb = 0; bb < bins.size(); ++bb) {
          if (c1 >= 0 && static_cast<int>(bb % n1) != c1) continue;
          if (c2 >= 0 && static_cast<int>(bb / n1) != c2) continue;
          for (int j : bins[bb]) {
            if (j <= i) continue;
            double dx = sx[j] - sx[i], dy = sy[j] - sy[i];
            dx -= std::floor(dx + 0.5), dy -= std::floor(dy + 0.5);
            const double lx = H[0] * dx + H[1] * dy, ly = H[2] * dx + H[3] * dy;
            const double overlap = s.r[i] + s.r[j] - std::sqrt(lx * lx + ly * ly);
            if (overlap > maxOverlap * std::min(s.r[i], s.r[j])) {
              std::ostringstream m;
              m << "packing: discs " << i << " and " << j << " overlap by " << overlap
                << ", more than " << maxOverlap << " of the smaller radius; "
                << (csv ? "the packing is not a valid starting state (check units and the "
                          "--cell size)"
                        : "no REV at equilibrium overlaps so much: the file is damaged");
              throw RevBatchError(m.str());
            }
          }
        }
      }
  }
}

namespace {
void accumulate(AdvanceReport& total, const AdvanceReport& part) {
  total.launches += part.launches;
  total.revSteps += part.revSteps;
  total.particleSteps += part.particleSteps;
  total.maxStepsOneRev += part.maxStepsOneRev; // exact for one REV, an upper bound otherwise
  total.seconds += part.seconds;
  total.notConverged += part.notConverged;
  total.halted.insert(total.halted.end(), part.halted.begin(), part.halted.end());
}

std::vector<RevLoading> isotropicLoading(int revs, double s0) {
  std::vector<RevLoading> isotropic(revs);
  for (auto& l : isotropic) {
    // sigma = sigma0 I: xx, yy at sigma0 and the shear stress at zero through F_xy; F_yx
    // stays fixed, which excludes a rigid rotation of the cell.
    l.stressMask = 1u | 2u | 8u;
    l.stressTarget = {s0, 0, 0, s0};
  }
  return isotropic;
}
} // namespace

template <class ExecSpace>
AdvanceReport compactIsotropic(RevBatch<ExecSpace>& batch, std::int64_t maxSteps) {
  const auto& ctl = batch.config().controls;
  const auto& par = batch.params();
  const double s0 = par.sigma0;
  if (!(ctl.compactionBand >= 0 && ctl.compactionBand < 1))
    throw RevBatchError("compaction band must be in [0, 1): the fraction of sigma0 below the "
                        "target where the compaction servo leaves its rate cap");
  if (!(ctl.compactionInertial > 0) || ctl.compactionInertial > 1e-1)
    throw RevBatchError("compaction inertial number must be in (0, 0.1]");
  const auto isotropic = isotropicLoading(batch.size(), s0);
  AdvanceReport rep;
  // Stage 1: frictionless compaction gives a dense packing (paper §3: "dense").
  batch.setFriction(0.0);
  // BondStage::Loose: the attraction acts from the first contact of the gas on.
  batch.setCohesionOnNewContacts(ctl.bonds == BondStage::Loose);
  batch.setServoInertialCap(ctl.compactionInertial);
  if (ctl.compactionBand > 0) {
    // A gain independent of the cell size: the cell shrinks at the capped rate (inertial
    // number compactionInertial, the same strain per step for every N) until the stress is
    // within the band of sigma0. Its loop gain per step, gain * E_est * dt with E_est = k_n/2
    // (the stress change per unit strain of an affine step), must stay well below 1 or the
    // servo overshoots every step: refuse bands that put it above 0.4.
    const double capRate = ctl.compactionInertial * std::sqrt(s0 / par.density) / par.meanDiameter;
    const double gain = capRate / (ctl.compactionBand * s0);
    double dtMax = 0;
    for (int r = 0; r < batch.size(); ++r)
      dtMax = std::max(dtMax, batch.timeStep(r));
    if (gain * 0.5 * par.kn() * dtMax > 0.4) {
      std::ostringstream m;
      m << "compaction band " << ctl.compactionBand << " makes the servo overshoot (loop gain "
        << gain * 0.5 * par.kn() * dtMax << " per step, at most 0.4): use a band of at least "
        << ctl.compactionBand * gain * 0.5 * par.kn() * dtMax / 0.4;
      throw RevBatchError(m.str());
    }
    batch.setServoGain(gain);
  }
  // 1a, compaction: from the loose gas until every REV's mean stress first reaches
  // (1 - kCompactedFraction) sigma0, in chunks of a few check intervals (the split only serves
  // the report: the loading is the same servo throughout, and the chunks are multiples of the
  // check interval, so the trajectory is the one of a single advance).
  constexpr double kCompactedFraction = 0.1;
  const std::int64_t chunk = 8 * static_cast<std::int64_t>(ctl.checkEvery);
  std::vector<char> compacted(batch.size(), 0);
  for (;;) {
    bool all = true;
    const auto st = batch.stresses();
    for (int r = 0; r < batch.size(); ++r) {
      if (batch.particleCount(r) == 0) continue;
      compacted[r] = compacted[r] || 0.5 * (st[r][0] + st[r][3]) >= (1 - kCompactedFraction) * s0;
      all = all && compacted[r];
    }
    if (all) break;
    if (rep.maxStepsOneRev >= maxSteps) {
      ++rep.notConverged; // never reached the confining stress
      break;
    }
    batch.impose(isotropic); // continues the motion: a halted REV is resumed
    auto part = batch.advance(std::min(chunk, maxSteps - rep.maxStepsOneRev));
    part.notConverged = 0;
    accumulate(rep, part);
  }
  return rep;
}

template <class ExecSpace>
PreparationReport prepareIsotropic(RevBatch<ExecSpace>& batch, std::int64_t maxSteps) {
  const auto& ctl = batch.config().controls;
  const auto& par = batch.params();
  const auto isotropic = isotropicLoading(batch.size(), par.sigma0);
  PreparationReport rep;
  rep.compaction = compactIsotropic(batch, maxSteps);
  // 1b, relaxation: the same servo until the packing is dense and nearly at rest (unbalanced
  // force and |sigma - sigma0 I| within compactionTol). Even so it takes tens of elastic-wave
  // transits of the cell, so its step count grows at least like the cell size (sqrt(N)); see
  // docs/rev-engine.md.
  if (!(ctl.compactionTol >= 0 && ctl.compactionTol < 1))
    throw RevBatchError("compaction tolerance must be in [0, 1) (0: the final tolerances)");
  if (ctl.compactionTol > 0) batch.setEquilibriumTolerances(ctl.compactionTol, ctl.compactionTol);
  batch.impose(isotropic);
  rep.relaxation = batch.advance(maxSteps);
  batch.setEquilibriumTolerances(ctl.unbalancedTol, ctl.stressTol);
  batch.setServoInertialCap(ctl.maxServoInertial);
  batch.resetServoGain();
  // Stage 2: friction and cohesion on every contact, re-equilibrated at sigma0.
  const bool bondsToNewContacts =
      ctl.bonds != BondStage::DenseContacts && ctl.bonds != BondStage::Frictionless;
  if (!bondsToNewContacts) {
    // The bonds of the dense frictionless packing alone: every contact touching now (f_n > 0,
    // there is no cohesion yet) becomes cohesive, and no contact made later does.
    for (int r = 0; r < batch.size(); ++r) {
      if (batch.particleCount(r) == 0) continue;
      RevState s = batch.extract(r);
      for (std::size_t c = 0; c < s.fn.size(); ++c)
        s.cohesive[c] = s.fn[c] > 0;
      batch.load(r, s);
    }
  }
  if (ctl.bonds == BondStage::Frictionless) {
    batch.setCohesionOnNewContacts(false);
    batch.impose(isotropic);
    accumulate(rep.relaxation, batch.advance(maxSteps));
  }
  batch.setFriction(par.mu);
  batch.setCohesionOnNewContacts(bondsToNewContacts);
  batch.impose(isotropic);
  rep.cohesion = batch.advance(maxSteps);
  // A pair that came into touch in the very last position update of a REV has had no force
  // evaluation yet, so no cohesion (seen once among 45500 contacts of 22500 discs). Relax
  // again, cohesion still on, until every touching contact is cohesive (paper Fig. 5).
  for (int again = 0; again < 3 && bondsToNewContacts; ++again) {
    bool all = true;
    for (int r = 0; r < batch.size(); ++r) {
      if (batch.particleCount(r) == 0) continue;
      const auto sum = batch.summary(r);
      all = all && sum.cohesiveContacts == sum.contacts;
    }
    if (all) break;
    batch.impose(isotropic);
    accumulate(rep.cohesion, batch.advance(maxSteps));
  }
  // End of preparation: from now on new contacts get no cohesion.
  batch.setCohesionOnNewContacts(false);
  batch.stopMotion();
  for (int r = 0; r < batch.size(); ++r) {
    RevState s = batch.extract(r);
    s.H0 = s.H;
    s.F = {1, 0, 0, 1};
    s.prepared = true;
    batch.load(r, s);
  }
  rep.notConverged =
      rep.compaction.notConverged + rep.relaxation.notConverged + rep.cohesion.notConverged;
  return rep;
}

void setMeanDiameterFromRadii(RevState& s) {
  double sumD = 0;
  for (double r : s.r)
    sumD += 2 * r;
  if (!s.r.empty()) s.params.meanDiameter = sumD / s.r.size();
}

template <class ExecSpace>
std::vector<RevState> prepareFromSeeds(const RevParams& params, int particles,
                                       const std::vector<std::uint64_t>& seeds,
                                       const DemControls& controls, std::int64_t maxStepsPerStage) {
  const int k = static_cast<int>(seeds.size());
  if (k < 1) throw RevBatchError("prepareFromSeeds: no seed given");
  typename RevBatch<ExecSpace>::Config cfg;
  cfg.numRevs = k;
  cfg.maxParticles = particles;
  cfg.params = params;
  cfg.controls = controls;
  RevBatch<ExecSpace> batch(cfg);
  for (int r = 0; r < k; ++r) {
    batch.load(r, generateLoosePacking(params, particles, seeds[r]));
  }
  const auto rep = prepareIsotropic(batch, maxStepsPerStage);
  if (rep.notConverged > 0) {
    std::ostringstream m;
    m << rep.notConverged << " of " << k
      << " REVs did not reach equilibrium within the step limit of a preparation stage ("
      << maxStepsPerStage << "); raise --max-steps";
    throw RevBatchError(m.str());
  }
  std::vector<RevState> out(k);
  for (int r = 0; r < k; ++r) {
    out[r] = batch.extract(r);
    out[r].seed = seeds[r];
    out[r].prepared = true;
  }
  return out;
}

template <class ExecSpace>
std::vector<RevState>
prestressRevs(const std::vector<RevState>& revs, const std::vector<std::array<double, 4>>& target,
              const DemControls& controls, std::int64_t maxSteps, AdvanceReport* report) {
  if (revs.empty()) return {};
  if (target.size() != revs.size()) throw RevBatchError("prestressRevs: one target stress per REV");
  typename RevBatch<ExecSpace>::Config cfg;
  cfg.numRevs = static_cast<int>(revs.size());
  for (const auto& r : revs) {
    if (!r.prepared) throw RevBatchError("prestressRevs: the REVs must be prepared states");
    cfg.maxParticles = std::max(cfg.maxParticles, r.numParticles());
  }
  cfg.params = revs[0].params;
  cfg.controls = controls;
  RevBatch<ExecSpace> batch(cfg);
  std::vector<RevLoading> loading(revs.size());
  for (std::size_t k = 0; k < revs.size(); ++k) {
    const auto& t = target[k];
    if (!(std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[3])) || t[1] != t[2])
      throw RevBatchError("prestressRevs: target stress " + std::to_string(k) +
                          " is not a finite symmetric stress");
    batch.load(static_cast<int>(k), revs[k]);
    loading[k].stressMask = 1u | 2u | 8u; // as isotropicLoading: F_yx held, no rotation
    loading[k].stressTarget = {t[0], t[1], 0.0, t[3]};
  }
  batch.setFriction(cfg.params.mu);
  batch.setCohesionOnNewContacts(false);
  batch.impose(loading);
  const AdvanceReport rep = batch.advance(maxSteps);
  if (report) *report = rep;
  if (rep.notConverged > 0) {
    std::ostringstream m;
    m << rep.notConverged << " of " << revs.size()
      << " REVs did not come to rest at their initial stress within " << maxSteps
      << " DEM steps each; raise --max-steps, or start from a state nearer their sigma0";
    throw RevBatchError(m.str());
  }
  batch.stopMotion();
  std::vector<RevState> out(revs.size());
  for (std::size_t k = 0; k < revs.size(); ++k) {
    RevState s = batch.extract(static_cast<int>(k));
    s.H0 = s.H;
    s.F = {1, 0, 0, 1};
    s.seed = revs[k].seed;
    s.prepared = true;
    out[k] = std::move(s);
  }
  return out;
}

template std::vector<RevState>
prestressRevs<Kokkos::DefaultHostExecutionSpace>(const std::vector<RevState>&,
                                                 const std::vector<std::array<double, 4>>&,
                                                 const DemControls&, std::int64_t, AdvanceReport*);
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
template std::vector<RevState>
prestressRevs<Kokkos::Serial>(const std::vector<RevState>&,
                              const std::vector<std::array<double, 4>>&, const DemControls&,
                              std::int64_t, AdvanceReport*);
#endif
#ifdef KOKKOS_ENABLE_CUDA
template std::vector<RevState>
prestressRevs<Kokkos::Cuda>(const std::vector<RevState>&, const std::vector<std::array<double, 4>>&,
                            const DemControls&, std::int64_t, AdvanceReport*);
#endif

template std::vector<RevState> prepareFromSeeds<Kokkos::DefaultHostExecutionSpace>(
    const RevParams&, int, const std::vector<std::uint64_t>&, const DemControls&, std::int64_t);
#ifdef KOKKOS_ENABLE_CUDA
template std::vector<RevState> prepareFromSeeds<Kokkos::Cuda>(const RevParams&, int,
                                                              const std::vector<std::uint64_t>&,
                                                              const DemControls&, std::int64_t);
#endif
template PreparationReport prepareIsotropic(RevBatch<Kokkos::DefaultHostExecutionSpace>&,
                                            std::int64_t);
template AdvanceReport compactIsotropic(RevBatch<Kokkos::DefaultHostExecutionSpace>&, std::int64_t);
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
template PreparationReport prepareIsotropic(RevBatch<Kokkos::Serial>&, std::int64_t);
template AdvanceReport compactIsotropic(RevBatch<Kokkos::Serial>&, std::int64_t);
#endif
#ifdef KOKKOS_ENABLE_CUDA
template PreparationReport prepareIsotropic(RevBatch<Kokkos::Cuda>&, std::int64_t);
template AdvanceReport compactIsotropic(RevBatch<Kokkos::Cuda>&, std::int64_t);
#endif

} // namespace femxdem::batch
