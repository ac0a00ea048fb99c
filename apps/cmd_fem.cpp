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

int runBiaxialCommand(BiaxialArgs& a, const CLI::App& cmd) {
  const auto comm = coupling::Communicator::world();
  gRoot = comm.rank() == 0;
  FemRun run = setUpBiaxialRun(a, cmd, comm);
  RunRecorder recorder(a, run);
  RunCheckpoints checkpoints(a, run, comm, recorder.outputSeconds());
  const fem::Mesh& mesh = run.mesh;
  if (run.dem())
    say("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s, tangent "
        "%s, sigma0=%g, strain=%g in %d steps, inertial number %.1e -> %s\n",
        mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(),
        run.material->name().c_str(), a.tangent.c_str(), run.options.sigma0, a.strain, a.steps,
        a.dem.controls.inertialNumber, a.out.c_str());
  else
    say("femxdem fem biaxial: %s, %d elements, %d Gauss points, material %s (E=%g, "
        "nu=%g, tangent %s), sigma0=%g, strain=%g in %d steps -> %s\n",
        mesh.source.c_str(), mesh.numElements(), mesh.numGaussPoints(),
        run.material->name().c_str(), a.E, a.nu, a.tangent.c_str(), a.sigma0, a.strain, a.steps,
        a.out.c_str());
  std::fflush(stdout);
  try {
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
  }
  reportDemWork(run, recorder.costCurve());
  say("done: %s/%s, %s, %s, %s\n", a.out.c_str(), fem::ResultWriter::kCurve,
      fem::ResultWriter::kGroups, fem::ResultWriter::kH5, fem::ResultWriter::kXdmf);
  // No rank leaves before rank 0 has published the results (a launcher may tear the job
  // down when the first rank exits).
  comm.barrier();
  return 0;
}

} // namespace

void addFemCommands(CLI::App& root) {
  auto* fem = root.add_subcommand("fem", "FEM layer with analytic materials");
  fem->require_subcommand(1);
  auto args = std::make_shared<BiaxialArgs>();
  auto* b = fem->add_subcommand("biaxial", "Biaxial compression of the paper's Fig. 6 "
                                           "(width 1, height 2)");
  b->add_option("--material", args->material, "elastic | neo-hookean")
      ->check(CLI::IsMember({"elastic", "neo-hookean"}))
      ->capture_default_str();
  b->add_option("--E", args->E, "Young's modulus")->capture_default_str()->check(positive());
  b->add_option("--nu", args->nu, "Poisson ratio")
      ->capture_default_str()
      ->check(finiteIn(-1, 0.5, true, true));
  b->add_option("--sigma0", args->sigma0, "lateral pressure (compression positive)")
      ->capture_default_str()
      ->check(positive());
  auto* mesh = b->add_option("--mesh", args->mesh,
                             "structured NXxNY Q8 mesh (8x8 = FD64, "
                             "8x16 = FD128)")
                   ->capture_default_str();
  b->add_option("--msh", args->msh, "gmsh .msh (2.2 or 4.1) with groups bottom,right,top,left")
      ->excludes(mesh);
  b->add_option("--strain", args->strain,
                "final axial strain eps1, compression positive: in (0, 1), or in (-1, 0) for "
                "an extension test")
      ->capture_default_str()
      ->check(signedStrain(1));
  b->add_option("--steps", args->steps, "steps of the axial stage")
      ->capture_default_str()
      ->check(finiteIn(1, 1e6));
  b->add_option("--iso-steps", args->isotropicSteps, "steps of the isotropic stage")
      ->capture_default_str()
      ->check(finiteIn(1, 1e6));
  b->add_option(
      "--tangent", args->tangent,
      "exact | initial (analytic, default exact); numerical | initial | frozen | auto (with "
      "--rev, default frozen; auto: numerical, frozen where that is not positive definite)");
  b->add_option("--quasi-newton", args->quasiNewton,
                "none (default): the material's tangent at every iteration; secant: the tangent "
                "of each Gauss point corrected after every iteration by a Broyden update along "
                "its own strain change, the material asked for its tangent once per attempt; "
                "anderson: the corrections mixed with those of the last 4 iterates "
                "(docs/validation.md compares them); may change on --resume")
      ->capture_default_str();
  b->add_option("--rev-iterates", args->revIterates,
                "restart: every Newton iteration re-runs the REVs from the last converged step "
                "to the iterate; continue: the REVs go on from the last iterate, each "
                "iteration costing only its own correction (the default with the frozen and "
                "initial tangents; numerical and auto restart); may change on --resume");
  b->add_option("--tangent-update", args->tangentUpdate,
                "iteration: a new tangent at every Newton iteration; attempt: the tangent of "
                "the last converged state serves all iterations of a step (modified Newton: "
                "no tangent and no factorisation after the first); may change on --resume")
      ->capture_default_str();
  b->add_option("--noise-factor", args->noiseFactor,
                "when Newton stalls, measure the residual's noise at that state (one more "
                "evaluation) and accept at this many times it (default 2 with --rev, 0 = off "
                "analytic); the level is in newton.csv; may change on --resume")
      ->check(finiteIn(0, 100));
  b->add_option("--max-floor", args->maxFloor,
                "where Newton would fail at a residual that stopped falling (in an attempt's "
                "last iterations, or in three cut attempts however small the step), accept at "
                "that floor if it is at most this (default 3e-2 with --rev, 0 = off analytic; "
                "docs/design.md); the floor is in newton.csv; may change on --resume")
      ->check(finiteIn(0, 1));
  b->add_option("--extra-iterations", args->extraIterations,
                "an attempt at --max-iterations whose residual is still falling, at a rate that "
                "reaches the tolerance within this many more iterations, goes on for them "
                "instead of being cut (default 15 with --rev, 0 = off analytic; docs/design.md); "
                "may change on --resume")
      ->check(finiteIn(0, 10000));
  b->add_option("--max-cuts", args->maxCuts, "step halvings allowed per step")
      ->capture_default_str()
      ->check(finiteIn(0, 60));
  b->add_option("--max-iterations", args->maxIterations, "Newton iterations before a step is cut")
      ->capture_default_str()
      ->check(finiteIn(1, 10000));
  b->add_option("--out", args->out, "output directory");
  b->add_option("--resume", args->resume,
                "go on with the run in DIR from its last checkpoint (written after every "
                "converged step to DIR/checkpoint/step_NNNNN), with that run's settings");
  b->add_option("--checkpoint-every", args->checkpointEvery,
                "write a checkpoint after every N-th converged step only (a killed run then "
                "resumes from the last multiple of N; on large meshes a checkpoint costs about "
                "a third of a step, docs/parallel.md); not recorded, may change on --resume")
      ->capture_default_str();
  b->add_option("--test-kill-after-step", args->testKillAfterStep,
                "test only: SIGKILL after the checkpoint of this step")
      ->group("");
  b->add_flag("--test-kill-during-checkpoint", args->testKillDuringCheckpoint,
              "test only: with --test-kill-after-step, die before that checkpoint is published")
      ->group("");
  b->add_option("--test-kill-rank", args->testKillRank,
                "test only: the MPI rank that --test-kill-after-step kills")
      ->group("");
  b->add_option("--linear-solver", args->linearSolver,
                "sparse direct solver of the Newton systems: eigen-lu (Eigen SparseLU) or "
                "umfpack (SuiteSparse)")
      ->capture_default_str();
  b->add_flag("--overwrite", args->overwrite, "replace results of an earlier run in --out");
  b->add_option("--rev", args->rev,
                "FEM x DEM: a prepared REV file; every Gauss point starts from it");
  b->add_option("--rev-seeds", args->revSeeds,
                "FEM x DEM: Gauss point g starts from its own REV, prepared from seed "
                "S[g mod k] of this list with the --rev file's parameters and disc count")
      ->delimiter(',');
  b->add_option("--save-revs", args->saveRevs,
                "Gauss points (4 e + g) whose REV state is written to DIR/rev_gpN.h5")
      ->delimiter(',');
  b->add_option("--newton-tol", args->newtonTol,
                "relative residual of Newton (default 1e-9 analytic, 1e-2 with --rev: past "
                "the peak the REVs' stick-slip keeps the residual at 1e-3..1e-2, "
                "docs/validation.md); may change on --resume")
      ->check(finiteIn(0, 1, true, true));
  b->add_option("--residual-scale", args->residualScale,
                "the force --newton-tol is relative to: reactions (the boundary reactions, "
                "max(|f_int|, |f_ext|)) or nodal-forces (|q|, q the sum of the elements' "
                "absolute nodal forces at each free DOF: a mesh-independent measure of REV "
                "noise, docs/validation.md); may change on --resume")
      ->capture_default_str();
  b->add_option("--frozen-tol", args->frozenTol,
                "relative residual of the CG of the frozen-contact tangent (frozen, auto, "
                "initial). The tangent only steers Newton: at 1e-4 the CG of a 100-disc REV "
                "takes 39 iterations instead of 92 and the tangent moves by 5e-6 "
                "(docs/tangents.md); at the default 1e-6 a coupled run of 400-disc REVs takes "
                "the iterations of 1e-10 in 0.78 of the time (docs/validation.md); may change "
                "on --resume")
      ->capture_default_str();
  addDemOptions(b, args->dem);
  // A coupled run's own default (apps/FemRunSetup.cpp), not DemControls' 1e-5.
  b->get_option("--inertial")
      ->description("inertial number I = eps_dot a sqrt(rho/sigma0) of the REVs' imposed "
                    "increments (default 1e-4 with --rev, the paper's quasi-static bound)")
      ->default_str("");
  b->callback([args, b]() {
    const auto comm = coupling::Communicator::world();
    try {
      runBiaxialCommand(*args, *b);
    } catch (const coupling::ReplicatedError& e) {
      // Every rank has this error: rank 0 says it, all return.
      if (comm.rank() == 0) std::fprintf(stderr, "femxdem fem biaxial: error: %s\n", e.what());
      throw CLI::RuntimeError(1);
    } catch (const std::exception& e) {
      if (comm.size() == 1) {
        std::fprintf(stderr, "femxdem fem biaxial: error: %s\n", e.what());
        throw CLI::RuntimeError(1);
      }
      // This rank alone: the others may wait for it in a collective, so the job ends here.
      std::fprintf(stderr,
                   "femxdem fem biaxial: error on MPI rank %d of %d: %s\n  stopping all ranks "
                   "(MPI_Abort); the last checkpoint in the --out directory is resumable\n",
                   comm.rank(), comm.size(), e.what());
      std::fflush(stderr);
      comm.abort(1);
    }
  });
}

} // namespace femxdem::apps
