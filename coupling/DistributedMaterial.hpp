#pragma once
// The FEM x DEM material over MPI ranks (issue 8). Rank r owns a contiguous slice of the
// Gauss points (pointSlice) and a DemMaterial -- one RevBatch -- of only those REVs, on
// its own GPU where there is one. evaluate() takes every point's F (the FEM is replicated:
// every rank assembles and solves the same system), advances the local REVs, and gathers
// every point's Cauchy stress and tangent on every rank with one MPI_Allgatherv: 4 doubles
// a point without tangent, 20 with (32 or 160 bytes), 16 for a trialTangent(). REV state never
// crosses ranks.
//
// Identical results for any number of ranks: a REV's path depends on its own state and
// increment only (each REV is advanced by its own team with its own time step, equilibrium
// test and step limit; nothing is reduced over the batch), so the local batches compute
// the very bits one batch of all REVs computes; the gather copies them bit for bit; every
// rank then runs the same deterministic assembly and LU on the same numbers, so the
// Newton iterates, step cuts and results are those of one rank. (This needs the same
// binary and libraries on every rank: a BLAS that picks its kernels by CPU could round
// differently on different nodes.)
//
// Failures are agreed: the outcome of every rank's local evaluation (ok, a MaterialFailure,
// another error) travels with the statistics in one MPI_Allgather before the data, so a
// REV that fails on one rank becomes the same step cut (MaterialFailure with that rank's
// message) on all of them, and any other error the same ReplicatedError on all: no rank
// is left waiting in a collective.
#include "coupling/Communicator.hpp"
#include "coupling/DemMaterial.hpp"

#include <memory>
#include <string>
#include <vector>

namespace femxdem::coupling {

// The per-iteration exchange of the last evaluate(), for performance reports.
struct ExchangeStats {
  std::int64_t evaluations = 0;
  std::int64_t lastBytesSent = 0;     // this rank's slice of the gathered arrays
  std::int64_t lastBytesReceived = 0; // every point's (what each rank ends up holding)
  double localSeconds = 0;            // local REV evaluations, summed
  double exchangeSeconds = 0;         // the two collectives (waiting for slower ranks too)
};

template <class ExecSpace> class DistributedMaterial final : public fem::BatchedMaterial {
public:
  // localRevs: the REVs of this rank's slice, in point order (localRevs[i] is point
  // slice.begin + i). Every rank must construct it (no collective here).
  DistributedMaterial(const Communicator& comm, std::size_t totalPoints, PointSlice slice,
                      const std::vector<batch::RevState>& localRevs,
                      const DemMaterialOptions& options);

  std::size_t numPoints() const override { return totalPoints_; }
  std::vector<std::string> tangentNames() const override { return local_->tangentNames(); }
  // Collective: every rank calls it with the same F.
  void evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                std::vector<double>* dCauchydF, int tangent) override;
  // Collective, like evaluate(): every rank's local trial tangent, gathered (16 doubles a
  // point).
  void trialTangent(const std::vector<double>& F, std::vector<double>& dCauchydF,
                    int tangent) override;
  void commit() override { local_->commit(); }
  void restore() override { local_->restore(); }
  std::string name() const override { return local_->name(); }
  // Collective: every rank's local fields, gathered in point order.
  std::vector<fem::PointField> pointFields() const override;

  const PointSlice& slice() const { return slice_; }
  bool owns(int g) const {
    return g >= 0 && static_cast<std::size_t>(g) >= slice_.begin &&
           static_cast<std::size_t>(g) < slice_.end;
  }
  // The local material: its checkpoint is this rank's restart file; revState of a point
  // this rank owns (global index g: local_->revState(g - slice.begin)).
  DemMaterial<ExecSpace>& local() { return *local_; }
  const DemMaterial<ExecSpace>& local() const { return *local_; }
  batch::RevState revState(int g) const;
  // Statistics summed over all ranks (the same on every rank) as of the last evaluate();
  // lockstepRevSteps is the sum of each rank's batch (its slowest REV), lastActive and
  // lastFallbacks count every point. seconds is this rank's wall time in evaluate().
  const DemMaterialStats& stats() const { return global_; }
  const ExchangeStats& exchange() const { return exchange_; }
  // After a resume: the sums of the restored local statistics (collective).
  void gatherStats();

private:
  Communicator comm_;
  std::size_t totalPoints_;
  PointSlice slice_;
  std::unique_ptr<DemMaterial<ExecSpace>> local_;
  std::vector<int> pointsPerRank_;
  DemMaterialStats global_;
  ExchangeStats exchange_;
  // One collective: outcome and local statistics of every rank; fills global_. Returns the
  // lowest rank with the worst outcome (-1 if all are fine) and that outcome.
  std::pair<int, std::int64_t> exchangeOutcome(std::int64_t outcome);
  // The local call on this rank's slice of F, the agreement on its outcome, then the
  // gather of what was asked for (cauchy, dCauchydF: either may be null).
  template <class LocalCall>
  void collective(const std::vector<double>& F, const LocalCall& call, std::vector<double>* cauchy,
                  std::vector<double>* dCauchydF);
};

} // namespace femxdem::coupling
