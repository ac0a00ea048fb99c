// `femxdem fem ...`: the FEM layer with analytic materials or a REV at every Gauss point.
// Parses options; the run is set up (apps/FemRun.hpp), advanced here, and recorded
// (apps/FemRunOutput.hpp), one progress line per converged step.
#include "apps/Commands.hpp"
#include "apps/FemRun.hpp"
#include "apps/FemRunOutput.hpp"
#include "apps/Say.hpp"

#include "coupling/Communicator.hpp"

#include "fem/Biaxial.hpp"
#include "io/OutputFiles.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

namespace femxdem::apps {

namespace {

// fem solve: the problem's stages (fem::runProblem), a point per converged step.
void runSolveStages(FemRun& run, RunRecorder& recorder, RunCheckpoints& checkpoints) {
  fem::Solver solver(run.mesh, *run.material, run.options.solver);
  const bool resumed = !run.checkpoint.empty();
  if (resumed) {
    solver.setState(run.resume.state.solver);
    if (run.resume.restoreMaterial) run.resume.restoreMaterial();
  }
  std::vector<fem::BiaxialPoint> points;
  if (resumed) points = run.resume.state.points;
  auto record = [&](const fem::StepReport* r) {
    fem::BiaxialPoint p;
    p.stage = r ? r->stageIndex : 0;
    p.step = r ? r->step : 0;
    p.time = r ? r->stageIndex + r->loadFactor : 0.0;
    p.iterations = r ? static_cast<int>(r->residuals.size()) - 1 : 0;
    p.cuts = r ? r->cuts : 0;
    points.push_back(p);
    recorder.onPoint(solver, r, p);
    if (!r) return;
    fem::BiaxialState st;
    st.solver = solver.state();
    st.points = points;
    checkpoints.write(st);
  };
  if (!resumed) record(nullptr);
  fem::runProblem(
      solver, run.problemFile->problem, {}, [&](const fem::StepReport& r) { record(&r); },
      resumed ? &run.resume.state.solver : nullptr);
}

int runFemCommand(BiaxialArgs& a, const CLI::App& cmd) {
  const auto comm = coupling::Communicator::world();
  gRoot = comm.rank() == 0;
  FemRun run = setUpBiaxialRun(a, cmd, comm);
  RunRecorder recorder(a, run);
  RunCheckpoints checkpoints(a, run, comm, recorder.outputSeconds());
  const fem::Mesh& mesh = run.mesh;
  // fem::SolverOptions::tangentPerAttempt, the default with REVs
  const char* perStep = a.tangentUpdate == "attempt" ? " (one per step)" : "";
  if (run.solve()) {
    const auto& stages = run.problemFile->problem.stages;
    int steps = 0;
    for (const auto& st : stages)
      steps += st.steps;
    say("femxdem fem solve: %s, %s, %d elements, %d Gauss points, material %s, tangent %s%s, "
        "%zu stages of %d steps%s -> %s\n",
        a.problem.c_str(), mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(),
        run.material->name().c_str(), a.tangent.c_str(), perStep, stages.size(), steps,
        run.dem() ? formatted(", inertial number %.1e", a.dem.controls.inertialNumber).c_str() : "",
        a.out.c_str());
  } else if (run.dem())
    say("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s, tangent "
        "%s%s, sigma0=%g, strain=%g in %d steps, inertial number %.1e -> %s\n",
        mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(),
        run.material->name().c_str(), a.tangent.c_str(), perStep, run.options.sigma0, a.strain,
        a.steps, a.dem.controls.inertialNumber, a.out.c_str());
  else
    say("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s (E=%g, "
        "nu=%g, tangent %s), sigma0=%g, strain=%g in %d steps -> %s\n",
        mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(),
        run.material->name().c_str(), a.E, a.nu, a.tangent.c_str(), a.sigma0, a.strain, a.steps,
        a.out.c_str());
  std::fflush(stdout);
  try {
    if (run.solve())
      runSolveStages(run, recorder, checkpoints);
    else
      fem::runBiaxial(
          mesh, *run.material, run.options,
          [&](const fem::Solver& s, const fem::StepReport* r, const fem::BiaxialPoint& p) {
            recorder.onPoint(s, r, p);
          },
          run.checkpoint.empty() ? nullptr : &run.resume,
          [&](const fem::BiaxialState& st) { checkpoints.write(st); });
  } catch (const fem::SolverError& e) {
    const std::string last = checkpoints.latest();
    // Every rank ran the same Newton iterations: all of them stop here with this message.
    std::string what = e.what();
    if (run.dem() && e.residualFloor() > 0)
      what += "\n  the REVs' stresses scatter from one evaluation to the next at this state "
              "(docs/validation.md, \"Mesh study FD64 / FD106 / FD128\"): go on with "
              "--resume " +
              a.out +
              " --max-floor F (or --newton-tol F), F above that level, or run again at a "
              "smaller --inertial (--residual-scale nodal-forces makes that level the same "
              "on every mesh)";
    throw coupling::ReplicatedError(
        what +
        (last.empty() ? "" : "\n  the results up to the last converged step are in " + last));
  }
  if (gRoot) {
    io::writeTextAtomically((std::filesystem::path(a.out) / kNewtonLog).string(), run.newtonLog);
    run.writer->finish();
    checkpoints.clear(); // the finished results replace it
    removeRunningFiles(a);
  }
  reportDemWork(run, recorder.costCurve());
  say("done: %s/%s, %s, %s, %s\n", a.out.c_str(), fem::ResultWriter::kCurve,
      fem::ResultWriter::kGroups, fem::ResultWriter::kH5, fem::ResultWriter::kXdmf);
  // No rank leaves before rank 0 has published the results (a launcher may tear the job
  // down when the first rank exits).
  comm.barrier();
  return 0;
}

// The options of a run, fem biaxial's (biaxial) or fem solve's (all but the geometry and
// loading of the biaxial test, which its problem file gives).
void addRunOptions(CLI::App* b, BiaxialArgs& a, bool biaxial) {
  b->add_option("--material", a.material, "elastic | neo-hookean")
      ->check(CLI::IsMember({"elastic", "neo-hookean"}))
      ->capture_default_str();
  b->add_option("--E", a.E, "Young's modulus")->capture_default_str()->check(positive());
  b->add_option("--nu", a.nu, "Poisson ratio")
      ->capture_default_str()
      ->check(finiteIn(-1, 0.5, true, true));
  if (biaxial) {
    b->add_option("--sigma0", a.sigma0, "lateral pressure (compression positive)")
        ->capture_default_str()
        ->check(positive());
    auto* mesh = b->add_option("--mesh", a.mesh,
                               "structured NXxNY Q8 mesh (8x8 = FD64, "
                               "8x16 = FD128)")
                     ->capture_default_str();
    b->add_option("--msh", a.msh, "gmsh .msh (2.2 or 4.1) with groups bottom,right,top,left")
        ->excludes(mesh);
    b->add_option("--strain", a.strain,
                  "final axial strain eps1, compression positive: in (0, 1), or in (-1, 0) for "
                  "an extension test")
        ->capture_default_str()
        ->check(signedStrain(1));
    b->add_option("--steps", a.steps, "steps of the axial stage")
        ->capture_default_str()
        ->check(finiteIn(1, 1e6));
    b->add_option("--iso-steps", a.isotropicSteps, "steps of the isotropic stage")
        ->capture_default_str()
        ->check(finiteIn(1, 1e6));
  }
  b->add_option(
      "--tangent", a.tangent,
      "exact | initial (analytic, default exact); numerical | initial | frozen | auto (with "
      "--rev, default frozen; auto: numerical, frozen where that is not positive definite)");
  b->add_option("--quasi-newton", a.quasiNewton,
                "none (default): the material's tangent at every iteration; secant: the tangent "
                "of each Gauss point corrected after every iteration by a Broyden update along "
                "its own strain change, the material asked for its tangent once per attempt; "
                "anderson: the corrections mixed with those of the last 4 iterates "
                "(docs/validation.md compares them); may change on --resume")
      ->capture_default_str();
  b->add_option("--extrapolate", a.extrapolate,
                "each step's Newton iterations start from the last converged state moved on by "
                "this part of the last step's displacement change, scaled to this step (0: from "
                "the converged state; 1: the load path's linear extrapolation; docs/design.md); "
                "may change on --resume")
      ->capture_default_str()
      ->check(finiteIn(0, 1));
  b->add_option("--rev-iterates", a.revIterates,
                "restart: every Newton iteration re-runs the REVs from the last converged step "
                "to the iterate; continue: the REVs go on from the last iterate, each "
                "iteration costing only its own correction (the default with the frozen and "
                "initial tangents; numerical and auto restart); may change on --resume");
  b->add_option("--tangent-update", a.tangentUpdate,
                "iteration: a new tangent at every Newton iteration; attempt: the tangent of "
                "the last converged state serves all iterations of a step (modified Newton: "
                "no tangent and no factorisation after the first; the default with --rev and "
                "the frozen or initial tangent, iteration otherwise); may change on --resume");
  b->add_option("--noise-factor", a.noiseFactor,
                "when Newton stalls, measure the residual's noise at that state (one more "
                "evaluation) and accept at this many times it (default 2 with --rev, 0 = off "
                "analytic); the level is in newton.csv; may change on --resume")
      ->check(finiteIn(0, 100));
  b->add_option("--max-floor", a.maxFloor,
                "where Newton would fail at a residual that stopped falling (in an attempt's "
                "last iterations, or in three cut attempts however small the step), accept at "
                "that floor if it is at most this (default 3e-2 with --rev, 0 = off analytic; "
                "docs/design.md); the floor is in newton.csv; may change on --resume")
      ->check(finiteIn(0, 1));
  b->add_option("--extra-iterations", a.extraIterations,
                "an attempt at --max-iterations whose residual is still falling, at a rate that "
                "reaches the tolerance within this many more iterations, goes on for them "
                "instead of being cut (default 15 with --rev, 0 = off analytic; docs/design.md); "
                "may change on --resume")
      ->check(finiteIn(0, 10000));
  b->add_option("--max-cuts", a.maxCuts, "step halvings allowed per step")
      ->capture_default_str()
      ->check(finiteIn(0, 60));
  b->add_option("--max-iterations", a.maxIterations, "Newton iterations before a step is cut")
      ->capture_default_str()
      ->check(finiteIn(1, 10000));
  b->add_option("--out", a.out, "output directory");
  b->add_option("--resume", a.resume,
                "go on with the run in DIR from its last checkpoint (written after every "
                "converged step to DIR/checkpoint/step_NNNNN), with that run's settings");
  b->add_option("--checkpoint-every", a.checkpointEvery,
                "write a checkpoint after every N-th converged step only (a killed run then "
                "resumes from the last multiple of N; on large meshes a checkpoint costs about "
                "a third of a step, docs/parallel.md); not recorded, may change on --resume")
      ->capture_default_str();
  b->add_option("--progress-every", a.progressEvery,
                "inside a long step, a line on Newton's progress at most every S seconds (0: "
                "after every iteration); not recorded, may change on --resume")
      ->capture_default_str()
      ->check(finiteIn(0, 1e9));
  b->add_option("--test-kill-after-step", a.testKillAfterStep,
                "test only: SIGKILL after the checkpoint of this step")
      ->group("");
  b->add_flag("--test-kill-during-checkpoint", a.testKillDuringCheckpoint,
              "test only: with --test-kill-after-step, die before that checkpoint is published")
      ->group("");
  b->add_option("--test-kill-rank", a.testKillRank,
                "test only: the MPI rank that --test-kill-after-step kills")
      ->group("");
  b->add_option("--linear-solver", a.linearSolver,
                "sparse direct solver of the Newton systems: eigen-lu (Eigen SparseLU) or "
                "umfpack (SuiteSparse)")
      ->capture_default_str();
  b->add_flag("--overwrite", a.overwrite, "replace results of an earlier run in --out");
  b->add_option("--rev", a.rev, "FEM x DEM: a prepared REV file; every Gauss point starts from it");
  b->add_option("--rev-seeds", a.revSeeds,
                "FEM x DEM: Gauss point g starts from its own REV, prepared from seed "
                "S[g mod k] of this list with the --rev file's parameters and disc count")
      ->delimiter(',');
  b->add_option("--save-revs", a.saveRevs,
                "Gauss points (4 e + g) whose REV state is written to DIR/rev_gpN.h5")
      ->delimiter(',');
  b->add_option("--newton-tol", a.newtonTol,
                "relative residual of Newton (default 1e-9 analytic, 1e-2 with --rev: past "
                "the peak the REVs' stick-slip keeps the residual at 1e-3..1e-2, "
                "docs/validation.md); may change on --resume")
      ->check(finiteIn(0, 1, true, true));
  b->add_option("--residual-scale", a.residualScale,
                "the force --newton-tol is relative to: reactions (the boundary reactions, "
                "max(|f_int|, |f_ext|)) or nodal-forces (|q|, q the sum of the elements' "
                "absolute nodal forces at each free DOF: a mesh-independent measure of REV "
                "noise, docs/validation.md); may change on --resume")
      ->capture_default_str();
  b->add_option("--frozen-tol", a.frozenTol,
                "relative residual of the CG of the frozen-contact tangent (frozen, auto, "
                "initial). The tangent only steers Newton: at 1e-4 the CG of a 100-disc REV "
                "takes 39 iterations instead of 92 and the tangent moves by 5e-6 "
                "(docs/tangents.md); at the default 1e-6 a coupled run of 400-disc REVs takes "
                "the iterations of 1e-10 in 0.78 of the time (docs/validation.md); may change "
                "on --resume")
      ->capture_default_str();
  addDemOptions(b, a.dem);
  // A coupled run's own default (apps/FemRunSetup.cpp), not DemControls' 1e-5.
  b->get_option("--inertial")
      ->description("inertial number I = eps_dot a sqrt(rho/sigma0) of the REVs' imposed "
                    "increments (default 1e-4 with --rev, the paper's quasi-static bound)")
      ->default_str("");
}

void addRunCallback(CLI::App* b, const std::shared_ptr<BiaxialArgs>& a) {
  b->callback([a, b]() {
    const auto comm = coupling::Communicator::world();
    try {
      runFemCommand(*a, *b);
    } catch (const coupling::ReplicatedError& e) {
      // Every rank has this error: rank 0 says it, all return.
      if (comm.rank() == 0)
        std::fprintf(stderr, "femxdem fem %s: error: %s\n", b->get_name().c_str(), e.what());
      throw CLI::RuntimeError(1);
    } catch (const std::exception& e) {
      if (comm.size() == 1) {
        std::fprintf(stderr, "femxdem fem %s: error: %s\n", b->get_name().c_str(), e.what());
        throw CLI::RuntimeError(1);
      }
      // This rank alone: the others may wait for it in a collective, so the job ends here.
      std::fprintf(stderr,
                   "femxdem fem %s: error on MPI rank %d of %d: %s\n  stopping all ranks "
                   "(MPI_Abort); the last checkpoint in the --out directory is resumable\n",
                   b->get_name().c_str(), comm.rank(), comm.size(), e.what());
      std::fflush(stderr);
      comm.abort(1);
    }
  });
}

} // namespace

void addFemCommands(CLI::App& root) {
  auto* fem = root.add_subcommand("fem", "FEM layer: the biaxial test and any boundary-value "
                                         "problem, with an analytic law or a REV at every "
                                         "Gauss point");
  fem->require_subcommand(1);
  auto biaxialArgs = std::make_shared<BiaxialArgs>();
  auto* b = fem->add_subcommand("biaxial", "Biaxial compression of the paper's Fig. 6 "
                                           "(width 1, height 2)");
  addRunOptions(b, *biaxialArgs, true);
  addRunCallback(b, biaxialArgs);
  auto solveArgs = std::make_shared<BiaxialArgs>();
  auto* s = fem->add_subcommand("solve", "Any plane-strain boundary-value problem from a problem "
                                         "file: its mesh, material and load stages "
                                         "(docs/problems.md)");
  s->add_option("problem", solveArgs->problem,
                "PROBLEM.toml: [mesh], [material] and the [[stage]]s (examples/ has some); "
                "left out with --resume");
  addRunOptions(s, *solveArgs, false);
  addRunCallback(s, solveArgs);
}

} // namespace femxdem::apps
