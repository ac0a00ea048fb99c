#include "batch/BiaxialTest.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace femxdem::batch {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool finite(const std::array<double, 4>& a) {
  return std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); });
}

// Smaller perpendicular width of the cell spanned by the columns of H (row-major).
double minWidth(const std::array<double, 4>& H) {
  const double det = std::abs(H[0] * H[3] - H[1] * H[2]);
  const double c1 = std::hypot(H[0], H[2]), c2 = std::hypot(H[1], H[3]);
  return std::min(det / c2, det / c1);
}

std::array<double, 4> mul(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  return {a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3], a[2] * b[0] + a[3] * b[2],
          a[2] * b[1] + a[3] * b[3]};
}

BiaxialPoint makePoint(const RevState& s, const RevParams& p) {
  const RevSummary sum = summarize(s);
  BiaxialPoint pt;
  pt.F = s.F;
  pt.eps1 = 1 - s.F[3];
  pt.epsV = 1 - (s.F[0] * s.F[3] - s.F[1] * s.F[2]);
  for (int c = 0; c < 4; ++c)
    pt.stress[c] = s.stress[c] / p.sigma0;
  const auto pr = principalStresses(pt.stress);
  pt.sigma1 = pr[0], pt.sigma2 = pr[1];
  pt.q = pr[0] - pr[1];
  pt.lateralError = pt.stress[0] - 1;
  pt.coordination = sum.coordination;
  pt.contacts = sum.contacts;
  pt.cohesiveContacts = sum.cohesiveContacts;
  pt.tensileContacts = sum.tensileContacts;
  pt.cohesiveFraction = sum.contacts ? double(sum.cohesiveContacts) / sum.contacts : 0.0;
  return pt;
}

const char* modeName(BiaxialMode m) {
  return m == BiaxialMode::Compression ? "compression" : "extension";
}

} // namespace

std::array<double, 2> principalStresses(const std::array<double, 4>& s) {
  const double c = 0.5 * (s[0] + s[3]), d = 0.5 * (s[0] - s[3]), t = 0.5 * (s[1] + s[2]);
  const double r = std::hypot(d, t);
  return {c + r, c - r};
}

MohrCoulomb mohrCoulombFit(double s1a, double s3a, double s1b, double s3b) {
  MohrCoulomb mc;
  const double pa = 0.5 * (s1a + s3a), ra = 0.5 * (s1a - s3a);
  const double pb = 0.5 * (s1b + s3b), rb = 0.5 * (s1b - s3b);
  if (!(std::abs(pa - pb) > 1e-12 * (std::abs(pa) + std::abs(pb)))) return mc;
  const double sinPhi = (ra - rb) / (pa - pb);
  if (!(std::abs(sinPhi) < 1)) return mc;
  const double cosPhi = std::sqrt(1 - sinPhi * sinPhi);
  mc.phiDegrees = std::asin(sinPhi) * 180 / kPi;
  mc.cohesion = (ra - pa * sinPhi) / cosPhi;
  mc.valid = std::isfinite(mc.phiDegrees) && std::isfinite(mc.cohesion);
  return mc;
}

void validateBiaxialOptions(const BiaxialOptions& o) {
  if (!(o.strain > 0 && o.strain < 0.9))
    throw RevBatchError("biaxial: --strain must be in (0, 0.9): |eps1| = 1 - F_yy is the "
                        "nominal axial strain");
  if (!(o.pointEvery > 0 && o.pointEvery <= o.strain))
    throw RevBatchError("biaxial: --point-every (strain between curve points) must be in "
                        "(0, strain]");
  if (!(o.servoTransits > 0) || !std::isfinite(o.servoTransits))
    throw RevBatchError("biaxial: the servo time (--servo-transits) must be a positive number "
                        "of wave transits");
  if (!(o.lostControl > 0) || !std::isfinite(o.lostControl))
    throw RevBatchError("biaxial: the lost-control threshold must be a positive fraction");
}

template <class ExecSpace>
BiaxialResult runBiaxial(const RevState& start, const BiaxialOptions& o, const DemControls& ctl,
                         const std::function<void(const BiaxialPoint&)>& onPoint, ExecSpace space) {
  validateBiaxialOptions(o);
  if (start.numParticles() < 16) throw RevBatchError("biaxial: the REV has fewer than 16 discs");
  const RevParams& p = start.params;
  typename RevBatch<ExecSpace>::Config cfg;
  cfg.numRevs = 1;
  cfg.maxParticles = start.numParticles();
  cfg.params = p;
  cfg.controls = ctl;
  cfg.controls.servoTransits = o.servoTransits;
  RevBatch<ExecSpace> batch(cfg, space);
  batch.load(0, start);

  BiaxialResult res;
  res.final = batch.extract(0);
  res.final.seed = start.seed;
  res.final.prepared = start.prepared;
  res.final.stress = start.stress;
  auto report = [&](const BiaxialPoint& pt) {
    ++res.points;
    if (pt.q > res.peakQ) res.peakQ = pt.q, res.peakEps1 = pt.eps1;
    res.maxLateralError = std::max(res.maxLateralError, std::abs(pt.lateralError));
    if (pt.sigma2 < 0 && !res.tension) res.tension = true, res.tensionEps1 = pt.eps1;
    res.minSigma2 = res.points == 1 ? pt.sigma2 : std::min(res.minSigma2, pt.sigma2);
    res.maxTensileContacts = std::max(res.maxTensileContacts, pt.tensileContacts);
    if (onPoint) onPoint(pt);
  };
  BiaxialPoint last = makePoint(res.final, p);
  report(last);

  const double sign = o.mode == BiaxialMode::Compression ? -1.0 : 1.0; // dF_yy per strain
  // The test may go on from a REV already strained along its axis (the final state of an
  // earlier test): eps1 = 1 - F_yy counts from preparation, so the points go on from there
  // in the test's direction. A REV strained the other way, or already at the asked strain,
  // is refused: |eps1| would first have to fall, and the curve would not be one test.
  const double reached = -sign * last.eps1; // |eps1| so far, negative: strained the other way
  if (reached < -1e-12 || reached >= o.strain - 1e-12) {
    std::ostringstream m;
    m << "biaxial " << modeName(o.mode) << ": the REV is at eps1 = 1 - F_yy = " << last.eps1
      << " already; ";
    if (reached < 0)
      m << "a " << modeName(o.mode) << " test from it would first undo that strain. Start "
        << "from a prepared REV (eps1 = 0) or from one strained in " << modeName(o.mode);
    else
      m << "--strain " << o.strain << " is the |eps1| at the end of the test, counted from "
        << "preparation: ask for more than " << reached;
    throw RevBatchError(m.str());
  }
  RevLoading load;
  load.stressMask = 1u | (o.freeShear ? 2u : 0u);
  load.stressTarget = {p.sigma0, 0, 0, 0};
  load.relax = false;
  double rmax = 0;
  for (double r : start.r)
    rmax = std::max(rmax, r);
  const double reach = 2 * rmax + batch.skin() * p.meanDiameter; // the kernel's interaction range
  const double a = p.meanDiameter, rateScale = a * std::sqrt(p.density / p.sigma0);
  const double dt = batch.timeStep(0);
  const auto t0 = std::chrono::steady_clock::now();
  const int total = static_cast<int>(std::ceil(o.strain / o.pointEvery - 1e-9));
  // The next point beyond the start (a point within 1e-6 of a spacing of it is the start).
  const int first = static_cast<int>(std::floor(reached / o.pointEvery + 1e-6)) + 1;
  double lastDEps = 0, lastDF[2] = {0, 0}; // the feed-forward's increment before
  for (int k = first; k <= total; ++k) {
    const double target = std::min(o.strain, k * o.pointEvery);
    const double dEps = target - std::abs(last.eps1);
    auto endWith = [&](BiaxialEnd e, const std::string& why) {
      std::ostringstream m;
      m << "biaxial " << modeName(o.mode) << " stopped at eps1 = " << last.eps1
        << " (asked: " << sign * -o.strain << "): " << why;
      res.end = e;
      res.message = m.str();
    };
    // The cell after this increment, with F_xx extrapolated from the last one: the
    // kernel refuses cells narrower than twice the interaction range.
    std::array<double, 4> Fnext = last.F;
    Fnext[3] += sign * dEps;
    const double widthNext = minWidth(mul(Fnext, start.H0));
    if (widthNext < 2.2 * reach) {
      std::ostringstream m;
      m << "the periodic cell would become " << widthNext << " wide, under twice the "
        << "interaction range 2 (2 R_max + skin) = " << 2 * reach << ": the sample of "
        << start.numParticles()
        << " discs cannot be deformed further; use more discs or a smaller --strain";
      endWith(BiaxialEnd::CellDegenerate, m.str());
      break;
    }
    load.dF = {0, 0, 0, sign * dEps};
    if (o.servoFeedForward && lastDEps > 0) // the last increment's lateral motion, rescaled
      for (int c : {0, 1})
        if (load.stressMask & (1u << c)) load.dF[c] = lastDF[c] * (dEps / lastDEps);
    batch.impose({load});
    AdvanceReport rep;
    try {
      // A deformation phase of ceil(dEps / (eps_dot dt)) steps; it ends the advance.
      rep = batch.advance(
          std::int64_t(4) * static_cast<std::int64_t>(std::ceil(dEps / (batch.strainRate() * dt))) +
          100);
    } catch (const RevBatchError& e) {
      endWith(BiaxialEnd::EngineError, std::string("the DEM stopped: ") + e.what());
      break;
    }
    res.steps += rep.maxStepsOneRev;
    res.particleSteps += rep.particleSteps;
    RevState s = batch.extract(0);
    BiaxialPoint pt = makePoint(s, p);
    pt.steps = res.steps;
    const double time = rep.maxStepsOneRev * dt;
    if (time > 0) {
      const double exx = std::abs(std::log(pt.F[0] / last.F[0])) / time;
      const double eyy = std::abs(std::log(pt.F[3] / last.F[3])) / time;
      pt.inertialNumber = std::max(exx, eyy) * rateScale;
    }
    const bool ok = finite(pt.stress) && finite(pt.F) && std::isfinite(pt.q) &&
                    pt.F[0] * pt.F[3] - pt.F[1] * pt.F[2] > 0;
    if (!ok) {
      endWith(BiaxialEnd::EngineError, "the DEM returned a non-finite stress or cell");
      break;
    }
    if (std::abs(pt.lateralError) > o.lostControl || pt.contacts < start.numParticles() / 2) {
      std::ostringstream m;
      m << "sigma_xx / sigma0 = " << pt.stress[0] << " with " << pt.contacts
        << " contacts at eps1 = " << pt.eps1
        << ": the sample can no longer carry the lateral stress sigma0 (complete failure); "
           "the curve ends at the last point held";
      endWith(BiaxialEnd::LostControl, m.str());
      break;
    }
    report(pt);
    for (int c : {0, 1})
      lastDF[c] = pt.F[c] - last.F[c];
    lastDEps = dEps;
    s.seed = start.seed;
    s.prepared = start.prepared;
    res.final = std::move(s);
    last = pt;
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

template BiaxialResult runBiaxial(const RevState&, const BiaxialOptions&, const DemControls&,
                                  const std::function<void(const BiaxialPoint&)>&,
                                  Kokkos::DefaultHostExecutionSpace);
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
template BiaxialResult runBiaxial(const RevState&, const BiaxialOptions&, const DemControls&,
                                  const std::function<void(const BiaxialPoint&)>&, Kokkos::Serial);
#endif
#ifdef KOKKOS_ENABLE_CUDA
template BiaxialResult runBiaxial(const RevState&, const BiaxialOptions&, const DemControls&,
                                  const std::function<void(const BiaxialPoint&)>&, Kokkos::Cuda);
#endif

} // namespace femxdem::batch
