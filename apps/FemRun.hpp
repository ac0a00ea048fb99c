#pragma once
// A `femxdem fem biaxial` or `fem solve` run as set up on every rank before its first step: the
// mesh, the material (an analytic law, or a REV at every Gauss point spread over the MPI ranks),
// Newton's options and, with --resume, the checkpoint it goes on from. The run loop
// (apps/cmd_fem.cpp) and its outputs (apps/FemRunOutput.hpp) take it from here.
#include "apps/FemRunArgs.hpp"
#include "apps/KokkosSession.hpp"
#include "apps/ProblemFile.hpp"

#include "coupling/Communicator.hpp"
#include "coupling/DistributedMaterial.hpp"

#include "fem/Biaxial.hpp"
#include "fem/Output.hpp"
#include "io/Hdf5File.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace femxdem::apps {

using Material = coupling::DistributedMaterial<Kokkos::DefaultExecutionSpace>;

struct FemRun {
  std::string checkpoint; // the checkpoint of --resume ("": a new run)
  fem::Mesh mesh;
  std::unique_ptr<KokkosSession> kokkos; // declared before the material, which it outlives
  std::unique_ptr<fem::BatchedMaterial> material;
  Material* demMaterial = nullptr;        // the REVs of --rev; nullptr for an analytic material
  coupling::PointSlice slice;             // this rank's Gauss points (REVs)
  batch::RevState rev;                    // the REV of --rev every point starts from
  fem::BiaxialOptions options;            // fem solve: its solver options alone
  std::optional<ProblemFile> problemFile; // fem solve's problem
  std::string meshPrint, revPrint, problemPrint; // fingerprints the checkpoints record
  std::unique_ptr<io::Hdf5File> resumeFile, rankResumeFile;
  fem::BiaxialResume resume;
  std::string newtonLog;                     // newton.csv: its header, a resume's earlier rows
  std::unique_ptr<fem::ResultWriter> writer; // rank 0 alone writes the results
  std::vector<std::int64_t> placement;       // this rank's first point, end, device
  // A material per region ([material.REGION]): the parts, REVs first; empty when one
  // material covers the mesh. revPoints: the Gauss point of every REV, ascending (empty:
  // every Gauss point has one, REV r at point r); revOfPoint its inverse (-1: no REV).
  struct Part {
    std::string region;
    MaterialSpec spec;
    std::vector<int> points;
  };
  std::vector<Part> parts;
  std::vector<int> revPoints, revOfPoint;
  int revIndex(int g) const {
    return revOfPoint.empty() ? g : revOfPoint[static_cast<std::size_t>(g)];
  }
  int pointOfRev(std::size_t r) const {
    return revPoints.empty() ? static_cast<int>(r) : revPoints[r];
  }

  bool dem() const { return demMaterial != nullptr; }
  bool solve() const { return problemFile.has_value(); }
  // "fem biaxial" or "fem solve", for messages.
  std::string command() const { return solve() ? "fem solve" : "fem biaxial"; }
};

// The columns of curve.csv: fem biaxial's, or fem solve's (where, the groups in groups.csv
// being the problem's load-displacement curves, it lists the steps).
const std::vector<std::string>& curveColumns();
const std::vector<std::string>& solveCurveColumns();

// Every rank checks the same options, reads the same files and builds its slice of the
// REVs; whatever fails on any rank stops all of them here with one message
// (coupling::agree). Fills in the defaults that depend on the material (a.tangent,
// a.noiseFactor, ...), so `a` is then the run's settings as a checkpoint records them.
FemRun setUpBiaxialRun(BiaxialArgs& a, const CLI::App& cmd, const coupling::Communicator& comm);

// The checkpoint file of one rank's REVs.
std::string rankFileName(int rank);

} // namespace femxdem::apps
