#include "coupling/DemMaterial.hpp"

#include "io/Hdf5File.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace femxdem::coupling {

std::array<double, 4> femCauchy(const std::array<double, 4>& s) {
  const double shear = -0.5 * (s[1] + s[2]);
  return {-s[0], shear, shear, -s[3]};
}

std::array<double, 16> femTangent(const batch::Tangent& T) {
  std::array<double, 16> C{};
  for (int b = 0; b < 4; ++b) {
    C[0 * 4 + b] = -T[0 * 4 + b];
    C[3 * 4 + b] = -T[3 * 4 + b];
    const double shear = -0.5 * (T[1 * 4 + b] + T[2 * 4 + b]);
    C[1 * 4 + b] = shear;
    C[2 * 4 + b] = shear;
  }
  return C;
}

template <class ExecSpace>
DemMaterial<ExecSpace>::DemMaterial(const std::vector<batch::RevState>& revs,
                                    const DemMaterialOptions& options)
    : points_(revs.size()), numerical_(options.numericalCopies), options_(options) {
  if (revs.empty()) throw std::invalid_argument("DemMaterial: no REV given");
  if (options.continueIterates && options.numericalCopies)
    throw std::invalid_argument("REVs that go on from the last iterate take the frozen or "
                                "initial tangent only (the numerical tangent's copies start "
                                "from the committed REVs)");
  layout_.points = static_cast<int>(points_);
  layout_.differences = options.numerical.differences;
  int cap = 0;
  for (std::size_t g = 0; g < revs.size(); ++g) {
    if (!revs[g].prepared) {
      std::ostringstream m;
      m << "the REV of Gauss point " << options.firstPoint + g
        << " is not a prepared state: make it with `femxdem rev prepare`";
      throw std::invalid_argument(m.str());
    }
    for (int c = 0; c < 4; ++c)
      if (std::abs(revs[g].F[c] - (c == 0 || c == 3 ? 1.0 : 0.0)) > 1e-12)
        throw std::invalid_argument("a REV given to the FEM must be at F = I (its prepared "
                                    "state), as every Gauss point starts undeformed");
    cap = std::max(cap, revs[g].numParticles());
  }
  typename batch::RevBatch<ExecSpace>::Config cfg;
  cfg.numRevs = numerical_ ? layout_.numRevs() : static_cast<int>(points_);
  cfg.maxParticles = cap;
  cfg.params = revs[0].params;
  cfg.controls = options.controls;
  batch_ = std::make_unique<batch::RevBatch<ExecSpace>>(cfg);
  for (std::size_t g = 0; g < points_; ++g) {
    const int base = baseSlot(static_cast<int>(g));
    batch_->load(base, revs[g]);
    if (numerical_)
      for (int k = 1; k < layout_.stride(); ++k)
        batch_->load(base + k, revs[g]);
  }
  // Loaded states are checked for equilibrium once (a few check intervals each).
  batch_->advance(options.maxStepsPerRev);
  batch_->commit();
  // (b) the elastic tangent of the initial REVs, computed once and kept.
  initialTangents_ = batch::frozenTangent(*batch_, baseSlots(), options.frozen).tangent;
  committedF_.assign(points_, {1, 0, 0, 1});
  trialF_ = committedF_;
  std::ostringstream n;
  const auto& p = cfg.params;
  n << "DEM REVs (" << cap << " discs, kappa " << p.kappa << ", mu " << p.mu << ", p* " << p.pstar
    << ")";
  params_ = n.str();
}

template <class ExecSpace> DemMaterial<ExecSpace>::~DemMaterial() = default;

template <class ExecSpace> std::string DemMaterial<ExecSpace>::name() const {
  return params_;
}

template <class ExecSpace>
void DemMaterial<ExecSpace>::evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                                      std::vector<double>* dCauchydF, int tangent) {
  if (F.size() != 4 * points_) throw std::invalid_argument("DemMaterial: F has the wrong size");
  const auto t0 = std::chrono::steady_clock::now();
  // After commit() and restore() the batch holds the committed state and trialF_ is its F,
  // so going on from the last iterate starts there too.
  const bool fromIterate = options_.continueIterates;
  if (!fromIterate) batch_->restore();
  std::vector<std::array<double, 4>> h(points_);
  for (std::size_t g = 0; g < points_; ++g)
    for (int c = 0; c < 4; ++c) {
      h[g][c] = F[4 * g + c] - (fromIterate ? trialF_[g][c] : committedF_[g][c]);
      trialF_[g][c] = F[4 * g + c];
      if (!std::isfinite(h[g][c])) {
        std::ostringstream m;
        m << "Gauss point " << options_.firstPoint + g << ": deformation gradient is not finite";
        throw fem::MaterialFailure(m.str());
      }
    }
  std::vector<std::array<double, 4>> stress;
  std::vector<batch::Tangent> T;
  const bool wantAuto = dCauchydF && tangent == 3;
  const bool wantNumerical = dCauchydF && (tangent == 0 || wantAuto);
  if (wantNumerical && !numerical_)
    throw std::invalid_argument("the numerical tangent needs the perturbed REV copies");
  batch::AdvanceReport rep;
  try {
    if (wantNumerical) {
      const auto ta = std::chrono::steady_clock::now();
      const double frozenBefore = stats_.tangentSeconds; // auto's fallback counts there
      auto res = numericalTangents(h, wantAuto, false);
      stats_.advanceSeconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count() -
          (stats_.tangentSeconds - frozenBefore);
      stress = res.stress;
      T = res.tangent;
      rep = res.report;
    } else {
      std::vector<std::array<double, 4>> all(batch_->size(), {0, 0, 0, 0});
      for (std::size_t g = 0; g < points_; ++g)
        all[baseSlot(static_cast<int>(g))] = h[g];
      const auto ta = std::chrono::steady_clock::now();
      batch_->imposeIncrement(all);
      rep = advanceBase();
      stats_.advanceSeconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count();
      if (rep.notConverged) throw fem::MaterialFailure(haltedMessage(rep));
      const auto all_stress = batch_->stresses();
      stress.resize(points_);
      for (std::size_t g = 0; g < points_; ++g)
        stress[g] = all_stress[baseSlot(static_cast<int>(g))];
      if (dCauchydF) {
        if (tangent == 2) {
          T = frozenTangents(all_stress);
        } else {
          T = initialTangents_;
        }
      }
    }
  } catch (const batch::RevBatchError& e) {
    throw fem::MaterialFailure(std::string("DEM: ") + e.what());
  }
  cauchy.resize(4 * points_);
  for (std::size_t g = 0; g < points_; ++g) {
    const auto s = femCauchy(stress[g]);
    for (int c = 0; c < 4; ++c)
      cauchy[4 * g + c] = s[c];
  }
  if (dCauchydF) fillTangents(T, *dCauchydF);
  countAdvance(rep, dCauchydF != nullptr);
  std::int64_t active = 0;
  for (std::size_t g = 0; g < points_; ++g)
    for (int c = 0; c < 4; ++c)
      if (h[g][c] != 0) {
        ++active;
        break;
      }
  stats_.lastActive = active;
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class ExecSpace>
batch::NumericalTangentResult
DemMaterial<ExecSpace>::numericalTangents(const std::vector<std::array<double, 4>>& h,
                                          bool autoFallback, bool baseHoldsTrial) {
  auto o = options_.numerical;
  o.maxStepsPerRev = options_.maxStepsPerRev;
  o.baseHoldsTrial = baseHoldsTrial;
  o.unjammed = unjammedRule();
  auto res = batch::numericalTangent(*batch_, layout_, h, o);
  // The unjammed base REVs: the copies of a base REV that holds its trial state are not
  // counted again.
  stats_.lastUnjammed = 0;
  for (int slot : res.report.unjammed)
    if (slot % layout_.stride() == 0) ++stats_.lastUnjammed;
  stats_.unjammed += stats_.lastUnjammed;
  if (autoFallback) {
    // The base REVs hold the trial state: its frozen-contact tangent where the numerical
    // one would make the Newton matrix indefinite.
    const auto frozen = frozenTangents(batch_->stresses());
    stats_.lastFallbacks = 0;
    for (std::size_t g = 0; g < points_; ++g)
      if (!(batch::minEigenSymmetricStrain(res.tangent[g]) > 0)) {
        res.tangent[g] = frozen[g];
        ++stats_.lastFallbacks;
      }
    stats_.fallbacks += stats_.lastFallbacks;
  }
  return res;
}

template <class ExecSpace>
void DemMaterial<ExecSpace>::trialTangent(const std::vector<double>& F,
                                          std::vector<double>& dCauchydF, int tangent) {
  if (F.size() != 4 * points_) throw std::invalid_argument("DemMaterial: F has the wrong size");
  for (std::size_t g = 0; g < points_; ++g)
    for (int c = 0; c < 4; ++c)
      if (F[4 * g + c] != trialF_[g][c])
        throw std::logic_error("DemMaterial::trialTangent: F is not that of the last evaluation");
  const auto t0 = std::chrono::steady_clock::now();
  if (tangent == 0 || tangent == 3) {
    // The perturbed copies start from the committed base states, as in evaluate(), and run
    // the perturbed increments; the base REVs already hold the trial state and stay (on the
    // host the tangent has the bits evaluate() with a tangent gives, for 4 of its 5 REVs).
    if (!numerical_)
      throw std::invalid_argument("the numerical tangent needs the perturbed REV copies");
    std::vector<std::array<double, 4>> h(points_);
    for (std::size_t g = 0; g < points_; ++g)
      for (int c = 0; c < 4; ++c)
        h[g][c] = trialF_[g][c] - committedF_[g][c];
    batch::NumericalTangentResult res;
    try {
      const double frozenBefore = stats_.tangentSeconds; // auto's fallback counts there
      res = numericalTangents(h, tangent == 3, true);
      stats_.advanceSeconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() -
          (stats_.tangentSeconds - frozenBefore);
    } catch (const batch::RevBatchError& e) {
      throw fem::MaterialFailure(std::string("DEM: ") + e.what());
    }
    fillTangents(res.tangent, dCauchydF);
    countAdvance(res.report, true);
    stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return;
  }
  if (tangent == 2) {
    try { // the base REVs hold the trial state
      fillTangents(frozenTangents(batch_->stresses()), dCauchydF);
    } catch (const batch::RevBatchError& e) {
      throw fem::MaterialFailure(std::string("DEM: ") + e.what());
    }
  } else {
    fillTangents(initialTangents_, dCauchydF);
  }
  stats_.tangentEvaluations += static_cast<std::int64_t>(points_);
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class ExecSpace>
void DemMaterial<ExecSpace>::countAdvance(const batch::AdvanceReport& rep, bool withTangents) {
  ++stats_.evaluations;
  if (withTangents) stats_.tangentEvaluations += static_cast<std::int64_t>(points_);
  stats_.revSteps += rep.revSteps;
  stats_.lockstepRevSteps += rep.maxStepsOneRev * batch_->config().numRevs;
  stats_.particleSteps += rep.particleSteps;
}

template <class ExecSpace>
std::vector<batch::Tangent>
DemMaterial<ExecSpace>::frozenTangents(const std::vector<std::array<double, 4>>& sigma) {
  // A REV without a contact network (its stress below the unjammed limit, as advanceBase
  // accepts it, in a trial or a committed state) has none to freeze: its tangent is zero,
  // and its CG would meet the mechanisms of a gas.
  const auto rule = unjammedRule();
  std::vector<int> slots;
  std::vector<std::size_t> at;
  for (std::size_t g = 0; g < points_; ++g) {
    const int slot = baseSlot(static_cast<int>(g));
    if (!rule.below(sigma[slot])) slots.push_back(slot), at.push_back(g);
  }
  std::vector<batch::Tangent> T(points_, batch::Tangent{});
  if (slots.empty()) return T;
  const auto t0 = std::chrono::steady_clock::now();
  const auto t = batch::frozenTangent(*batch_, slots, options_.frozen).tangent;
  stats_.tangentSeconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t k = 0; k < at.size(); ++k)
    T[at[k]] = t[k];
  return T;
}

template <class ExecSpace> batch::UnjammedRule DemMaterial<ExecSpace>::unjammedRule() const {
  batch::UnjammedRule rule;
  rule.checkSteps = options_.unjammedCheckSteps;
  rule.stressLimit = options_.unjammedStress * batch_->config().params.sigma0;
  return rule;
}

template <class ExecSpace> batch::AdvanceReport DemMaterial<ExecSpace>::advanceBase() {
  auto rep = batch_->advance(options_.maxStepsPerRev, unjammedRule());
  stats_.lastUnjammed = static_cast<std::int64_t>(rep.unjammed.size());
  stats_.unjammed += stats_.lastUnjammed;
  return rep;
}

template <class ExecSpace>
std::string DemMaterial<ExecSpace>::haltedMessage(const batch::AdvanceReport& rep) const {
  std::ostringstream m;
  m << rep.notConverged << " REV(s) did not reach equilibrium within " << options_.maxStepsPerRev
    << " DEM steps";
  // The state each was left in says why: a ratio still far above the tolerance with a
  // pressure near zero is a packing that lost its load-bearing network (a gas does not
  // settle at a fixed cell); one hovering at the tolerance is a slow creep.
  const int stride = slotsPerPoint();
  const double s0 = batch_->config().params.sigma0;
  const std::size_t shown = std::min<std::size_t>(rep.halted.size(), 3);
  for (std::size_t k = 0; k < shown; ++k) {
    const int slot = rep.halted[k];
    const auto s = batch_->summary(slot);
    m << (k ? "; " : " (") << "Gauss point " << options_.firstPoint + slot / stride;
    if (slot % stride) m << ", perturbed copy " << slot % stride;
    m << ": unbalanced ratio " << s.unbalanced << ", p/sigma0 "
      << 0.5 * (s.stress[0] + s.stress[3]) / s0 << ", " << s.contacts << " contacts, coordination "
      << s.coordination << ", packing fraction " << s.packingFraction;
  }
  if (shown) m << (rep.halted.size() > shown ? "; ...)" : ")");
  return m.str();
}

template <class ExecSpace> std::vector<int> DemMaterial<ExecSpace>::baseSlots() const {
  std::vector<int> bases(points_);
  for (std::size_t g = 0; g < points_; ++g)
    bases[g] = baseSlot(static_cast<int>(g));
  return bases;
}

template <class ExecSpace>
void DemMaterial<ExecSpace>::fillTangents(const std::vector<batch::Tangent>& T,
                                          std::vector<double>& dCauchydF) const {
  dCauchydF.resize(16 * points_);
  for (std::size_t g = 0; g < points_; ++g) {
    const auto C = femTangent(T[g]);
    for (int k = 0; k < 16; ++k)
      dCauchydF[16 * g + k] = C[k];
  }
}

template <class ExecSpace> void DemMaterial<ExecSpace>::commit() {
  batch_->commit();
  committedF_ = trialF_;
}

template <class ExecSpace> void DemMaterial<ExecSpace>::restore() {
  batch_->restore();
  trialF_ = committedF_;
}

template <class ExecSpace>
void DemMaterial<ExecSpace>::writeCheckpoint(io::Hdf5File& f, const std::string& group) const {
  // The batch's committed state equals its current one after commit(); restore() first would
  // change the object, so the committed F tells which one is asked for.
  if (trialF_ != committedF_)
    throw std::logic_error("DemMaterial::writeCheckpoint: call it after commit()");
  batch_->writeCheckpoint(f, group + "/batch");
  std::vector<double> F;
  for (const auto& a : committedF_)
    F.insert(F.end(), a.begin(), a.end());
  f.write(group + "/committed_F", F, {points_, 4});
  f.writeAttribute(group, "numerical_copies", static_cast<std::int64_t>(numerical_));
  f.writeAttribute(group, "evaluations", stats_.evaluations);
  f.writeAttribute(group, "rev_steps", stats_.revSteps);
  f.writeAttribute(group, "lockstep_rev_steps", stats_.lockstepRevSteps);
  f.writeAttribute(group, "fallbacks", stats_.fallbacks);
  f.writeAttribute(group, "unjammed", stats_.unjammed);
  f.writeAttribute(group, "tangent_evaluations", stats_.tangentEvaluations);
  f.writeAttribute(group, "particle_steps", stats_.particleSteps);
  f.writeAttribute(group, "seconds", stats_.seconds);
  f.writeAttribute(group, "advance_seconds", stats_.advanceSeconds);
  f.writeAttribute(group, "tangent_seconds", stats_.tangentSeconds);
}

template <class ExecSpace>
void DemMaterial<ExecSpace>::readCheckpoint(const io::Hdf5File& f, const std::string& group) {
  if ((f.readAttributeInt(group, "numerical_copies") != 0) != numerical_)
    throw std::invalid_argument(f.path() + ": the checkpoint was written " +
                                (numerical_ ? "without" : "with") +
                                " the perturbed REV copies of the numerical tangent");
  std::vector<std::uint64_t> d;
  const auto F = f.readDoubles(group + "/committed_F", &d);
  if (d.size() != 2 || d[0] != points_ || d[1] != 4)
    throw std::invalid_argument(f.path() + ": the checkpoint holds " + std::to_string(d[0]) +
                                " Gauss points, this material " + std::to_string(points_));
  batch_->readCheckpoint(f, group + "/batch");
  for (std::size_t g = 0; g < points_; ++g)
    for (int c = 0; c < 4; ++c)
      committedF_[g][c] = F[4 * g + c];
  trialF_ = committedF_;
  stats_.evaluations = f.readAttributeInt(group, "evaluations");
  stats_.revSteps = f.readAttributeInt(group, "rev_steps");
  stats_.lockstepRevSteps = f.readAttributeInt(group, "lockstep_rev_steps");
  stats_.fallbacks = f.readAttributeInt(group, "fallbacks");
  // (checkpoints from before the unjammed acceptance have none)
  stats_.unjammed = f.hasAttribute(group, "unjammed") ? f.readAttributeInt(group, "unjammed") : 0;
  stats_.tangentEvaluations = f.readAttributeInt(group, "tangent_evaluations");
  stats_.particleSteps = f.readAttributeInt(group, "particle_steps");
  stats_.seconds = f.readAttributeDouble(group, "seconds");
  // Checkpoints written before the split: its parts count from here (the rest as host).
  stats_.advanceSeconds = f.hasAttribute(group, "advance_seconds")
                              ? f.readAttributeDouble(group, "advance_seconds")
                              : 0.0;
  stats_.tangentSeconds = f.hasAttribute(group, "tangent_seconds")
                              ? f.readAttributeDouble(group, "tangent_seconds")
                              : 0.0;
}

template <class ExecSpace> batch::RevState DemMaterial<ExecSpace>::revState(int g) const {
  return batch_->extract(baseSlot(g));
}

template <class ExecSpace>
std::vector<fem::PointField> DemMaterial<ExecSpace>::pointFields() const {
  fem::PointField z{"coordination", {}}, cohesive{"cohesive_fraction", {}};
  z.values.reserve(points_), cohesive.values.reserve(points_);
  for (std::size_t g = 0; g < points_; ++g) {
    const auto s = batch::summarize(batch_->extract(baseSlot(static_cast<int>(g))));
    z.values.push_back(s.coordination);
    cohesive.values.push_back(s.contacts ? double(s.cohesiveContacts) / s.contacts : 0.0);
  }
  return {z, cohesive};
}

template class DemMaterial<Kokkos::DefaultExecutionSpace>;

} // namespace femxdem::coupling
