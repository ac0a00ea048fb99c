#pragma once
// The FEM x DEM constitutive law (paper §2, Fig. 1): every Gauss point owns a REV; the
// FEM's batched material interface (fem/Material.hpp) is served by one RevBatch holding
// all REVs (and, for the numerical tangent, their 4 perturbed copies, eq. 4-5). Each
// Newton iteration restores the committed REVs, imposes h = F - F_committed on each,
// advances the whole batch to equilibrium, and returns Cauchy stresses (tension positive,
// symmetrised) and tangents d sigma / d F. coupling/ is the only place that sees both the
// FEM and the particles.
#include "batch/RevBatch.hpp"
#include "batch/RevTangent.hpp"
#include "fem/Material.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace femxdem::coupling {

struct DemMaterialOptions {
  batch::DemControls controls;
  batch::NumericalTangentOptions numerical;
  batch::FrozenTangentOptions frozen;
  std::int64_t maxStepsPerRev = 20000000;
  bool numericalCopies = true; // allocate the perturbed copies (needed by "numerical")
  // How a Newton iteration's REVs start (docs/design.md, "Newton through the noise of the
  // REVs"). false: every evaluation restores the committed REVs and imposes the whole
  // h = F - F_committed (each iterate is a fresh path from the last converged step). true:
  // the REVs go on from the last evaluated iterate and take only F - F_previous; the path
  // of a step is then the sequence of its iterates, and an iteration costs the DEM steps of
  // its own correction instead of those of the whole step. Frozen and initial tangents
  // only (the numerical tangent's copies start from the committed states).
  bool continueIterates = false;
  // A REV that has lost its contact network (sheared or stretched until it no longer
  // jams) is a granular gas in a fixed cell: its discs keep colliding and it never meets
  // the unbalanced-force criterion, however long it runs. Its stress is what a point
  // without a network carries, zero. So a REV still moving after unjammedCheckSteps DEM
  // steps, whose increment is imposed and whose stress is below unjammedStress sigma0 in
  // every component, is accepted as it stands (DemMaterialStats::lastUnjammed counts it);
  // the others go on to maxStepsPerRev. unjammedCheckSteps 0: no such acceptance.
  std::int64_t unjammedCheckSteps = 200000;
  double unjammedStress = 1e-3;
  // The mesh's index of this material's first point (DistributedMaterial: the rank's
  // slice), so that messages name Gauss points as the mesh numbers them.
  std::size_t firstPoint = 0;
};

struct DemMaterialStats {
  std::int64_t evaluations = 0;
  std::int64_t revSteps = 0; // DEM steps summed over REVs (base and copies)
  // What the same evaluations would cost if every REV of the batch ran as long as the
  // slowest one of its launch sequence (no per-REV equilibrium exit): the sum over
  // evaluations of batch size x the largest steps of one REV (issue 7, time to solution).
  std::int64_t lockstepRevSteps = 0;
  std::int64_t particleSteps = 0;
  std::int64_t lastActive = 0; // base REVs that moved in the last evaluation
  // "auto" tangent: Gauss points on the frozen tangent in the last evaluation, and in all
  std::int64_t lastFallbacks = 0;
  std::int64_t fallbacks = 0;
  std::int64_t tangentEvaluations = 0; // Gauss-point tangents computed
  // REVs accepted without a contact network (DemMaterialOptions::unjammedStress): in the
  // last evaluation, and summed over evaluations
  std::int64_t lastUnjammed = 0;
  std::int64_t unjammed = 0;
  double seconds = 0; // in evaluate() and trialTangent(), of which:
  // the increments imposed and the REVs advanced to equilibrium (the numerical tangent's
  // copies with them), and the frozen-contact tangents; the rest is host work (copies of
  // increments, stresses and tangents).
  double advanceSeconds = 0;
  double tangentSeconds = 0;
};

template <class ExecSpace> class DemMaterial final : public fem::BatchedMaterial {
public:
  // One REV state per Gauss point (all prepared, F = I); they may differ.
  DemMaterial(const std::vector<batch::RevState>& revs, const DemMaterialOptions& options);
  ~DemMaterial() override;

  std::size_t numPoints() const override { return points_; }
  // "auto": the numerical tangent (a), replaced at each Gauss point where it is not
  // positive definite on symmetric strains by the frozen-contact tangent (c) of the same
  // trial state (docs/tangents.md, "What a Newton solver should do", rules 1-2).
  std::vector<std::string> tangentNames() const override {
    return {"numerical", "initial", "frozen", "auto"};
  }
  void evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                std::vector<double>* dCauchydF, int tangent) override;
  // frozen: the frozen-contact tangent of the base REVs as they stand (the trial state);
  // initial: the kept one; numerical and auto: the perturbed copies alone, started from the
  // committed base states (the base REVs are not run again).
  void trialTangent(const std::vector<double>& F, std::vector<double>& dCauchydF,
                    int tangent) override;
  void commit() override;
  void restore() override;
  std::string name() const override;
  // Per Gauss point, of its REV as it stands: "coordination" (2 contacts per non-rattler
  // disc, RevSummary::coordination) and "cohesive_fraction" (cohesive contacts over
  // touching ones, 0 where none touch), as `dem biaxial` reports them for one REV.
  std::vector<fem::PointField> pointFields() const override;

  // The committed state (every REV of the batch, raw, and the committed F of every point)
  // under `group` of an open file, and back: a run restarted from it continues bit for bit
  // (--resume). Reading refuses a checkpoint of another batch shape or point count.
  void writeCheckpoint(io::Hdf5File& file, const std::string& group) const;
  void readCheckpoint(const io::Hdf5File& file, const std::string& group);

  // The REV of Gauss point g in its last evaluated (trial) state.
  batch::RevState revState(int g) const;
  const DemMaterialStats& stats() const { return stats_; }
  // Back to earlier statistics (DistributedMaterial: an evaluation that failed on another
  // rank leaves no trace, as a failed one leaves none here).
  void setStats(const DemMaterialStats& s) { stats_ = s; }
  int baseSlot(int g) const { return numerical_ ? layout_.base(g) : g; }
  // Slots of the batch per point: its base REV and, with the numerical tangent, the copies.
  int slotsPerPoint() const { return numerical_ ? layout_.stride() : 1; }

private:
  std::vector<int> baseSlots() const; // the slot of every Gauss point's base REV
  // (a) at every point, with auto's fallback to (c) where (a) is not positive definite;
  // baseHoldsTrial: batch::NumericalTangentOptions.
  batch::NumericalTangentResult numericalTangents(const std::vector<std::array<double, 4>>& h,
                                                  bool autoFallback, bool baseHoldsTrial);
  void fillTangents(const std::vector<batch::Tangent>& T, std::vector<double>& dCauchydF) const;
  // One batch advance into the statistics (an evaluation; its tangents where it gave them).
  void countAdvance(const batch::AdvanceReport& rep, bool withTangents);
  // Why an advance failed: the REVs that hit the step limit and the state they were left in.
  std::string haltedMessage(const batch::AdvanceReport& rep) const;
  // The base REVs' advance of an evaluation, with the acceptance of unjammed REVs.
  batch::AdvanceReport advanceBase();
  // DemMaterialOptions' unjammed acceptance in the batch's units.
  batch::UnjammedRule unjammedRule() const;
  // The frozen-contact tangents of the base REVs as they stand, zero where unjammed
  // (sigma: the batch's stresses, batch_->stresses()).
  std::vector<batch::Tangent> frozenTangents(const std::vector<std::array<double, 4>>& sigma);

  std::size_t points_;
  bool numerical_;
  DemMaterialOptions options_;
  batch::TangentLayout layout_;
  std::unique_ptr<batch::RevBatch<ExecSpace>> batch_;
  std::vector<batch::Tangent> initialTangents_;
  std::vector<std::array<double, 4>> committedF_, trialF_;
  DemMaterialStats stats_;
  std::string params_;
};

// Cauchy (tension positive, symmetric) from the REV's Love-Weber stress (compression
// positive, (1/S) sum f (x) l, not exactly symmetric out of equilibrium).
std::array<double, 4> femCauchy(const std::array<double, 4>& revStress);
// d sigma / d F for the FEM from the REV's dsigma/dh (compression positive), with the
// stress rows symmetrised as femCauchy does.
std::array<double, 16> femTangent(const batch::Tangent& revTangent);

} // namespace femxdem::coupling
