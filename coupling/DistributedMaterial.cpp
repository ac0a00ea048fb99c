#include "coupling/DistributedMaterial.hpp"

#include <chrono>
#include <sstream>

namespace femxdem::coupling {

namespace {
// Outcome of a rank's local evaluation, ordered by severity (the worst one wins).
constexpr std::int64_t kOk = 0, kMaterialFailure = 1, kError = 2;
// Values per rank in the outcome exchange: outcome, then the local statistics.
constexpr std::size_t kOutcomeFields = 11;

std::vector<std::int64_t> packStats(std::int64_t outcome, const DemMaterialStats& s) {
  return {outcome,         s.evaluations, s.tangentEvaluations, s.revSteps,  s.lockstepRevSteps,
          s.particleSteps, s.lastActive,  s.lastFallbacks,      s.fallbacks, s.lastUnjammed,
          s.unjammed};
}
} // namespace

template <class ExecSpace>
DistributedMaterial<ExecSpace>::DistributedMaterial(const Communicator& comm,
                                                    std::size_t totalPoints, PointSlice slice,
                                                    const std::vector<batch::RevState>& localRevs,
                                                    const DemMaterialOptions& options)
    : comm_(comm), totalPoints_(totalPoints), slice_(slice) {
  const PointSlice expected = pointSlice(totalPoints, comm_.size(), comm_.rank());
  if (slice.begin != expected.begin || slice.end != expected.end ||
      localRevs.size() != slice.size())
    throw std::invalid_argument("DistributedMaterial: the REVs given are not this rank's slice "
                                "(pointSlice) of the Gauss points");
  auto local = options;
  local.firstPoint = slice.begin;
  local_ = std::make_unique<DemMaterial<ExecSpace>>(localRevs, local);
  for (int r = 0; r < comm_.size(); ++r)
    pointsPerRank_.push_back(static_cast<int>(pointSlice(totalPoints, comm_.size(), r).size()));
  global_ = local_->stats();
}

template <class ExecSpace>
std::pair<int, std::int64_t> DistributedMaterial<ExecSpace>::exchangeOutcome(std::int64_t outcome) {
  const auto all = comm_.allGather(packStats(outcome, local_->stats()));
  int worstRank = -1;
  std::int64_t worst = kOk;
  for (int r = 0; r < comm_.size(); ++r) {
    const std::int64_t o = all[static_cast<std::size_t>(r) * kOutcomeFields];
    if (o > worst) worst = o, worstRank = r;
  }
  if (worst != kOk) return {worstRank, worst};
  DemMaterialStats g;
  g.seconds = global_.seconds; // this rank's wall time, as its split:
  g.advanceSeconds = local_->stats().advanceSeconds;
  g.tangentSeconds = local_->stats().tangentSeconds;
  for (int r = 0; r < comm_.size(); ++r) {
    const std::int64_t* v = &all[static_cast<std::size_t>(r) * kOutcomeFields];
    g.evaluations = std::max(g.evaluations, v[1]); // every rank evaluates every time
    g.tangentEvaluations += v[2], g.revSteps += v[3], g.lockstepRevSteps += v[4];
    g.particleSteps += v[5], g.lastActive += v[6], g.lastFallbacks += v[7], g.fallbacks += v[8];
    g.lastUnjammed += v[9], g.unjammed += v[10];
  }
  global_ = g;
  return {-1, kOk};
}

template <class ExecSpace> void DistributedMaterial<ExecSpace>::gatherStats() {
  exchangeOutcome(kOk);
  global_.seconds = local_->stats().seconds;
}

template <class ExecSpace>
void DistributedMaterial<ExecSpace>::evaluate(const std::vector<double>& F,
                                              std::vector<double>& cauchy,
                                              std::vector<double>* dCauchydF, int tangent) {
  collective(
      F,
      [&](const std::vector<double>& localF, std::vector<double>& c, std::vector<double>& t) {
        local_->evaluate(localF, c, dCauchydF ? &t : nullptr, tangent);
      },
      &cauchy, dCauchydF);
}

template <class ExecSpace>
void DistributedMaterial<ExecSpace>::trialTangent(const std::vector<double>& F,
                                                  std::vector<double>& dCauchydF, int tangent) {
  collective(
      F,
      [&](const std::vector<double>& localF, std::vector<double>&, std::vector<double>& t) {
        local_->trialTangent(localF, t, tangent);
      },
      nullptr, &dCauchydF);
}

template <class ExecSpace>
template <class LocalCall>
void DistributedMaterial<ExecSpace>::collective(const std::vector<double>& F, const LocalCall& call,
                                                std::vector<double>* cauchy,
                                                std::vector<double>* dCauchydF) {
  if (F.size() != 4 * totalPoints_)
    throw std::invalid_argument("DistributedMaterial: F has the wrong size");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> localF(F.begin() + static_cast<std::ptrdiff_t>(4 * slice_.begin),
                                   F.begin() + static_cast<std::ptrdiff_t>(4 * slice_.end));
  std::vector<double> localCauchy, localTangent;
  const DemMaterialStats before = local_->stats();
  std::int64_t outcome = kOk;
  std::string message;
  try {
    call(localF, localCauchy, localTangent);
  } catch (const fem::MaterialFailure& e) {
    outcome = kMaterialFailure, message = e.what();
  } catch (const std::exception& e) {
    outcome = kError, message = e.what();
  }
  const auto t1 = std::chrono::steady_clock::now();
  const auto [rank, worst] = exchangeOutcome(outcome);
  if (worst != kOk) {
    // As on one rank, a failed evaluation leaves no trace in the statistics.
    local_->setStats(before);
    std::string why = comm_.broadcast(message, rank);
    if (comm_.size() > 1) {
      std::ostringstream m;
      m << "rank " << rank << " of " << comm_.size() << " (Gauss points "
        << pointSlice(totalPoints_, comm_.size(), rank).begin << "-"
        << pointSlice(totalPoints_, comm_.size(), rank).end - 1 << "): " << why;
      why = m.str();
    }
    if (worst == kMaterialFailure) throw fem::MaterialFailure(why);
    throw ReplicatedError(why);
  }
  // One Allgatherv of 4 (stress), 16 (tangent) or 20 (both) doubles per point.
  const std::size_t ns = cauchy ? 4 : 0, nt = dCauchydF ? 16 : 0, per = ns + nt;
  const std::size_t n = slice_.size();
  std::vector<double> packed(per * n);
  for (std::size_t p = 0; p < n; ++p) {
    if (cauchy) std::copy(&localCauchy[4 * p], &localCauchy[4 * p] + 4, &packed[per * p]);
    if (dCauchydF)
      std::copy(&localTangent[16 * p], &localTangent[16 * p] + 16, &packed[per * p + ns]);
  }
  std::vector<int> counts(pointsPerRank_.size());
  for (std::size_t r = 0; r < counts.size(); ++r)
    counts[r] = static_cast<int>(per) * pointsPerRank_[r];
  std::vector<double> all;
  comm_.allGatherv(packed, counts, all);
  if (cauchy) cauchy->resize(4 * totalPoints_);
  if (dCauchydF) dCauchydF->resize(16 * totalPoints_);
  for (std::size_t p = 0; p < totalPoints_; ++p) {
    if (cauchy) std::copy(&all[per * p], &all[per * p] + 4, &(*cauchy)[4 * p]);
    if (dCauchydF) std::copy(&all[per * p + ns], &all[per * p + ns] + 16, &(*dCauchydF)[16 * p]);
  }
  const auto t2 = std::chrono::steady_clock::now();
  ++exchange_.evaluations;
  exchange_.lastBytesSent = static_cast<std::int64_t>(sizeof(double) * packed.size());
  exchange_.lastBytesReceived = static_cast<std::int64_t>(sizeof(double) * all.size());
  exchange_.localSeconds += std::chrono::duration<double>(t1 - t0).count();
  exchange_.exchangeSeconds += std::chrono::duration<double>(t2 - t1).count();
  global_.seconds += std::chrono::duration<double>(t2 - t0).count();
}

template <class ExecSpace> batch::RevState DistributedMaterial<ExecSpace>::revState(int g) const {
  if (!owns(g))
    throw std::logic_error("DistributedMaterial::revState: Gauss point " + std::to_string(g) +
                           " belongs to another rank");
  return local_->revState(g - static_cast<int>(slice_.begin));
}

template <class ExecSpace>
std::vector<fem::PointField> DistributedMaterial<ExecSpace>::pointFields() const {
  auto fields = local_->pointFields(); // the same names on every rank
  const std::size_t per = fields.size(), local = slice_.size();
  if (per == 0) return fields;
  std::vector<double> packed(per * local), all;
  for (std::size_t p = 0; p < local; ++p)
    for (std::size_t k = 0; k < per; ++k)
      packed[per * p + k] = fields[k].values[p];
  std::vector<int> counts(pointsPerRank_.size());
  for (std::size_t r = 0; r < counts.size(); ++r)
    counts[r] = static_cast<int>(per) * pointsPerRank_[r];
  comm_.allGatherv(packed, counts, all);
  for (std::size_t k = 0; k < per; ++k) {
    fields[k].values.resize(totalPoints_);
    for (std::size_t p = 0; p < totalPoints_; ++p)
      fields[k].values[p] = all[per * p + k];
  }
  return fields;
}

template class DistributedMaterial<Kokkos::DefaultExecutionSpace>;

} // namespace femxdem::coupling
