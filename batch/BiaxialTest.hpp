#pragma once
// Pure-DEM biaxial test on one bi-periodic REV (paper §3, Fig. 3a and 4; docs/design.md, "Pure-DEM
// laboratory tests"): vertical (y) compression or extension at a constant strain rate, the lateral
// stress sigma_xx held at sigma0 by the RevBatch stress servo. The loading is one continuous
// constant-rate run, cut into increments without relaxation (RevLoading::relax = false);
// after each increment one curve point is handed to a callback. Choices and definitions
// are in docs/biaxial.md. No printing here: the caller reports.
#include "batch/RevBatch.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <string>

namespace femxdem::batch {

enum class BiaxialMode { Compression, Extension };

struct BiaxialOptions {
  BiaxialMode mode = BiaxialMode::Compression;
  double strain = 0.05;     // |eps1| at the end of the test, in (0, 0.9)
  double pointEvery = 1e-4; // |eps1| between curve points
  // false: F_xy = F_yx = 0 (rectangular cell, principal axes x and y, like the lab
  // apparatus with lubricated platens); true: sigma_xy held at 0 through F_xy (F_yx fixed).
  bool freeShear = false;
  // Complete failure: the lateral stress is no longer held, |sigma_xx - sigma0| > this
  // fraction of sigma0, or the sample lost its contact network.
  double lostControl = 0.5;
  // The lateral servo's time constant in shear-wave transits of the cell (it replaces
  // DemControls::servoTransits, which preparation keeps at 1). A proportional servo trails
  // the lateral strain rate by rate / gain: at 1 transit sigma_xx sat 0.8 % above sigma0
  // in compression at I = 1e-5, at 0.05 it stays within 0.3 % at the 99th percentile
  // (docs/validation.md, "Stress control along the test").
  double servoTransits = 0.05;
  // false: proportional; true: each increment feeds forward the lateral strain rate of the
  // one before, the servo correcting only what changed (no lag at a steady rate).
  bool servoFeedForward = false;
};

// One point of the curve. Strains from F (H = F H0): eps1 = 1 - F_yy (compression
// positive, negative in extension), eps_v = 1 - det F = -(S - S0)/S0 (compression positive).
struct BiaxialPoint {
  double eps1 = 0;
  double q = 0;            // (sigma_1 - sigma_2) / sigma0 >= 0, principal stresses of sym(sigma)
  double epsV = 0;         // volumetric strain, compression positive
  double coordination = 0; // 2 contacts / particles, rattlers (< 2 contacts) excluded
  double cohesiveFraction = 0; // cohesive contacts / touching contacts
  double inertialNumber = 0;   // max(|d eps_xx/dt|, |d eps_yy/dt|) a sqrt(rho/sigma0), measured
  std::array<double, 4> stress{0, 0, 0, 0}; // / sigma0, row-major, compression positive
  double sigma1 = 0, sigma2 = 0;            // principal stresses / sigma0, sigma1 >= sigma2
  double lateralError = 0;                  // (sigma_xx - sigma0) / sigma0
  int contacts = 0, cohesiveContacts = 0, tensileContacts = 0;
  std::array<double, 4> F{1, 0, 0, 1};
  std::int64_t steps = 0; // DEM steps since the start of the test
};

enum class BiaxialEnd {
  Completed,      // reached the asked strain
  CellDegenerate, // the periodic cell became too thin for its largest discs
  LostControl,    // the sample cannot carry sigma0 laterally any more (complete failure)
  EngineError,    // the DEM stopped (divergence, neighbour overflow): message says why
};

struct BiaxialResult {
  BiaxialEnd end = BiaxialEnd::Completed;
  std::string message; // empty when completed; else what stopped the test and where
  int points = 0;
  double peakQ = 0, peakEps1 = 0;
  double maxLateralError = 0; // max |sigma_xx - sigma0| / sigma0 over the points
  // Tension: the minor principal stress went below zero (only possible with cohesion).
  bool tension = false;
  double tensionEps1 = 0; // first point in tension
  double minSigma2 = 0;   // smallest minor principal stress / sigma0
  int maxTensileContacts = 0;
  std::int64_t steps = 0, particleSteps = 0;
  double seconds = 0; // DEM advance time
  RevState final;     // last good state (the one of the last point)
};

// Throws RevBatchError naming the option when one is out of range.
void validateBiaxialOptions(const BiaxialOptions& options);

// Runs the test from a prepared REV state. Invalid options throw RevBatchError before any
// work; a test stopped by the sample (degenerate cell, lost control, DEM error) returns
// with `end` and `message` set and every reported point finite.
template <class ExecSpace>
BiaxialResult
runBiaxial(const RevState& start, const BiaxialOptions& options, const DemControls& controls,
           const std::function<void(const BiaxialPoint&)>& onPoint, ExecSpace space = ExecSpace());

// Principal stresses of the symmetric part of a row-major 2x2 tensor: {major, minor}.
std::array<double, 2> principalStresses(const std::array<double, 4>& s);

// Mohr-Coulomb criterion tau = sigma_n tan(phi) + C tangent to two Mohr circles given by
// their principal stresses (major s1, minor s3, compression positive): each circle has
// centre p = (s1 + s3) / 2 and radius r = (s1 - s3) / 2 and the tangent line obeys
// r = p sin(phi) + C cos(phi). valid is false when no such line exists (equal centres, or
// |sin(phi)| >= 1).
struct MohrCoulomb {
  double phiDegrees = 0, cohesion = 0;
  bool valid = false;
};
MohrCoulomb mohrCoulombFit(double s1a, double s3a, double s1b, double s3b);

} // namespace femxdem::batch
