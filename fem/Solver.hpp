#pragma once
// Quasi-static total-Lagrangian Newton-Raphson solver for Q8 plane-strain meshes with a
// batched material. Loads are applied in stages; each stage ramps prescribed displacement
// increments and follower pressures linearly in a load factor 0 -> 1 over `steps` steps,
// cutting a step in half when Newton diverges.
#include "fem/Material.hpp"
#include "fem/Mesh.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::fem {

class SolverError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
  SolverError(const std::string& what, double residualFloor)
      : std::runtime_error(what), residualFloor_(residualFloor) {}
  // > 0: the step failed because the relative residual stayed at this level in every cut
  // attempt however small the step (the material's noise floor), not because of its size.
  double residualFloor() const { return residualFloor_; }

private:
  double residualFloor_ = 0.0;
};

// The sparse direct solver of the Newton systems (the tangent is not symmetric in general:
// numerical REV tangents, follower pressures): Eigen's SparseLU with COLAMD ordering, or
// SuiteSparse's UMFPACK through Eigen (built with FEMXDEM_ENABLE_UMFPACK).
// docs/performance.md, "Macro solve against REV time", measures both.
enum class LinearSolver { EigenLU, Umfpack };
// "eigen-lu" | "umfpack"; throws invalid_argument naming the choices (and saying when
// UMFPACK is not built in).
LinearSolver parseLinearSolver(const std::string& name);
std::string linearSolverName(LinearSolver s);
bool umfpackAvailable();

// The force the relative residual is measured against (docs/validation.md, "Mesh study").
// Reactions: max(||f_int||, ||f_ext||) over all DOFs; at equilibrium the interior nodal
// forces cancel, so this is the boundary reactions, and a residual that enters at every free
// node (REV noise) grows against it like the square root of the elements along a side.
// NodalForces: ||q|| over the free DOFs, q_d = sum over the elements of |f_e,d| + |f_ext,d|,
// the force each DOF carries (the idea of Abaqus' time-averaged force criterion): it grows
// with the nodes as that noise does, so one tolerance means the same on every mesh.
enum class ResidualScale { Reactions, NodalForces };
// "reactions" | "nodal-forces"; throws invalid_argument naming the choices.
ResidualScale parseResidualScale(const std::string& name);
std::string residualScaleName(ResidualScale s);

// Where Newton stands inside a step, after each evaluation of an iteration
// (SolverOptions::onIteration): for a caller that reports on steps that take long.
struct IterationProgress {
  int step = 0;          // the step being tried: the run's converged steps + 1
  int attempt = 0;       // 0: the step as first tried; k: after k cuts
  int iteration = 0;     // 0: the evaluation at the start of the attempt
  double residual = 0;   // relative residual, as StepReport's
  double loadFactor = 0; // the load factor the attempt aims at in its stage
};

struct SolverOptions {
  int tangent = 0; // index into material.tangentNames()
  LinearSolver linearSolver = LinearSolver::EigenLU;
  ResidualScale residualScale = ResidualScale::Reactions;
  double residualTol = 1e-9;        // ||R_free|| <= residualTol * (the force of residualScale)
  double absoluteResidualTol = 0.0; // or ||R_free|| <= this (for load-free problems)
  double incrementTol = 1e-9;       // max |du| <= incrementTol * (bounding-box diagonal)
  int maxIterations = 25;           // per attempt; more counts as divergence
  int maxCuts = 8;                  // halvings of one step before giving up
  double divergenceFactor = 1e4;    // residual above this times the first: diverged
  // Acceptance at the material's measured noise floor (docs/design.md, "Newton through the
  // noise of the REVs"). > 0: when an attempt's residual stalls above residualTol (it fell by
  // less than half in an iteration), the solver measures how much the residual of this very
  // state scatters: one more material evaluation at u + noiseProbe (u - u_committed) on the
  // free DOFs, a state the same to 1e-5 of the step, whose residual differs from the last
  // one by the material's noise alone. nu = |R_probe - R| / sqrt(2) (one sample's noise) and
  // the increment that noise alone makes, K^-1 (R_probe - R) / sqrt(2), are recorded; from
  // then on in the attempt an iterate is accepted once its residual is at most
  // noiseFactor * nu and its increment at most noiseFactor times the noise's. 0: off (only
  // the fixed tolerances above decide).
  double noiseFactor = 0.0;
  double noiseProbe = 1e-5;
  // Acceptance at the residual's floor (docs/design.md, "Newton through the noise of the
  // REVs"), in place of a failure, two ways, both capped by maxFloor (> 0; 0: off):
  // - an attempt that reaches maxIterations above the fixed tolerance, whose residual has
  //   stopped falling (the median L of its last floorWindow relative residuals above 0.9
  //   times that of the floorWindow before) with residualTol < L <= maxFloor, goes on for
  //   floorWindow more iterations and is accepted at the first whose residual is <= L;
  // - across the cut attempts of a step: when the last three each ran all their iterations
  //   and the second half of their residuals stayed at one level L (within 3x) however
  //   small the step became (the floor the failure message names), and L <= maxFloor, L is
  //   taken as the material's floor: from then on in the stage, an attempt whose residual
  //   has stalled (fell by less than half in an iteration) accepts an iterate once its
  //   residual is at most L. A floor measured again the same way replaces it.
  // The residual alone decides there: at the floor the increments are the scatter's. An
  // attempt that converges within maxIterations is not touched by the first; a run whose
  // steps never fail three times so is not touched by the second.
  double maxFloor = 0.0;
  int floorWindow = 5;
  // Iterations past maxIterations for an attempt still converging: one that reaches
  // maxIterations above the fixed tolerance with its residual still falling (the median of
  // its last floorWindow relative residuals at most 0.9 times that of the floorWindow
  // before), at a rate that reaches residualTol within extraIterations more, goes on for
  // them, and is judged at their end as it would have been at maxIterations (where its
  // residual stopped falling meanwhile, the floor above). Linear convergence (a frozen
  // tangent once contacts slide) needs them; a cut would redo the step in halves, each
  // from the committed state. 0: off. An attempt that converges or fails otherwise is not
  // touched.
  int extraIterations = 0;
  // Quasi-Newton: the material's tangent is asked for at iteration 0 of an attempt only;
  // after each later evaluation the 4x4 tangent of every Gauss point gets the rank-one
  // (good Broyden) correction that makes it reproduce the point's last change of stress,
  // C += (dsigma - C dF) dF^T / |dF|^2, dF and dsigma since its last update (the committed
  // state at the first). Where the material softens along its strain path, so does K.
  bool secantUpdate = false;
  // Anderson acceleration of the Newton corrections (> 0: the number of earlier iterates it
  // mixes). A tangent stiffer than the material (frozen contacts, once they slide) makes
  // Newton a fixed-point iteration that contracts slowly along a few global modes; from
  // iteration 1 on, the next iterate is the combination of the last corrections that
  // minimises the linearised correction, u + du - (dU + dD) gamma with gamma the least-
  // squares solution of dD gamma = du (dU, dD: differences of the last iterates and their
  // corrections). A step more than ten times the plain correction is not taken (the plain
  // correction is, and the history starts again).
  int andersonDepth = 0;
  // Modified Newton: the tangent and the factorised K of iteration 0 (the committed state)
  // serve every iteration of the attempt. The material is asked for no tangent after
  // iteration 0 (with DEM REVs the frozen-contact tangent is a CG per REV: most of an
  // evaluation's time); iterations converge as with a tangent that lags by one step.
  // Ignored with secantUpdate.
  bool tangentPerAttempt = false;
  // The first iterate of a step (docs/design.md, "Where a step's iterations start"). 0: the
  // committed state, the step's prescribed values reached by the first correction with the
  // committed tangent. e in (0, 1]: the committed state moved on by e times the last
  // converged step's displacement change of the stage, scaled to this step's load-factor
  // increment (1: the linear extrapolation of the load path); the prescribed DOFs are then
  // moved to their targets by the first correction as with 0. The first step of a stage
  // starts from the committed state.
  double extrapolate = 0.0;
  // Called after each iteration's evaluation (no effect on the solution).
  std::function<void(const IterationProgress&)> onIteration;
};

// Follower pressure on a boundary group, compression positive, ramped start -> end.
struct PressureLoad {
  std::string group;
  double start = 0.0;
  double end = 0.0;
};

// Dead traction on a boundary group: a force per unit reference length, fixed in direction
// and magnitude (x, y; the force on the body), ramped start -> end.
struct TractionLoad {
  std::string group;
  double start[2] = {0.0, 0.0};
  double end[2] = {0.0, 0.0};
};

// Dead body force per unit reference area (x, y; gravity is (0, -unit weight)), ramped
// start -> end: int N_a b dA0 on every element.
struct BodyForce {
  double start[2] = {0.0, 0.0};
  double end[2] = {0.0, 0.0};
};

// A support in a rotated frame at one node (an inclined side): the displacement's
// components along the unit vector n (component 0) and t = (-n_y, n_x) (component 1); a
// held one is imposed like a DOF (its increment over the stage, from the stage's start),
// the other is free. The node must not be among the stage's dofs.
struct RotatedSupport {
  int node = -1;
  double n[2] = {1.0, 0.0};
  bool held[2] = {false, false};
  double increment[2] = {0.0, 0.0};
};

struct Stage {
  std::string name;
  int steps = 1;
  // Prescribed DOFs (2*node + component) and their increment over the stage, relative to
  // their value at the start of the stage (zero: held fixed).
  std::vector<int> dofs;
  std::vector<double> increments;
  std::vector<PressureLoad> pressures;
  std::vector<TractionLoad> tractions;
  BodyForce bodyForce;
  std::vector<RotatedSupport> rotated;
};

struct StepReport {
  std::string stage;
  int stageIndex = 0;            // 0-based stage counter of this solver
  int step = 0;                  // converged steps in this stage so far (1-based)
  int totalSteps = 0;            // converged steps over all stages
  double loadFactor = 0.0;       // in (0, 1]
  int cuts = 0;                  // step halvings before this step converged
  std::vector<double> residuals; // relative residual at each Newton iteration
  // The residual's measured noise level (SolverOptions::noiseFactor; 0: not measured in the
  // converged attempt), and whether the step was accepted by it rather than by residualTol.
  double noise = 0.0;
  bool acceptedAtNoise = false;
  // The floor the step was accepted at (SolverOptions::maxFloor), else the floor of the cut
  // attempts in force (0: none), and whether the step was accepted at a floor rather than
  // by residualTol or the noise.
  double floor = 0.0;
  bool acceptedAtFloor = false;
  std::string lastFailure;       // why the last cut attempt failed (empty if none)
  double loadFactorFrom = 0.0;   // the step went from this load factor to loadFactor
  struct FailedAttempt {         // the attempts of this step that were cut, in order
    double from = 0.0, to = 0.0; // load-factor interval tried
    std::vector<double> residuals;
    std::string failure;
    double noise = 0.0;
  };
  std::vector<FailedAttempt> failedAttempts;
};

// Wall time of one Newton iteration that solved a linear system, by part.
struct IterationTiming {
  double material = 0;  // the batched material call (the REVs, with a DistributedMaterial the
                        // exchange between ranks too)
  double assembly = 0;  // F at the Gauss points, element loop, pressures (without material)
  double factorize = 0; // numeric factorisation (and, first time per stage, the ordering)
  double solve = 0;     // forward/back substitution
  int equations = 0;    // free DOFs
  std::int64_t nonZeros = 0;
};

// Everything the solver needs to go on from a converged step as if it had never stopped:
// the converged fields and where the load stepping stands. A run restarted from it (with
// the material restored to the same committed state) repeats the uninterrupted run bit for
// bit: the next step starts from the same u, load factor and increment.
struct SolverState {
  std::vector<double> u, F, sigma, fint; // as the accessors below
  int stage = 0;                         // index of the stage in progress (runStage calls)
  int totalSteps = 0;                    // converged steps over all stages
  int step = 0;                          // converged steps of that stage
  double loadFactor = 0.0;               // reached in that stage (1: stage finished)
  double nextIncrement = 0.0;            // the next step's load-factor increment
  double residualFloor = 0.0;            // SolverOptions::maxFloor's floor in force (0: none)
  std::vector<double> stageStart;        // u at the start of that stage
  // The last converged step of that stage: its change of u and its load-factor increment
  // (kept with SolverOptions::extrapolate only; empty and 0 before the stage's first step
  // and without it, so a run resumed with it turned on starts from the committed state).
  std::vector<double> lastStepDu;
  double lastStepIncrement = 0.0;
};

class Solver {
public:
  Solver(const Mesh& mesh, BatchedMaterial& material, SolverOptions options = {});

  // Runs a stage to load factor 1; onStep is called after each converged step (after
  // material.commit()). Throws SolverError when a step is cut maxCuts times.
  void runStage(const Stage& stage, const std::function<void(const StepReport&)>& onStep = {});

  const Mesh& mesh() const { return mesh_; }
  int numDofs() const { return 2 * mesh_.numNodes(); }
  // Converged state: nodal displacement (2 per node), Gauss F and Cauchy stress (4 per
  // point, point 4*e+g), internal force f_int (2 per node; at prescribed DOFs it is the
  // reaction the supports exert), and current pressure values.
  const std::vector<double>& displacement() const { return u_; }
  const std::vector<double>& gaussF() const { return F_; }
  const std::vector<double>& gaussCauchy() const { return sigma_; }
  const std::vector<double>& internalForce() const { return fint_; }
  // f_int less the nodal body force (2 per node): the force the supports and the boundary
  // loads exert on the body at each node (internalForce() where there is no gravity).
  std::vector<double> boundaryForce() const;
  // Reference coordinates of the Gauss points (2 per point) and their weight*detJ0.
  std::vector<double> gaussPoints() const;
  const std::vector<double>& gaussWeights() const { return wdet_; }

  // The state after the last converged step (call from runStage's onStep), and the way
  // back to it: after setState(s), the runStage call that makes stage s.stage goes on from
  // s.loadFactor with s.nextIncrement instead of starting the stage; the stages before it
  // are the caller's to skip. Throws SolverError when the sizes do not fit this mesh.
  SolverState state() const;
  void setState(const SolverState& s);

  // DOFs of a group's nodes, component 0 (x) or 1 (y).
  std::vector<int> groupDofs(const std::string& group, int component) const;

  // Timings of every Newton iteration that solved a system, in order (converged or not).
  const std::vector<IterationTiming>& timings() const { return timings_; }

private:
  struct Attempt {
    bool converged = false;
    std::vector<double> residuals;
    std::string failure;
    double noise = 0.0; // measured relative residual noise (0: none measured)
    bool acceptedAtNoise = false;
    // > 0: accepted at this floor (progress_.residualFloor or the attempt's own).
    double floor = 0.0;
  };
  // One Newton attempt from the committed state at load factor lam0 to lam1.
  Attempt attempt(const Stage& stage, const std::vector<double>& stageStart, double lam0,
                  double lam1);
  // Assembles at u_: f_int into fint_, residual R = f_int - f_ext, K on free DOFs and the
  // right-hand side -(R_f + K_fp dup). Evaluates the material (F_, sigma_), with its
  // tangent into dsdF_ when materialTangent.
  void assemble(const Stage& stage, double lam, const std::vector<double>& dup,
                std::vector<double>& R, std::vector<double>& rhs, bool withK, bool materialTangent,
                double& fextNorm);
  // SolverOptions::secantUpdate: the Broyden correction of dsdF_ at every Gauss point from
  // its state at the last update (Fp, sp; moved on where updated) to the current (F_,
  // sigma_); Fc is the committed F.
  void secantCorrect(std::vector<double>& Fp, std::vector<double>& sp,
                     const std::vector<double>& Fc);
  // The element loop and the pressures of assemble(), on the material's last F_, sigma_
  // (and dsdF_ when withK).
  void assembleSystem(const Stage& stage, double lam, const std::vector<double>& dup,
                      std::vector<double>& R, std::vector<double>& rhs, bool withK,
                      double& fextNorm);

  // RotatedSupport: during a stage with rotated supports the equations and the prescribed
  // and free DOFs of those nodes are in their (n, t) frame; u_ stays in x, y. These turn a
  // nodal vector (2 per node) between the two, in place; nothing without such nodes.
  void toLocal(std::vector<double>& v) const;
  void toGlobal(std::vector<double>& v) const;
  // K <- T^T K T for a block of nn nodes (K row-major, 2 nn x 2 nn).
  void rotateBlock(int nn, const int* nodes, double* K) const;

  const Mesh& mesh_;
  BatchedMaterial& material_;
  SolverOptions opt_;
  std::vector<double> dNdX_;      // (p*8 + a)*2 + J
  std::vector<double> wdet_;      // per point
  std::vector<double> nodalArea_; // per node, int N_a dA0: the nodal share of a body force
  double length_ = 1.0;
  std::vector<double> u_, F_, sigma_, fint_;
  std::vector<double> fbody_;           // the nodal body force of the last assembly (empty: none)
  std::vector<int> rotatedOf_;          // node -> index into rotated_, -1 (empty: no rotated node)
  std::vector<RotatedSupport> rotated_; // those of the stage being run
  double nodalForceNorm_ = 0.0; // ||q|| of ResidualScale::NodalForces, from the last assembly
  std::vector<double> dsdF_;
  struct Impl;
  std::shared_ptr<Impl> impl_;
  int stageCount_ = 0;
  int totalSteps_ = 0;
  SolverState progress_; // stage, step, load factor, next increment, stage start
  int cutsOfStep_ = 0;   // cuts of the step being tried (IterationProgress::attempt)
  bool resumePending_ = false;
  std::vector<IterationTiming> timings_;
  double lastMaterialSeconds_ = 0, lastAssemblySeconds_ = 0;
};

} // namespace femxdem::fem
