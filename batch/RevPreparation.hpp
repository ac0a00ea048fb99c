#pragma once
// Making REVs (paper §3-4; docs/design.md, "The REV and its contact law"): a loose random packing,
// then isotropic compression to sigma0 with mu = 0 (dense), then mu and cohesion on every contact,
// re-equilibrated at sigma0. The contacts present at the end are the cohesive ones (Fig. 5).
#include "batch/RevBatch.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace femxdem::batch {

// A loose, non-overlapping random packing in a square cell at the given packing fraction:
// radii uniform in [R_min, R_max] with R_max / R_min = params.radiusRatio and mean
// diameter params.meanDiameter. Deterministic for a seed.
RevState generateLoosePacking(const RevParams& params, int particles, std::uint64_t seed,
                              double packingFraction = 0.5);

// a of p* = |f_c| / (a sigma0) (paper Table 1) is the packing's own mean diameter: sets
// state.params.meanDiameter from the radii, as every REV `rev prepare` makes has it.
void setMeanDiameterFromRadii(RevState& state);

// Checks a user-given packing (from CSV, or a REV file read back): positive finite radii,
// a positive cell, no pair overlapping by more than maxOverlap times the smaller radius.
// Throws RevBatchError naming the offending particles; the source picks the hint.
enum class PackingSource { Csv, RevFile };
void validatePacking(const RevState& state, double maxOverlap = 0.05,
                     PackingSource source = PackingSource::Csv);

struct PreparationReport {
  AdvanceReport compaction; // mu = 0: from the loose gas to a mean stress of 0.9 sigma0
  AdvanceReport relaxation; // mu = 0: on to equilibrium at sigma0 I
  AdvanceReport cohesion;   // mu, cohesion: re-equilibrated at sigma0 I
  int notConverged = 0;
};

// Stage 1a alone: frictionless compaction of the loaded loose packings under the servo
// (sigma0 I target, rate capped at controls.compactionInertial, gain set by
// controls.compactionBand, see DemControls) until every REV's mean stress first reaches
// 0.9 sigma0. Leaves the batch in that state, still moving, friction 0.
template <class ExecSpace>
AdvanceReport compactIsotropic(RevBatch<ExecSpace>& batch, std::int64_t maxSteps);

// Runs the stages on every REV of the batch (all loaded beforehand) and leaves each REV
// at rest, with F = I and the prepared cell as reference H0.
template <class ExecSpace>
PreparationReport prepareIsotropic(RevBatch<ExecSpace>& batch, std::int64_t maxStepsPerStage);

// Prepared isotropic REVs, one per seed: loose packings at the default fraction, then
// prepareIsotropic, all in one batch on ExecSpace. A batch has one parameter set, so all
// share params (f_c from params.meanDiameter), as the REVs of one coupled run do. Throws
// RevBatchError when a REV does not reach equilibrium.
template <class ExecSpace>
std::vector<RevState> prepareFromSeeds(const RevParams& params, int particles,
                                       const std::vector<std::uint64_t>& seeds,
                                       const DemControls& controls, std::int64_t maxStepsPerStage);

// Prepared REVs taken each to its own stress and left at rest there: the initial state of a
// coupled run that does not start at sigma0 I (a geostatic stress). The servo holds sigma_xx,
// sigma_yy and, through F_xy, sigma_xy at the target (F_yx fixed: no rigid rotation of the
// cell), with friction and the bonds as prepared and no new cohesive contact, until the
// final equilibrium tolerances (controls.unbalancedTol, stressTol) hold; then the cell
// reached becomes the reference (F = I), as preparation leaves a REV. target: Love-Weber
// stress, compression positive (xx, xy, yx, yy; xy = yx), one per REV. All REVs share the
// contact parameters of the first. Throws RevBatchError naming the REVs that did not get
// there within maxSteps DEM steps each.
template <class ExecSpace>
std::vector<RevState>
prestressRevs(const std::vector<RevState>& revs, const std::vector<std::array<double, 4>>& target,
              const DemControls& controls, std::int64_t maxSteps, AdvanceReport* report = nullptr);

} // namespace femxdem::batch
