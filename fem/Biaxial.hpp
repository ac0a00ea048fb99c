#pragma once
// The biaxial compression test of the paper's Fig. 6 as a ready problem.
//
// Geometry comes with the mesh (width 1, height 2 for FD64/FD128/FD106) and boundary
// groups "bottom", "right", "top", "left". Supports: bottom nodes uy = 0 (rollers), left
// nodes ux = 0 (rollers), the bottom-left node therefore fixed; top nodes have a prescribed
// uy and a free ux (smooth platen). Loads, in two stages:
//   "isotropic": follower pressure on right and top ramped 0 -> sigma0. For a stress-free
//                material this builds the paper's initial isotropic state sigma = -sigma0 I;
//                for a material already at sigma0 (the DEM REVs) it is in equilibrium at once.
//   "axial":     top uy decreases by strain * H (H = current height at the start of the
//                stage), the right pressure stays sigma0. A negative strain pulls the top
//                up: an extension test, in which sigma1 falls below sigma0 (q < 0) and,
//                for a cohesive material, into tension.
// Curve: eps1 = -(mean top uy - its start value)/H (compression positive); sigma1 = minus
// the vertical platen force over the current top width, sigma2 = sigma0, q = sigma1 - sigma2
// (compression-positive principal stresses as in the paper).
#include "fem/Material.hpp"
#include "fem/Mesh.hpp"
#include "fem/Problem.hpp"
#include "fem/Solver.hpp"

#include <functional>
#include <string>
#include <vector>

namespace femxdem::fem {

struct BiaxialOptions {
  double sigma0 = 1.0;    // lateral pressure (compression positive), > 0
  double strain = 0.05;   // final axial strain eps1: in (0, 1) compression, (-1, 0) extension
  int steps = 50;         // steps of the axial stage
  int isotropicSteps = 4; // steps of the isotropic stage
  SolverOptions solver;
};

struct BiaxialPoint {
  int stage = 0;            // 0 isotropic, 1 axial
  int step = 0;             // converged steps within the stage (0: initial state)
  double time = 0.0;        // stage + load factor: 0..1 isotropic, 1..2 axial
  double eps1 = 0.0;        // axial strain, compression positive
  double qOverSigma0 = 0.0; // (sigma1 - sigma2)/sigma0
  double sigma1 = 0.0;      // axial stress from the platen force, compression positive
  double sigma2 = 0.0;      // lateral stress (the applied sigma0)
  double epsV = 0.0;        // volumetric strain -(A - A_H)/A_H, compression positive
  int iterations = 0;       // Newton iterations of the step
  int cuts = 0;             // step cuts before it converged
};

// Throws invalid_argument on bad options and MeshError on a mesh without the four groups
// or without a single bottom-left node. Called by runBiaxial; public so a CLI can refuse
// bad input before any work.
void checkBiaxial(const Mesh& mesh, const BiaxialOptions& options);

// The test as a boundary-value problem (fem/Problem.hpp): the two stages above, the platen a
// nominal strain -strain of the height measured from the bottom group.
Problem biaxialProblem(const BiaxialOptions& options);

using BiaxialObserver = std::function<void(const Solver&, const StepReport*, const BiaxialPoint&)>;

// Where a biaxial run stands after a converged step: enough to go on from there (--resume).
struct BiaxialState {
  SolverState solver;
  double height = 0.0, topStart = 0.0, areaStart = 0.0; // of the axial stage (0 before it)
  std::vector<BiaxialPoint> points;                     // the curve so far
};

// A run to continue: the state, and how to put the material back into the committed state
// it had then (called once the solver exists, before the first step).
struct BiaxialResume {
  BiaxialState state;
  std::function<void()> restoreMaterial;
};

// Runs both stages; onPoint is called for the initial state (StepReport null) and after
// every converged step, then onState with the state after that step. With resume, the
// run goes on from resume->state (onPoint is not called again for its points). Returns all
// points.
std::vector<BiaxialPoint> runBiaxial(const Mesh& mesh, BatchedMaterial& material,
                                     const BiaxialOptions& options,
                                     const BiaxialObserver& onPoint = {},
                                     const BiaxialResume* resume = nullptr,
                                     const std::function<void(const BiaxialState&)>& onState = {});

} // namespace femxdem::fem
