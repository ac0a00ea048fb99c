// The outputs of a running `femxdem fem biaxial` (apps/FemRunOutput.hpp).
#include "apps/FemRunOutput.hpp"

#include "apps/Say.hpp"
#include "batch/RevSnapshot.hpp"

#include "batch/RevStateFile.hpp"
#include "io/OutputFiles.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace femxdem::apps {

namespace {

// What rank 0 says when it is stopped by SIGTERM or SIGINT: mpirun sends SIGTERM to every
// rank when one of them dies. Composed beforehand (a signal handler may only write(2)).
char gStopMessage[1024] = "";
extern "C" void onStopSignal(int sig) {
  const ssize_t ignored = write(2, gStopMessage, std::strlen(gStopMessage));
  (void)ignored;
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
void setStopMessage(const std::string& text) {
  std::snprintf(gStopMessage, sizeof gStopMessage, "%s", text.c_str());
}

struct CostSplit {
  double before = 0, after = 0; // REV-steps per REV per 0.1 % of eps1 (0: not known)
  double peakQ = 0, peakEps = 0;
};
// The DEM work per unit of strain before the peak of q and after it (issue of cost past the
// peak): from the first point whose work is known to the peak, and from the peak to the end.
// In an extension test (eps1 < 0) the peak is the least q, the strain counted as |eps1|.
CostSplit costAroundPeak(const std::vector<CostPoint>& c, int revs) {
  CostSplit out;
  if (c.empty() || revs < 1) return out;
  const double sign = c.back().eps1 < 0 ? -1.0 : 1.0;
  std::size_t peak = 0, first = c.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (sign * c[i].q > sign * c[peak].q) peak = i;
    if (first == c.size() && c[i].revSteps >= 0) first = i;
  }
  out.peakQ = c[peak].q, out.peakEps = c[peak].eps1;
  auto per = [&](std::size_t i, std::size_t j) {
    const double de = sign * (c[j].eps1 - c[i].eps1);
    if (!(de > 0) || c[i].revSteps < 0 || c[j].revSteps < 0) return 0.0;
    return static_cast<double>(c[j].revSteps - c[i].revSteps) / revs / (de / 1e-3);
  };
  if (first < peak) out.before = per(first, peak);
  out.after = per(peak, c.size() - 1);
  return out;
}

} // namespace

std::function<void(const fem::IterationProgress&)> inStepProgress(double every) {
  using Clock = std::chrono::steady_clock;
  struct Since {
    int step = -1;
    Clock::time_point stepStart, last;
  };
  auto since = std::make_shared<Since>();
  return [since, every](const fem::IterationProgress& p) {
    const auto now = Clock::now();
    if (p.step != since->step) since->step = p.step, since->stepStart = since->last = now;
    if (std::chrono::duration<double>(now - since->last).count() < every) return;
    since->last = now;
    // The step's own line follows when it converges.
    say("  ... next step, attempt %d, iteration %d: residual %.2e, %.0f s into the step\n",
        p.attempt + 1, p.iteration, p.residual,
        std::chrono::duration<double>(now - since->stepStart).count());
  };
}

RunRecorder::RunRecorder(const BiaxialArgs& a, FemRun& run) : a_(a), run_(run) {
  revSecondsSeen_ = run.dem() ? run.revStats().seconds : 0;
  if (run.checkpoint.empty()) return;
  // The REV snapshots of the steps before the checkpoint are on disk from before the stop.
  for (int g : a.saveRevs)
    for (std::size_t k = 0; k < run.resume.state.points.size(); ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "step_%05zu.vtp", k);
      revSeries_[g].emplace_back(run.resume.state.points[k].time,
                                 "gp" + std::to_string(g) + "/" + name);
    }
  // The points from before a resume: their work is not known.
  for (const auto& p : run.resume.state.points)
    if (p.stage == 1) {
      if (costCurve_.empty()) costCurve_.push_back({0.0, 0.0, -1});
      costCurve_.push_back({p.eps1, p.qOverSigma0, -1});
    }
  // The ETA's rate starts from where this process starts: the checkpoint's strain, now.
  if (!run.resume.state.points.empty() && run.resume.state.points.back().stage == 1)
    recent_.emplace_back(run.resume.state.points.back().eps1, 0.0);
  // The REVs' statistics, their wall time among them, come back from the checkpoint when
  // the run restores its material, after this constructor: the first step's REV time is
  // counted from there, not from the zero of a fresh material.
  if (run.dem()) {
    auto restore = std::move(run.resume.restoreMaterial);
    run.resume.restoreMaterial = [this, restore = std::move(restore)] {
      if (restore) restore();
      revSecondsSeen_ = run_.revStats().seconds;
    };
  }
}

void RunRecorder::appendNewtonRows(const fem::StepReport& r, double elapsed) {
  const bool dem = run_.dem();
  const auto st = dem ? run_.revStats() : coupling::DemMaterialStats{};
  const long long active = dem ? st.lastActive : -1;
  const long long revSteps = dem ? st.revSteps : -1;
  const long long fallbacks = dem ? st.fallbacks : -1;
  auto row = [&](int attempt, double from, double to, bool ok, const std::vector<double>& res,
                 const std::string& failure, double noise, bool atNoise, double floor,
                 bool atFloor) {
    std::ostringstream line;
    line << r.stage << "," << r.step << "," << attempt << "," << std::setprecision(12) << from
         << "," << to << "," << (ok ? 1 : 0) << "," << (res.empty() ? 0 : res.size() - 1) << ",";
    for (std::size_t i = 0; i < res.size(); ++i)
      line << (i ? ";" : "") << std::setprecision(3) << res[i];
    std::string why = failure;
    std::replace(why.begin(), why.end(), ',', ';');
    std::replace(why.begin(), why.end(), '\n', ' ');
    line << "," << (ok ? active : -1) << "," << (ok ? revSteps : -1) << "," << (ok ? fallbacks : -1)
         << "," << std::setprecision(4) << elapsed << "," << why << "," << std::setprecision(3)
         << noise << "," << (atNoise ? 1 : 0) << "," << floor << "," << (atFloor ? 1 : 0) << "\n";
    run_.newtonLog += line.str();
  };
  for (std::size_t k = 0; k < r.failedAttempts.size(); ++k) {
    const auto& fa = r.failedAttempts[k];
    row(static_cast<int>(k), fa.from, fa.to, false, fa.residuals, fa.failure, fa.noise, false, 0.0,
        false);
  }
  row(static_cast<int>(r.failedAttempts.size()), r.loadFactorFrom, r.loadFactor, true, r.residuals,
      "", r.noise, r.acceptedAtNoise, r.floor, r.acceptedAtFloor);
}

void RunRecorder::writeRunningFiles() {
  if (!run_.writer) return; // rank 0 writes
  const auto t = std::chrono::steady_clock::now();
  const std::filesystem::path dir = std::filesystem::path(a_.out) / kRunningDir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  io::writeTextAtomically((dir / fem::ResultWriter::kCurve).string(), run_.writer->curveText());
  io::writeTextAtomically((dir / fem::ResultWriter::kGroups).string(), run_.writer->groupsText());
  io::writeTextAtomically((dir / kNewtonLog).string(), run_.newtonLog);
  outputSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void removeRunningFiles(const BiaxialArgs& a) {
  std::error_code ec;
  std::filesystem::remove_all(std::filesystem::path(a.out) / kRunningDir, ec);
}

void RunRecorder::onPoint(const fem::Solver& s, const fem::StepReport* r,
                          const fem::BiaxialPoint& p) {
  const bool dm = run_.dem();
  const auto revStats = dm ? run_.revStats() : coupling::DemMaterialStats{};
  const bool biaxial = !run_.solve();
  if (dm && biaxial && p.stage == 0) isotropicRevSteps_ = revStats.revSteps;
  if (dm && biaxial && p.stage == 1) {
    if (costCurve_.empty()) costCurve_.push_back({0.0, 0.0, isotropicRevSteps_});
    costCurve_.push_back({p.eps1, p.qOverSigma0, revStats.revSteps});
  }
  const auto written = std::chrono::steady_clock::now();
  // Collective for the REVs over MPI ranks: every rank gathers, rank 0 writes.
  const auto fields = run_.material->pointFields();
  const double stage = p.stage, step = p.step, iterations = p.iterations, cuts = p.cuts;
  if (run_.writer)
    run_.writer->writeStep(s, p.time,
                           biaxial
                               ? std::vector<double>{p.eps1, p.qOverSigma0, p.sigma1, p.sigma2,
                                                     p.epsV, p.time, stage, step, iterations, cuts}
                               : std::vector<double>{p.time, stage, step, iterations, cuts},
                           fields);
  if (!r) saveRevSnapshots(0, p.time); // the REVs' state at the start
  outputSeconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - written).count();
  if (!r) return;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  appendNewtonRows(*r, el);
  writeRunningFiles();
  std::string extra;
  if (dm) {
    const auto& st = revStats;
    extra = "  REVs active " + std::to_string(st.lastActive) + "/" +
            std::to_string(run_.numRevs()) + "  REV-steps " + std::to_string(st.revSteps);
    if (a_.tangent == "auto") extra += "  frozen fallbacks " + std::to_string(st.lastFallbacks);
    if (st.unjammed) // REVs accepted without a contact network (coupling/DemMaterial.hpp)
      extra += "  unjammed " + std::to_string(st.lastUnjammed) + " (" +
               std::to_string(st.unjammed) + " in all evaluations)";
    if (biaxial && p.stage == 0) recent_.assign(1, {0.0, el}); // the axial stage starts here
    if (biaxial && p.stage == 1) {
      // The rate of the last steps (wall time over the strain they imposed), not of the whole
      // run: past the peak a unit of strain costs more than before it, and an average from
      // the start would promise too early an end.
      recent_.emplace_back(p.eps1, el);
      if (recent_.size() > kEtaWindow + 1) recent_.pop_front();
      const double done = recent_.back().first - recent_.front().first;
      const double took = recent_.back().second - recent_.front().second;
      if (recent_.size() > 1 && done * a_.strain > 0) {
        const double eta = took * std::max(0.0, (a_.strain - p.eps1) / done);
        extra += "  ETA " + std::to_string(static_cast<long long>(eta)) + "s";
      }
    }
    for (int g : a_.saveRevs) {
      const auto [set, rev] = run_.revOf(g);
      const Material& m = *run_.revSets[static_cast<std::size_t>(set)].material;
      if (m.owns(rev)) // written by the rank that holds the REV
        batch::writeRevState(a_.out + "/rev_gp" + std::to_string(g) + ".h5", m.revState(rev));
    }
    saveRevSnapshots(r->totalSteps, p.time);
  }
  // Where the time of this step's Newton iterations went (the macro solve is replicated
  // on every rank; the REV time includes the exchange between ranks).
  // REVs: every evaluation of the step (the converged attempt's last one, which only
  // checks convergence, and those of cut attempts too); linear solve: every solve.
  double solveS = 0;
  const auto& times = s.timings();
  for (; timingsSeen_ < times.size(); ++timingsSeen_)
    solveS += times[timingsSeen_].factorize + times[timingsSeen_].solve;
  const double materialS = dm ? revStats.seconds - revSecondsSeen_ : 0;
  if (dm) revSecondsSeen_ = revStats.seconds;
  char split[128] = "";
  if (dm)
    std::snprintf(split, sizeof split, "  (REVs %.2fs, linear solve %.3fs, output %.2fs)",
                  materialS, solveS, outputSeconds_);
  outputSeconds_ = 0;
  char noise[96] = "";
  if (r->noise > 0)
    std::snprintf(noise, sizeof noise, ", noise %.1e%s", r->noise,
                  r->acceptedAtNoise ? ", accepted at it" : "");
  if (r->acceptedAtFloor)
    std::snprintf(noise + std::strlen(noise), sizeof noise - std::strlen(noise),
                  ", accepted at the floor %.1e", r->floor);
  const std::string state = biaxial ? formatted("eps1 %.5f  q/sigma0 %+.6f", p.eps1, p.qOverSigma0)
                                    : leadGroup(s, static_cast<std::size_t>(p.stage));
  say("[%-9s step %3d  lf %.4f] %s  newton %d (res %.1e%s)%s  "
      "%.2fs%s%s\n",
      r->stage.c_str(), r->step, r->loadFactor, state.c_str(), p.iterations, r->residuals.back(),
      noise, p.cuts ? ("  cuts " + std::to_string(p.cuts)).c_str() : "", el, split, extra.c_str());
  std::fflush(stdout);
}

void RunRecorder::saveRevSnapshots(int step, double time) {
  if (!run_.dem()) return;
  namespace fs = std::filesystem;
  for (int g : a_.saveRevs) {
    const auto [set, rev] = run_.revOf(g);
    const Material& m = *run_.revSets[static_cast<std::size_t>(set)].material;
    if (!m.owns(rev)) continue; // written by the rank that holds the REV
    const std::string gp = "gp" + std::to_string(g);
    const fs::path dir = fs::path(a_.out) / "revs" / gp;
    fs::create_directories(dir);
    char name[32];
    std::snprintf(name, sizeof name, "step_%05d.vtp", step);
    io::writeTextAtomically((dir / name).string(), batch::revSnapshotVtp(m.revState(rev)));
    auto& series = revSeries_[g];
    // A resumed run redoes no step it has: only steps after the checkpoint come here.
    while (!series.empty() && series.back().first >= time)
      series.pop_back();
    series.emplace_back(time, gp + "/" + name);
    io::writeTextAtomically((fs::path(a_.out) / "revs" / (gp + ".pvd")).string(),
                            batch::revSnapshotCollection(series));
  }
}

std::string RunRecorder::leadGroup(const fem::Solver& s, std::size_t stage) const {
  // The group that drives the stage: the first with an imposed displacement that is not
  // zero, else the first pressed; its mean displacement and its force.
  const auto& groups = run_.problemFile->problem.stages[stage].groups;
  const fem::GroupCondition* lead = nullptr;
  for (const auto& g : groups)
    for (int c = 0; c < 2; ++c)
      if (!lead && g.dof[static_cast<std::size_t>(c)] != fem::GroupCondition::Dof::Free &&
          g.value[static_cast<std::size_t>(c)] != 0.0)
        lead = &g;
  for (const auto& g : groups)
    if (!lead && g.pressured) lead = &g;
  if (!lead) return "all held";
  const auto r = fem::groupResponse(s.mesh(), lead->group, s.displacement(), s.boundaryForce());
  return formatted("%s: ux %+.4e uy %+.4e  Rx %+.4e Ry %+.4e", lead->group.c_str(), r[0], r[1],
                   r[2], r[3]);
}

RunCheckpoints::RunCheckpoints(const BiaxialArgs& a, FemRun& run,
                               const coupling::Communicator& comm, double& outputSeconds)
    : recorded_(a), run_(run), comm_(comm), dir_(a.out),
      launcher_(comm.size() > 1 ? "mpirun -np " + std::to_string(comm.size()) + " femxdem"
                                : std::string("femxdem")),
      killHere_(comm.rank() == a.testKillRank), outputSeconds_(outputSeconds) {
  // A fresh run's first checkpoint replaces those of an earlier run (--overwrite); until
  // then they, and the earlier results, stay.
  if (gRoot) {
    updateStopMessage(run.checkpoint);
    std::signal(SIGTERM, onStopSignal);
    std::signal(SIGINT, onStopSignal);
  }
}

void RunCheckpoints::updateStopMessage(const std::string& last) {
  setStopMessage("\nfemxdem " + run_.command() +
                 ": stopped by a signal (under mpirun: another rank died "
                 "or the job was cancelled); " +
                 (last.empty() ? std::string("no step had converged, start it again\n")
                               : "the run goes on from " + last + " with: " + launcher_ + " " +
                                     run_.command() + " --resume " + recorded_.out + "\n"));
}

void RunCheckpoints::writeRankFile(const std::string& dir) {
  if (!run_.dem()) return;
  const int rank = comm_.rank();
  auto f = io::Hdf5File::create(dir + "/" + rankFileName(rank));
  f.writeAttribute("/", "rank", static_cast<std::int64_t>(rank));
  f.writeAttribute("/", "ranks", static_cast<std::int64_t>(comm_.size()));
  for (std::size_t k = 0; k < run_.revSets.size(); ++k) {
    const auto& set = run_.revSets[k];
    const std::string tail = revSetSuffix(k);
    f.writeAttribute("/", "first_point" + tail, static_cast<std::int64_t>(set.slice.begin));
    f.writeAttribute("/", "end_point" + tail, static_cast<std::int64_t>(set.slice.end));
    f.createGroup("/material" + tail);
    set.material->local().writeCheckpoint(f, "/material" + tail);
  }
  f.commit();
}

void RunCheckpoints::write(const fem::BiaxialState& st) {
  const BiaxialArgs& a = recorded_;
  const int step = st.solver.totalSteps;
  if (step % a.checkpointEvery != 0) return; // every rank skips the same steps
  struct AddTime {                           // into outputSeconds on every way out, exceptions too
    std::chrono::steady_clock::time_point from;
    double& to;
    ~AddTime() {
      to += std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count();
    }
  } addTime{std::chrono::steady_clock::now(), outputSeconds_};
  auto killDuring = [&]() {
    if (a.testKillDuringCheckpoint && killHere_ && step == a.testKillAfterStep) std::raise(SIGKILL);
  };
  if (gRoot) {
    dir_.write(
        step,
        [&](const std::string& dir) {
          comm_.barrier(); // the directory exists: the other ranks write into it
          writeRankFile(dir);
          auto f = io::Hdf5File::create(dir + "/" + kStateFile);
          f.createGroup("/options");
          visitRunSettings(recorded_, [&](const char* key, auto& field) {
            f.writeAttribute("/options", key[0] == '-' ? key + 2 : key, settingText(field));
          });
          f.writeAttribute("/options", "mesh_fingerprint", run_.meshPrint);
          f.writeAttribute("/options", "rev_fingerprint", run_.revPrint);
          if (run_.solve()) f.writeAttribute("/options", "problem_fingerprint", run_.problemPrint);
          f.createGroup("/parallel");
          f.writeAttribute("/parallel", "ranks", static_cast<std::int64_t>(comm_.size()));
          fem::writeBiaxialState(f, "/fem", st);
          f.commit();
          run_.writer->snapshot(dir);
          std::ofstream log(dir + "/" + kNewtonLog);
          log << run_.newtonLog;
          log.close();
          if (!log) throw std::runtime_error("cannot write " + dir + "/" + kNewtonLog);
          comm_.barrier(); // every rank's file is complete
        },
        killDuring);
  } else {
    comm_.barrier();
    writeRankFile(dir_.partDir(step));
    killDuring();
    comm_.barrier();
  }
  comm_.barrier(); // published
  if (gRoot) updateStopMessage(dir_.latest());
  if (!a.testKillDuringCheckpoint && killHere_ && step == a.testKillAfterStep) std::raise(SIGKILL);
}

void reportDemWork(const FemRun& run, const std::vector<CostPoint>& costCurve) {
  if (!run.dem()) return;
  // REVs at equilibrium stop working (issue 7): the DEM work done against a batch whose
  // REVs all ran as long as the slowest one (with several ranks: of each rank's batch).
  const auto st = run.revStats();
  say("DEM work: %lld REV-steps in %lld evaluations (%.2f s, %lld Gauss-point tangents "
      "included); a batch without per-REV equilibrium exit would take %lld (%.1f %% saved)\n",
      static_cast<long long>(st.revSteps), static_cast<long long>(st.evaluations), st.seconds,
      static_cast<long long>(st.tangentEvaluations), static_cast<long long>(st.lockstepRevSteps),
      st.lockstepRevSteps > 0 ? 100.0 * (1.0 - double(st.revSteps) / st.lockstepRevSteps) : 0.0);
  // Where rank 0's REV time went (its own REVs; the particle-steps are every rank's).
  say("REV time on rank 0: %.2f s, of which %.2f s imposing increments and advancing the REVs "
      "(%.3g particle-steps/s), %.2f s in frozen-contact tangents, %.2f s else (copies of "
      "increments, stresses and tangents; with MPI ranks the exchange)\n",
      st.seconds, st.advanceSeconds,
      st.advanceSeconds > 0 ? double(st.particleSteps) / st.advanceSeconds : 0.0, st.tangentSeconds,
      st.seconds - st.advanceSeconds - st.tangentSeconds);
  // What the ranks exchange per evaluation (on one rank: what they would).
  const auto x = run.revExchange();
  say("exchange: %lld collective calls (evaluations, tangents), the last one gathered %lld "
      "bytes on every rank (rank 0 sent %lld); rank 0 spent %.2f s in its REVs and %.3f s "
      "in the exchange\n",
      static_cast<long long>(x.evaluations), static_cast<long long>(x.lastBytesReceived),
      static_cast<long long>(x.lastBytesSent), x.localSeconds, x.exchangeSeconds);
  const CostSplit c = costAroundPeak(costCurve, run.mesh.numGaussPoints());
  if (c.before > 0)
    say("cost: %.3g REV-steps per REV per 0.1 %% of eps1 up to the peak (q/sigma0 %.4f at "
        "eps1 %.4f)%s\n",
        c.before, c.peakQ, c.peakEps,
        c.after > 0 ? (", " + formatted("%.3g", c.after) + " after it (" +
                       formatted("%.2f", c.after / c.before) + "x)")
                          .c_str()
                    : ", none after it (the run ended at its peak)");
}

} // namespace femxdem::apps
