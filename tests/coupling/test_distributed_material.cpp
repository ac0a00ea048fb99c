// The material over MPI ranks (coupling/DistributedMaterial, issue 8). Run by CTest on one
// process and under `mpirun -np 2` (and 3): every check holds for any number of ranks,
// since the reference is a DemMaterial of all points that every rank also builds.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include "batch/DemAdvanceKernel.hpp"
#include "batch/RevPreparation.hpp"
#include "coupling/Communicator.hpp"
#include "coupling/DistributedMaterial.hpp"

#include <Kokkos_Core.hpp>

#include <cmath>
#include <cstring>
#include <limits>

using namespace femxdem;
using Exec = Kokkos::DefaultExecutionSpace;

namespace {
constexpr int kPoints = 7; // not a multiple of 2 or 3: slices of unequal size
const std::vector<batch::RevState>& revs() {
  // Two different packings, alternating, so that a point's stress says which REV it has.
  static const std::vector<batch::RevState> r = [] {
    const auto two = batch::prepareFromSeeds<Exec>(batch::RevParams{}, 30, {1, 2},
                                                   batch::DemControls{}, 4000000);
    std::vector<batch::RevState> all;
    for (int g = 0; g < kPoints; ++g)
      all.push_back(two[static_cast<std::size_t>(g % 2)]);
    return all;
  }();
  return r;
}
std::vector<batch::RevState> sliceOf(const coupling::PointSlice& s) {
  return {revs().begin() + static_cast<std::ptrdiff_t>(s.begin),
          revs().begin() + static_cast<std::ptrdiff_t>(s.end)};
}
// A different small increment at every point.
std::vector<double> trialF() {
  std::vector<double> F;
  for (int g = 0; g < kPoints; ++g)
    F.insert(F.end(), {1.0 + 1e-4 * g, 2e-5 * g, -1e-5 * g, 1.0 - 3e-4});
  return F;
}
bool bitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) return false;
  return true;
}
} // namespace

TEST_CASE("pointSlice: contiguous, in rank order, balanced; more ranks than points refused") {
  for (int ranks = 1; ranks <= 9; ++ranks) {
    std::size_t next = 0;
    for (int r = 0; r < ranks; ++r) {
      const auto s = coupling::pointSlice(9, ranks, r);
      CHECK(s.begin == next);
      CHECK(s.size() >= 9 / static_cast<std::size_t>(ranks));
      CHECK(s.size() <= 9 / static_cast<std::size_t>(ranks) + 1);
      next = s.end;
    }
    CHECK(next == 9);
  }
  CHECK_THROWS_WITH(coupling::pointSlice(8, 9, 0),
                    doctest::Contains("9 MPI ranks for 8 Gauss points"));
}

TEST_CASE("the gathered stresses and tangents are the bits of one material of all points") {
  const auto comm = coupling::Communicator::world();
  const auto slice = coupling::pointSlice(kPoints, comm.size(), comm.rank());
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  coupling::DistributedMaterial<Exec> dist(comm, kPoints, slice, sliceOf(slice), o);
  coupling::DemMaterial<Exec> whole(revs(), o);
  const auto F = trialF();
  for (int tangent : {1, 2}) { // initial, frozen
    std::vector<double> sd, Cd, sw, Cw;
    dist.evaluate(F, sd, &Cd, tangent);
    whole.evaluate(F, sw, &Cw, tangent);
    // Host backends: a REV's path does not depend on the batch it is in, bit for bit (one
    // thread per REV, fixed order). Cuda sums with atomics (fixed point by default, bitwise
    // repeatable in the DEM tests, not yet shown for these paths on a GPU): not tested there.
    if (batch::DemAdvanceKernel<Exec, double>::kSerialTeam) {
      CHECK(bitwiseEqual(sd, sw));
      CHECK(bitwiseEqual(Cd, Cw));
    }
    dist.restore(), whole.restore();
  }
  std::vector<double> s;
  dist.evaluate(F, s, nullptr, 2);
  CHECK(s.size() == 4 * kPoints);
  CHECK(dist.stats().evaluations == 3);
  CHECK(dist.exchange().lastBytesReceived == static_cast<std::int64_t>(8 * 4 * kPoints));
  // The tangent of that trial state, asked for afterwards (fem::Solver, when the stress
  // alone shows the step has not converged): 16 doubles a point, the bits of one material.
  std::vector<double> Cd, sw, Cw;
  dist.trialTangent(F, Cd, 2);
  CHECK(dist.exchange().lastBytesReceived == static_cast<std::int64_t>(8 * 16 * kPoints));
  whole.evaluate(F, sw, nullptr, 2);
  whole.trialTangent(F, Cw, 2);
  if (batch::DemAdvanceKernel<Exec, double>::kSerialTeam) CHECK(bitwiseEqual(Cd, Cw));
  CHECK(dist.stats().tangentEvaluations == whole.stats().tangentEvaluations);
}

TEST_CASE("the REVs' point fields, gathered, are those of one material of all points") {
  const auto comm = coupling::Communicator::world();
  const auto slice = coupling::pointSlice(kPoints, comm.size(), comm.rank());
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  coupling::DistributedMaterial<Exec> dist(comm, kPoints, slice, sliceOf(slice), o);
  coupling::DemMaterial<Exec> whole(revs(), o);
  std::vector<double> s;
  dist.evaluate(trialF(), s, nullptr, 2);
  whole.evaluate(trialF(), s, nullptr, 2);
  dist.commit(), whole.commit();
  const auto fd = dist.pointFields(), fw = whole.pointFields();
  REQUIRE(fd.size() == 2);
  REQUIRE(fw.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(fd[k].name == fw[k].name);
    REQUIRE(fd[k].values.size() == kPoints);
    if (batch::DemAdvanceKernel<Exec, double>::kSerialTeam) CHECK(fd[k].values == fw[k].values);
  }
  CHECK(fd[0].name == "coordination");
  CHECK(fd[1].name == "cohesive_fraction");
  for (std::size_t p = 0; p < kPoints; ++p) {
    CHECK(fd[0].values[p] > 3.0); // a prepared, dense REV: z ~ 4 on its non-rattlers
    CHECK(fd[1].values[p] > 0.5); // and still mostly cohesive after a small increment
    CHECK(fd[1].values[p] <= 1.0);
  }
}

TEST_CASE("statistics are those of one material of all points") {
  const auto comm = coupling::Communicator::world();
  const auto slice = coupling::pointSlice(kPoints, comm.size(), comm.rank());
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  coupling::DistributedMaterial<Exec> dist(comm, kPoints, slice, sliceOf(slice), o);
  coupling::DemMaterial<Exec> whole(revs(), o);
  std::vector<double> s, C;
  dist.evaluate(trialF(), s, &C, 2);
  whole.evaluate(trialF(), s, &C, 2);
  if (batch::DemAdvanceKernel<Exec, double>::kSerialTeam) // same paths, same step counts
    CHECK(dist.stats().revSteps == whole.stats().revSteps);
  CHECK(dist.stats().lastActive == whole.stats().lastActive);
  CHECK(dist.stats().tangentEvaluations == whole.stats().tangentEvaluations);
}

TEST_CASE("a failure at one point is the same MaterialFailure on every rank, then it goes on") {
  const auto comm = coupling::Communicator::world();
  const auto slice = coupling::pointSlice(kPoints, comm.size(), comm.rank());
  coupling::DemMaterialOptions o;
  o.numericalCopies = false;
  coupling::DistributedMaterial<Exec> dist(comm, kPoints, slice, sliceOf(slice), o);
  auto F = trialF();
  const auto before = dist.stats();
  // The last point (on the last rank) gets a deformation gradient it cannot follow: only
  // that rank's REVs fail; every rank must throw, none may wait in the gather.
  F[4 * (kPoints - 1) + 3] = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> s, C;
  std::string message;
  try {
    dist.evaluate(F, s, &C, 2);
  } catch (const fem::MaterialFailure& e) {
    message = e.what();
  }
  REQUIRE(!message.empty());
  CHECK(message.find("deformation gradient is not finite") != std::string::npos);
  if (comm.size() > 1)
    CHECK(message.find("rank " + std::to_string(comm.size() - 1) + " of " +
                       std::to_string(comm.size())) != std::string::npos);
  // The same message on every rank (the Newton log of rank 0 is every rank's).
  CHECK(comm.broadcast(message, 0) == message);
  // A failed evaluation leaves no trace in the statistics, on any rank.
  CHECK(dist.stats().evaluations == before.evaluations);
  CHECK(dist.stats().revSteps == before.revSteps);
  // And the next evaluation works everywhere (the solver cuts the step and tries again).
  dist.restore();
  dist.evaluate(trialF(), s, &C, 2);
  CHECK(s.size() == 4 * kPoints);
  CHECK(std::isfinite(s[4 * (kPoints - 1)]));
}

int main(int argc, char** argv) {
  coupling::MpiEnvironment mpi(argc, argv);
  Kokkos::ScopeGuard kokkos(argc, argv);
  doctest::Context context(argc, argv);
  // Only rank 0 reports; a failure on any rank fails the job through its exit code.
  if (coupling::Communicator::world().rank() != 0) context.setOption("out", "/dev/null");
  return context.run();
}
