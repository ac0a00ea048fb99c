#pragma once
// RevBatch: N bi-periodic 2D DEM REVs (paper §3) in structure-of-arrays Kokkos Views,
// advanced together. Each REV has its own particle count, cell and loading; all share the
// contact parameters. Typical use per Newton iteration of the FEM: restore() ->
// imposeIncrement(dF of every REV) -> advance() -> stresses(); commit() once the macro
// step has converged.
#include "batch/RevBatchData.hpp"
#include "batch/RevParams.hpp"
#include "batch/RevState.hpp"

#include <Kokkos_Core.hpp>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::io {
class Hdf5File;
}

namespace femxdem::batch {

class RevBatchError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// What to impose on one REV during the next advance: for each component c of the
// displacement-gradient increment (row-major xx, xy, yx, yy) either a strain increment
// dF[c] (applied at the quasi-static rate, then held) or, if bit c of stressMask is set, a
// target Love-Weber stress (compression positive) held by the servo.
// relax = false: the REV goes idle as soon as its deformation phase ends, keeping its
// velocities, instead of relaxing to equilibrium; successive such increments make one
// continuous constant-rate loading (the biaxial test, batch/BiaxialTest.hpp). An increment
// without strain-controlled part (dF = 0 off the mask) has no deformation phase and relaxes
// whatever the flag.
struct RevLoading {
  // The increment of F over the deformation phase. Of a stress-controlled component
  // (stressMask) it is a feed-forward: the servo's corrections are added to its rate
  // (0: a proportional servo, whose lag is the rate it must follow over its gain).
  std::array<double, 4> dF{0, 0, 0, 0};
  unsigned stressMask = 0;
  std::array<double, 4> stressTarget{0, 0, 0, 0};
  bool relax = true;
};

struct RevSummary {
  int particles = 0;
  int contacts = 0; // touching pairs
  int cohesiveContacts = 0;
  int tensileContacts = 0;    // f_n < 0
  int rattlers = 0;           // particles with fewer than 2 contacts
  double coordination = 0;    // 2 contacts / non-rattler particles
  double coordinationAll = 0; // 2 contacts / all particles
  double packingFraction = 0;
  double minFn = 0, meanFn = 0, maxFn = 0;
  double unbalanced = -1; // < 0: not known (a state not advanced since loading)
  std::array<double, 4> stress{0, 0, 0, 0};
  std::array<double, 4> F{1, 0, 0, 1};
};

template <class ExecSpace> class RevBatch {
public:
  using Real = double;

  struct Config {
    int numRevs = 1;
    int maxParticles = 400;
    int maxNeighbours = 20;
    RevParams params;
    DemControls controls;
  };

  explicit RevBatch(const Config& config, ExecSpace space = ExecSpace());
  ~RevBatch();
  RevBatch(const RevBatch&) = delete;
  RevBatch& operator=(const RevBatch&) = delete;

  int size() const { return config_.numRevs; }
  const Config& config() const { return config_; }
  const RevParams& params() const { return config_.params; }
  double timeStep(int rev = 0) const; // each REV's own, from its smallest disc
  double strainRate() const;          // the quasi-static rate of imposed increments, 1/time
  double inertialNumber() const { return config_.controls.inertialNumber; }
  // The Verlet skin in mean diameters: controls.skin, or defaultSkin() where that is 0.
  double skin() const;
  // 0.03 on Cuda, the fastest of a scan on an H100 (smaller skins list fewer open pairs and
  // rebuild more often: docs/performance.md, "The skin on Cuda"); 0.15 on the host, where
  // the skin also sets the cell bins and so the bits of the stored reference runs (0.03 is
  // faster there too; moving it means rerunning them).
  static double defaultSkin();

  // Host <-> device, one REV at a time. A loaded REV counts as not yet at equilibrium: the
  // next advance relaxes it (a few check intervals if it was at equilibrium already).
  void load(int rev, const RevState& state);
  RevState extract(int rev) const;

  // Friction and the preparation-only cohesion mode (every touching contact becomes
  // cohesive) for the whole batch.
  void setFriction(double mu);
  void setCohesionOnNewContacts(bool on);
  // Cap on the servo strain rate, as an inertial number (default: controls.maxServoInertial).
  void setServoInertialCap(double inertialNumber);
  // Servo gain (strain rate per unit stress error) of every REV, replacing the default
  // 1 / (E_est * servoTransits * wave transit of the cell) set by load(); resetServoGain()
  // goes back to those per-REV defaults. Preparation uses a size-independent gain here.
  void setServoGain(double gain);
  void resetServoGain();
  // Equilibrium criterion of the next advances (default: controls.unbalancedTol, stressTol).
  void setEquilibriumTolerances(double unbalanced, double stressOverSigma0);
  // Zero all velocities and spins (end of preparation).
  void stopMotion();

  // Loading for the next advance, per REV (size() entries). A REV given a zero increment
  // and no stress control that was at equilibrium stays idle and costs nothing.
  void impose(const std::vector<RevLoading>& loading);
  void imposeIncrement(const std::vector<std::array<double, 4>>& dF);

  // Advance every REV that is not at equilibrium until it is (quasi-static increment then
  // relaxation), at most maxStepsPerRev DEM steps each. REVs that do not converge are
  // counted in the report; errors (NaN, neighbour overflow, cell too small) throw.
  AdvanceReport advance(std::int64_t maxStepsPerRev);
  // The same with the acceptance of unjammed REVs: advance rule.checkSteps steps; of the
  // REVs still moving, those deformed (their increment imposed) with a stress below the
  // rule's limit stay as they are (report.unjammed), the others go on to maxStepsPerRev
  // from where they stopped. The report counts both parts; notConverged and halted name
  // only the REVs neither at equilibrium nor accepted.
  AdvanceReport advance(std::int64_t maxStepsPerRev, const UnjammedRule& rule);

  // Keep or go back to the state at the last commit (Newton iterations restart there).
  void commit();
  void restore();

  std::vector<std::array<double, 4>> stresses() const; // Love-Weber, compression positive
  std::vector<std::array<double, 4>> deformationGradients() const;
  // 0 at equilibrium, 1 deforming, 2 relaxing, -1 halted at the step limit
  std::vector<int> phases() const;
  // REVs halted at the step limit go on where they stopped (the rest of their imposed
  // increment, or their relaxation) in the next advance; the others are left as they are.
  void resume(const std::vector<int>& revs);
  RevSummary summary(int rev) const;

  // Device-side replication (tangents, issue 5): slot dst[k] becomes an exact copy of slot
  // src[k] -- every per-REV and per-particle/per-slot View row of the current state, loading
  // included -- in one kernel launch. No dst may appear twice or also be a src. The
  // committed state is untouched (commit() afterwards to keep the copies). Advancing a copy
  // and its original with the same loading gives bit-identical results.
  void replicate(const std::vector<int>& src, const std::vector<int>& dst);
  void copyRev(int src, int dst) { replicate({src}, {dst}); }
  // The same from the committed state: slot dst[k] becomes what restore() would make slot
  // src[k], while src[k] itself keeps its current (trial) state. Advancing such a copy with
  // the loading src[k] had since the commit gives the bits src[k] got (the numerical tangent
  // of a trial state whose base REVs have already run, DemMaterial::trialTangent).
  void replicateCommitted(const std::vector<int>& src, const std::vector<int>& dst);

  // Read access to the device Views of the current state, for kernels that analyse REVs
  // without advancing them (the frozen-contact tangent).
  using Views = RevBatchViews<typename ExecSpace::memory_space, double>;
  const Views& views() const;
  int particleCount(int rev) const;

  // Raw checkpoint of the whole batch for restarting a run bit for bit: every View row that
  // commit()/restore() keep (positions, velocities, spins, the neighbour lists in their
  // slot order with tangential history and cohesion flags, the positions at the last
  // rebuild, cells F/H0/HBuild, stresses, phases), plus friction and cohesion mode, under
  // `group` of an open file. Unlike extract()/load(), which keep touching contacts only and
  // re-sort them, reading it back gives the very state that was written. It is written
  // from the current state; read, it becomes the current and the committed state (the
  // next impose() sets the loading again, so the loading Views are not stored). Reading
  // refuses a file whose batch shape (REVs, capacity, neighbours) or contact parameters
  // differ from this batch's.
  void writeCheckpoint(io::Hdf5File& file, const std::string& group) const;
  void readCheckpoint(const io::Hdf5File& file, const std::string& group);

private:
  void copyRevs(const std::vector<int>& src, const std::vector<int>& dst, bool fromCommitted);
  struct Impl;
  Config config_;
  ExecSpace space_;
  std::unique_ptr<Impl> impl_;
  void checkRev(int rev) const;
};

// Summary of a host-side state (same quantities as RevBatch::summary).
RevSummary summarize(const RevState& s);

} // namespace femxdem::batch
