#pragma once
// A plane-strain boundary-value problem on a mesh with named boundary groups: an ordered
// list of load stages, each saying for every group it names which displacement components
// are imposed and which follower pressure acts. A stage states all its conditions: a group
// or component it does not name is free during it (the state reached, displacements and the
// material's, carries over). The material and Newton's controls are the solver's.
//
// Sign conventions: displacements and nominal strains are tension positive (x right, y up);
// pressures are compression positive (they push on the boundary, fem/Solver.hpp).
#include "fem/Mesh.hpp"
#include "fem/Solver.hpp"

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace femxdem::fem {

struct GroupCondition {
  std::string group;
  // How each displacement component (x, y) is held during the stage.
  enum class Dof { Free, Displacement, Strain };
  std::array<Dof, 2> dof{Dof::Free, Dof::Free};
  // Displacement: the component's increment over the stage, relative to its value at the
  // stage's start (0: held where it is), reached linearly in the load factor.
  // Strain: a nominal strain e; the increment is e * L, L the group's mean current
  // coordinate minus that of group `strainFrom`, both at the stage's start (a strain-
  // controlled platen: the biaxial test's top, e = -eps1 relative to the bottom).
  std::array<double, 2> value{0.0, 0.0};
  std::string strainFrom;
  // Follower pressure on the group's edges, ramped from pressureStart to pressure over the
  // stage. pressureStart NaN: the group's pressure at the end of the previous stage (0 in
  // the first stage, or when the previous stage put none on it).
  bool pressured = false;
  double pressure = 0.0;
  double pressureStart = std::numeric_limits<double>::quiet_NaN();
  // Dead traction per component (x, y): a force per unit reference length of the group's
  // edges on the body, fixed in direction, ramped from its value at the end of the
  // previous stage (0 if that stage had none) to `traction`. Not in a component the group
  // holds.
  std::array<bool, 2> tractioned{false, false};
  std::array<double, 2> traction{0.0, 0.0};
  // A support in the group's own frame (an inclined side): the components along its
  // outward unit normal n (0) and its tangent t = (-n_y, n_x) (1), held like ux, uy (an
  // increment over the stage; 0.0 holds it). The group must be straight, and takes no ux,
  // uy, pressure or traction with them. At a node it shares with a group that holds both ux
  // and uy, that group's condition holds (a fixed corner).
  std::array<bool, 2> rotatedHeld{false, false};
  std::array<double, 2> rotatedValue{0.0, 0.0};
};

struct ProblemStage {
  std::string name;
  int steps = 1;
  std::vector<GroupCondition> groups;
};

// What the problem starts from besides the material's own state (REVs at their sigma0 I, an
// analytic law stress-free): gravity, and a geostatic stress at every Gauss point.
struct InitialState {
  // Gravity: the dead body force (0, -unitWeight) per unit reference area in every stage
  // (the weight of a unit volume; with REVs in units of sigma0 per unit length). Without a
  // geostatic stress it is ramped in over the first stage, from 0; with one it acts in full
  // from the start, in equilibrium with that stress.
  double unitWeight = 0.0;
  // Geostatic: sigma_v = surcharge + unitWeight (surface - y) and sigma_h = k0 sigma_v
  // (compression positive) at a point at height y, no shear. surface NaN: the mesh's highest
  // node. The REVs are taken to it before the first stage; an analytic law carries it as an
  // initial stress.
  bool geostatic = false;
  double k0 = 1.0;
  double surcharge = 0.0;
  double surface = std::numeric_limits<double>::quiet_NaN();
};

struct Problem {
  std::vector<ProblemStage> stages;
  InitialState initial;
};

// The geostatic Cauchy stress (tension positive, 4 per Gauss point in the solver's order:
// sigma_xx = -k0 sigma_v, sigma_yy = -sigma_v) of `initial` at every Gauss point of the mesh.
std::vector<double> geostaticStress(const Mesh& mesh, const InitialState& initial);

// Throws std::invalid_argument naming the stage and the group (MeshError for a group the
// mesh lacks, naming the groups it has) when: a stage has no name, a repeated one or fewer
// than one step; a group is named twice in a stage; a strain refers to a missing group or to
// its own; a group has both a pressure and an imposed component (a DOF is either imposed or
// loaded); two groups impose different values on a node they share; a pressure or strain is
// not finite; or the imposed DOFs of a stage leave a rigid-body mode free (a translation or
// the rotation: the stiffness would be singular). And, of the initial state: a unit weight
// that is negative or not finite; a geostatic stress with k0 <= 0, a negative surcharge, or a
// Gauss point where sigma_v would not be a compression (above the surface).
void checkProblem(const Mesh& mesh, const Problem& problem);

// The outward unit normal of a straight boundary group; throws std::invalid_argument naming
// the group where its edges are not on one line (to 1e-6 of an edge's length).
std::array<double, 2> groupNormal(const Mesh& mesh, const std::string& group);

// The pressure group `group` starts stage k with (GroupCondition::pressureStart).
double pressureAtStart(const Problem& problem, std::size_t stage, const std::string& group);
// The traction component c (0 x, 1 y) group `group` starts stage k with.
double tractionAtStart(const Problem& problem, std::size_t stage, const std::string& group,
                       int component);

// The solver's stage k of the problem in the state u the stage starts from.
Stage solverStage(const Mesh& mesh, const Problem& problem, std::size_t stage,
                  const std::vector<double>& uStart);

// Runs the stages on a solver, from the first, or from the stage of `resume` when given
// (the solver's state set to it, the material restored: the stages before it are skipped).
// onStageStart is called before the first step of every stage it starts (not for the stage
// a resume goes on in); onStep after every converged step.
void runProblem(Solver& solver, const Problem& problem,
                const std::function<void(const Solver&, std::size_t stage)>& onStageStart,
                const std::function<void(const StepReport&)>& onStep,
                const SolverState* resume = nullptr);

// The group's mean current coordinate `component` (0 x, 1 y) in displacement u.
double meanCoordinate(const Mesh& mesh, const std::string& group, const std::vector<double>& u,
                      int component);

// A boundary group's response in the state (u, f): its mean ux, mean uy, and Rx, Ry, the
// resultant of f on its nodes, f the internal nodal forces less the body force
// (Solver::boundaryForce): the force the supports and loads there exert on the body, a held
// group's reaction, a loaded group's load.
std::array<double, 4> groupResponse(const Mesh& mesh, const std::string& group,
                                    const std::vector<double>& u, const std::vector<double>& fint);

} // namespace femxdem::fem
