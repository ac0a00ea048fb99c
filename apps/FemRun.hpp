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
  // The REVs, one batch per set of contact parameters: one with --rev, several where the
  // regions of a problem have REVs of different parameters (a batch advances one set).
  // Each is spread over the MPI ranks as its own material; none for an analytic material.
  struct RevSet {
    std::string regions;             // its regions, "a+b" ("" with --rev over the whole mesh)
    std::vector<int> points;         // its Gauss points, ascending (empty: every point, REV r at r)
    coupling::PointSlice slice;      // this rank's REVs of it
    batch::RevState rev;             // the REV its points start from: its parameters
    std::unique_ptr<Material> owned; // until the run's material takes it over
    Material* material = nullptr;
    int pointOfRev(std::size_t r) const { return points.empty() ? static_cast<int>(r) : points[r]; }
  };
  std::vector<RevSet> revSets;
  fem::BiaxialOptions options;                   // fem solve: its solver options alone
  std::optional<ProblemFile> problemFile;        // fem solve's problem
  std::string meshPrint, revPrint, problemPrint; // fingerprints the checkpoints record
  std::unique_ptr<io::Hdf5File> resumeFile, rankResumeFile;
  fem::BiaxialResume resume;
  std::string newtonLog;                     // newton.csv: its header, a resume's earlier rows
  std::unique_ptr<fem::ResultWriter> writer; // rank 0 alone writes the results
  std::vector<std::int64_t> placement; // per REV set: this rank's first point, end; then device
  // A material per region ([material.REGION]): the parts, REVs first; empty when one
  // material covers the mesh.
  struct Part {
    std::string region;
    MaterialSpec spec;
    std::vector<int> points;
  };
  std::vector<Part> parts;
  // Gauss point g's REV: its set and its index there ({-1, -1}: an analytic law). Without
  // regions the one set holds every point, REV g at point g.
  std::vector<std::pair<int, int>> revOfPoint;
  std::pair<int, int> revOf(int g) const {
    return revOfPoint.empty() ? std::pair<int, int>{0, g} : revOfPoint[static_cast<std::size_t>(g)];
  }
  // The REVs of every set: their number, and their statistics summed (the sets are
  // evaluated one after the other, every one in every evaluation).
  std::size_t numRevs() const;
  coupling::DemMaterialStats revStats() const;
  coupling::ExchangeStats revExchange() const;

  bool dem() const { return !revSets.empty(); }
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
// What the names of a set of REVs carry in that file: "" for the first (/material,
// first_point), "_k" for the k-th of the others (/material_1, first_point_1, ...).
std::string revSetSuffix(std::size_t set);

} // namespace femxdem::apps
