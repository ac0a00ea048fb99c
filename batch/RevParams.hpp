#pragma once
// Physical parameters (paper Table 1) and the numerical controls of the quasi-static DEM.
// Units: sigma0 = 1-free; all quantities are in the units of the inputs. The mean grain
// diameter `a` is the one measured on the sample (paper §3: p* = |f_c| / (a sigma0)).
#include "batch/KernelOptions.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace femxdem::batch {

struct RevParams {
  double sigma0 = 1.0;       // 2D confining pressure (force per length)
  double kappa = 1000.0;     // k_n / sigma0, stiffness number
  double knOverKt = 1.0;     // k_n / k_t
  double mu = 0.5;           // intergranular friction
  double pstar = 1.0;        // |f_c| / (a sigma0), cohesion number
  double radiusRatio = 2.5;  // R_max / R_min
  double density = 1.0;      // 2D grain density (mass per area)
  double meanDiameter = 1.0; // a: generation target; set from the sample when loaded

  double kn() const { return kappa * sigma0; }
  double kt() const { return kn() / knOverKt; }
  double fc() const { return -pstar * meanDiameter * sigma0; } // <= 0
};

enum class ContactPrecision { fp64, fp32 };

// When preparation gives the contacts their bonds (paper Fig. 5: at sigma0 every contact is
// cohesive). Dense: once the frictionless packing is dense at sigma0, to every contact it has
// and every contact made while it re-equilibrates with friction. Loose: from the loose gas
// on, so the attraction acts while the packing is made. DenseContacts: to the contacts of the
// dense frictionless packing only; a contact made afterwards has none. Frictionless: the
// same bonds, re-equilibrated at sigma0 while still frictionless, friction switched on at
// rest, so that the bonds' pull moves no contact tangentially.
enum class BondStage { Dense, Loose, DenseContacts, Frictionless };

struct DemControls {
  // Time step as a fraction of sqrt(m_min / max(k_n, k_t)). Stability of one contact
  // between two of the smallest discs, with rotation, needs dtFactor < 0.816 (tangential
  // mode, effective mass m/3 per disc); a disc held by several contacts lowers it further.
  // We refuse values above kMaxDtFactor and default well below.
  double dtFactor = 0.2;
  static constexpr double kMaxDtFactor = 0.5;
  // Cundall's local non-viscous damping on fluctuating velocities and spins (0 = none).
  double localDamping = 0.3;
  // Quasi-static driving: the inertial number I = eps_dot * a * sqrt(rho / sigma0).
  double inertialNumber = 1e-5;
  // Equilibrium: mean |net force| over mean |f_n| of contacts, and |sigma - target| / sigma0
  // for stress-controlled components.
  double unbalancedTol = 1e-4;
  double stressTol = 1e-4;
  int checkEvery = 25;       // steps between equilibrium checks
  int stepsPerLaunch = 2000; // DEM steps in one kernel launch
  // Verlet skin as a fraction of the mean diameter; 0: the backend's own (RevBatch::
  // defaultSkin). It sets which pairs are listed and how often the list is rebuilt, not the
  // contact forces; on the host it also sets the cell-list bins, so the order of each disc's
  // sums (and the last bits of a run) depend on it.
  double skin = 0;
  static constexpr double kHostSkin = 0.15, kCudaSkin = 0.03; // RevBatch::defaultSkin's
  // Stress servo: eps_dot = (sigma - target) / (E_est * servoTime), E_est = k_n / 2,
  // servoTime in units of the shear-wave transit time of the cell.
  double servoTransits = 1.0;
  double maxServoInertial = 1e-3; // cap on the servo strain rate (as an inertial number)
  // The frictionless compaction of preparation starts from a loose gas: the servo may move
  // faster there (its dynamics are erased by the re-equilibration that follows).
  double compactionInertial = 1e-2;
  // Its gain does not depend on the cell size: the servo moves at the compactionInertial
  // cap until the stress is within compactionBand * sigma0 of sigma0, then proportionally
  // (gain = cap rate / (compactionBand * sigma0)). The default gain (one wave transit of the
  // cell) would make the compaction of a larger cell proportionally slower.
  double compactionBand = 0.1;
  // The frictionless relaxation ends when the unbalanced-force ratio and |sigma - sigma0|/sigma0
  // are below compactionTol (0: unbalancedTol and stressTol). Its aim is density: a large
  // frictionless packing at sigma0 is dense long before it is quiet (local rearrangements
  // somewhere in it keep its mean unbalanced force at 1e-3..1e-2 for many wave transits), and
  // the frictional stage after it re-equilibrates to unbalancedTol and stressTol anyway.
  double compactionTol = 1e-2;
  BondStage bonds = BondStage::Dense;
  // CohesiveContactLaw::bondBreaksOnSliding: a bond is lost where its contact slides as well
  // as where it opens (a study of the bond rule; the paper's rule is opening alone).
  bool bondBreaksOnSliding = false;
  // Arithmetic of the per-pair contact geometry and kinematics (DemAdvanceKernel's
  // PairReal): fp64, or fp32 with positions, velocities, the cell, the contact law and its
  // history kept in fp64 (docs/performance.md, "fp32 contacts", gives its error).
  ContactPrecision contactPrecision = ContactPrecision::fp64;
  // Studies of the time-step limit only: skip the refusal of dtFactor > kMaxDtFactor.
  bool allowUnstableTimeStep = false;
  // How the kernel computes, not what: its variants and tuning knobs.
  KernelOptions kernel;
};

// The acceptance of a REV that lost its contact network (docs/design.md, "A REV without a
// contact network"): in a fixed cell such a granular gas never meets the equilibrium
// criterion, and the stress a material without a network carries is zero. After checkSteps
// DEM steps, a REV still moving whose increment is imposed and whose every stress component
// is below stressLimit is accepted as it stands. checkSteps 0: no such acceptance.
struct UnjammedRule {
  std::int64_t checkSteps = 0;
  double stressLimit = 0; // absolute (a fraction of sigma0 times sigma0)
  bool below(const std::array<double, 4>& sigma) const {
    if (checkSteps <= 0) return false;
    for (double c : sigma)
      if (!(std::abs(c) < stressLimit)) return false;
    return true;
  }
};

// Outcome of advancing a batch.
struct AdvanceReport {
  std::int64_t launches = 0;
  std::int64_t revSteps = 0;      // sum over REVs of the DEM steps each took
  std::int64_t particleSteps = 0; // sum over REVs of steps * particles
  std::int64_t maxStepsOneRev = 0;
  int notConverged = 0;      // REVs that hit the step limit
  std::vector<int> halted;   // which: their slots, in the order they halted
  std::vector<int> unjammed; // accepted without a contact network (UnjammedRule), by slot
  double seconds = 0;
};

} // namespace femxdem::batch
