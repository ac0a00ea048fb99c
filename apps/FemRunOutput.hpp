#pragma once
// The outputs of a running `femxdem fem biaxial` (apps/FemRun.hpp): the progress line and
// the newton.csv rows of every converged step, the results, the checkpoints with the
// message a stopped run leaves, and the summary of the DEM work at the end.
#include "apps/FemRun.hpp"

#include "fem/Checkpoint.hpp"

#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace femxdem::apps {

// One axial point of a coupled run: eps1, q/sigma0 and the REV-steps done by then (-1: not
// known, a point from before a resume).
struct CostPoint {
  double eps1, q;
  long long revSteps;
};

// Inside a step: a line on Newton's progress (attempt, iteration, residual, time in the
// step) when `every` seconds have passed since the step began or since the last such
// line (0: after every iteration), so that a step of many minutes is not silent. For rank 0.
std::function<void(const fem::IterationProgress&)> inStepProgress(double every);

// The folder of the tables of a run in progress (RunRecorder::writeRunningFiles), removed
// once the run has finished.
inline constexpr const char* kRunningDir = "running";
void removeRunningFiles(const BiaxialArgs& a);

// Per converged step: the results (rank 0), one newton.csv row per attempt, the progress
// line, the REVs of --save-revs; the DEM work per point for the cost lines at the end.
class RunRecorder {
public:
  RunRecorder(const BiaxialArgs& a, FemRun& run);
  // fem::BiaxialObserver: r is null for the initial state.
  void onPoint(const fem::Solver& s, const fem::StepReport* r, const fem::BiaxialPoint& p);
  // Wall time spent writing outputs since the last progress line (it prints it).
  double& outputSeconds() { return outputSeconds_; }
  const std::vector<CostPoint>& costCurve() const { return costCurve_; }

private:
  void appendNewtonRows(const fem::StepReport& r, double elapsed);
  // DIR/running/{curve,groups,newton}.csv: the run's tables up to this step, each file
  // complete at any moment, for watching a run that has not finished (the final files
  // appear in DIR only at the end; a killed run's stay in its checkpoint).
  void writeRunningFiles();
  // --save-revs: each chosen REV's state at this step as DIR/revs/gpN/step_NNNNN.vtp and the
  // series so far as DIR/revs/gpN.pvd (ParaView's time series; batch/RevSnapshot.hpp).
  void saveRevSnapshots(int step, double time);
  // fem solve's progress: the stage's leading group, its displacement and force.
  std::string leadGroup(const fem::Solver& s, std::size_t stage) const;

  const BiaxialArgs& a_;
  FemRun& run_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::size_t timingsSeen_ = 0;
  double revSecondsSeen_ = 0;
  double outputSeconds_ = 0;
  std::vector<CostPoint> costCurve_;
  std::map<int, std::vector<std::pair<double, std::string>>> revSeries_; // per --save-revs point
  long long isotropicRevSteps_ = -1; // at the end of the isotropic stage
  // (eps1, wall seconds) of this process's last axial steps: the rate the ETA goes by.
  static constexpr std::size_t kEtaWindow = 5;
  std::deque<std::pair<double, double>> recent_;
};

// The checkpoint after every --checkpoint-every-th converged step: every rank writes its
// REVs into the directory rank 0 fills, rank 0 publishes it once all files are there. Also
// what rank 0 says when a signal stops it (the command to go on with).
class RunCheckpoints {
public:
  // Installs the SIGTERM/SIGINT message on rank 0; `a` is the run's settings as recorded.
  RunCheckpoints(const BiaxialArgs& a, FemRun& run, const coupling::Communicator& comm,
                 double& outputSeconds);
  void write(const fem::BiaxialState& st);
  std::string latest() const { return dir_.latest(); }
  void clear() { dir_.clear(); }

private:
  void updateStopMessage(const std::string& last);
  void writeRankFile(const std::string& dir);

  BiaxialArgs recorded_; // a copy: visitRunSettings takes fields by reference
  FemRun& run_;
  const coupling::Communicator& comm_;
  fem::CheckpointDir dir_;
  std::string launcher_;
  bool killHere_;
  double& outputSeconds_;
};

// The last lines of a run: the DEM work, the exchange between ranks and the cost per 0.1 %
// of eps1 before the peak and after it.
void reportDemWork(const FemRun& run, const std::vector<CostPoint>& costCurve);

} // namespace femxdem::apps
