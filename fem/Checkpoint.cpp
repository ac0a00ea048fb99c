#include "fem/Checkpoint.hpp"

#include "io/Hdf5File.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <stdexcept>

namespace femxdem::fem {

namespace fs = std::filesystem;

CheckpointDir::CheckpointDir(std::string runDir)
    : root_((fs::path(runDir) / "checkpoint").string()) {}

namespace {
std::string stepName(int step) {
  char name[32];
  std::snprintf(name, sizeof name, "step_%05d", step);
  return name;
}

// A name this class writes: step_NNNNN or step_NNNNN.part.
bool ownEntry(const fs::path& p) {
  static const std::regex own(R"(step_\d+(\.part)?)");
  return std::regex_match(p.filename().string(), own);
}
} // namespace

std::string CheckpointDir::partDir(int step) const {
  return (fs::path(root_) / (stepName(step) + ".part")).string();
}

void CheckpointDir::write(int step, const std::function<void(const std::string&)>& fill,
                          const std::function<void()>& beforeRename) {
  const fs::path root(root_), final = root / stepName(step), part = partDir(step);
  std::error_code ec;
  fs::remove_all(part, ec);
  fs::create_directories(part, ec);
  if (ec)
    throw std::runtime_error("cannot create checkpoint directory " + part.string() + ": " +
                             ec.message());
  try {
    fill(part.string());
  } catch (...) { // a checkpoint that could not be written whole (a full disk) is no checkpoint
    fs::remove_all(part, ec);
    throw;
  }
  if (beforeRename) beforeRename();
  fs::remove_all(final, ec); // a checkpoint of the same step from an earlier attempt
  fs::rename(part, final, ec);
  if (ec) throw std::runtime_error("cannot rename " + part.string() + ": " + ec.message());
  for (const auto& e : fs::directory_iterator(root))
    if (e.path() != final && ownEntry(e.path()))
      fs::remove_all(e.path(), ec); // older ones, stale .part
}

void CheckpointDir::clear() const {
  std::error_code ec;
  if (!fs::is_directory(root_, ec)) return;
  for (const auto& e : fs::directory_iterator(root_))
    if (ownEntry(e.path())) fs::remove_all(e.path(), ec);
  if (fs::is_empty(root_, ec)) fs::remove(root_, ec);
}

std::string CheckpointDir::latest() const {
  std::error_code ec;
  if (!fs::is_directory(root_, ec)) return "";
  const std::regex complete(R"(step_(\d+))");
  long best = -1;
  std::string out;
  for (const auto& e : fs::directory_iterator(root_)) {
    std::smatch m;
    const std::string n = e.path().filename().string();
    if (!e.is_directory() || !std::regex_match(n, m, complete)) continue;
    const long k = std::stol(m[1]);
    if (k > best) best = k, out = e.path().string();
  }
  return out;
}

namespace {
constexpr int kPointColumns = 10;
constexpr std::int64_t kStateVersion = 1;
} // namespace

void writeBiaxialState(io::Hdf5File& f, const std::string& group, const BiaxialState& s) {
  const std::string g = group + "/";
  const SolverState& v = s.solver;
  f.write(g + "solver/u", v.u);
  f.write(g + "solver/F", v.F);
  f.write(g + "solver/sigma", v.sigma);
  f.write(g + "solver/fint", v.fint);
  f.write(g + "solver/stage_start", v.stageStart);
  f.writeAttribute(g + "solver", "stage", static_cast<std::int64_t>(v.stage));
  f.writeAttribute(g + "solver", "total_steps", static_cast<std::int64_t>(v.totalSteps));
  f.writeAttribute(g + "solver", "step", static_cast<std::int64_t>(v.step));
  f.writeAttribute(g + "solver", "load_factor", v.loadFactor);
  f.writeAttribute(g + "solver", "next_increment", v.nextIncrement);
  f.writeAttribute(g + "solver", "residual_floor", v.residualFloor);
  f.writeAttribute(g + "solver", "last_step_increment", v.lastStepIncrement);
  if (!v.lastStepDu.empty()) f.write(g + "solver/last_step_du", v.lastStepDu);
  std::vector<double> pts;
  for (const auto& p : s.points)
    pts.insert(pts.end(), {static_cast<double>(p.stage), static_cast<double>(p.step), p.time,
                           p.eps1, p.qOverSigma0, p.sigma1, p.sigma2, p.epsV,
                           static_cast<double>(p.iterations), static_cast<double>(p.cuts)});
  f.write(g + "points", pts, {s.points.size(), static_cast<std::uint64_t>(kPointColumns)});
  f.writeAttribute(group, "format_version", kStateVersion);
  f.writeAttribute(group, "height", s.height);
  f.writeAttribute(group, "top_start", s.topStart);
  f.writeAttribute(group, "area_start", s.areaStart);
}

BiaxialState readBiaxialState(const io::Hdf5File& f, const std::string& group) {
  const std::string g = group + "/";
  if (f.readAttributeInt(group, "format_version") != kStateVersion)
    throw std::runtime_error(f.path() + ": biaxial state of format version " +
                             std::to_string(f.readAttributeInt(group, "format_version")) +
                             ", this femxdem reads " + std::to_string(kStateVersion));
  BiaxialState s;
  SolverState& v = s.solver;
  v.u = f.readDoubles(g + "solver/u");
  v.F = f.readDoubles(g + "solver/F");
  v.sigma = f.readDoubles(g + "solver/sigma");
  v.fint = f.readDoubles(g + "solver/fint");
  v.stageStart = f.readDoubles(g + "solver/stage_start");
  v.stage = static_cast<int>(f.readAttributeInt(g + "solver", "stage"));
  v.totalSteps = static_cast<int>(f.readAttributeInt(g + "solver", "total_steps"));
  v.step = static_cast<int>(f.readAttributeInt(g + "solver", "step"));
  v.loadFactor = f.readAttributeDouble(g + "solver", "load_factor");
  v.nextIncrement = f.readAttributeDouble(g + "solver", "next_increment");
  // Written since SolverOptions::maxFloor exists; a checkpoint without it had no floor.
  if (f.hasAttribute(g + "solver", "residual_floor"))
    v.residualFloor = f.readAttributeDouble(g + "solver", "residual_floor");
  // Written since SolverOptions::extrapolate exists; without them the next step starts
  // from the committed state, as every step did then.
  if (f.hasAttribute(g + "solver", "last_step_increment"))
    v.lastStepIncrement = f.readAttributeDouble(g + "solver", "last_step_increment");
  if (v.lastStepIncrement > 0) v.lastStepDu = f.readDoubles(g + "solver/last_step_du");
  std::vector<std::uint64_t> d;
  const auto pts = f.readDoubles(g + "points", &d);
  if (d.size() != 2 || d[1] != kPointColumns)
    throw std::runtime_error(f.path() + ": " + g + "points must have 10 columns");
  for (std::size_t r = 0; r < d[0]; ++r) {
    const double* c = &pts[r * kPointColumns];
    BiaxialPoint p;
    p.stage = static_cast<int>(c[0]), p.step = static_cast<int>(c[1]), p.time = c[2];
    p.eps1 = c[3], p.qOverSigma0 = c[4], p.sigma1 = c[5], p.sigma2 = c[6], p.epsV = c[7];
    p.iterations = static_cast<int>(c[8]), p.cuts = static_cast<int>(c[9]);
    s.points.push_back(p);
  }
  s.height = f.readAttributeDouble(group, "height");
  s.topStart = f.readAttributeDouble(group, "top_start");
  s.areaStart = f.readAttributeDouble(group, "area_start");
  // A damaged checkpoint is refused here, not found out steps later as a NaN.
  auto bad = [&](const std::string& what) {
    throw std::runtime_error(f.path() + ": " + g + what +
                             " (the checkpoint is damaged; resume from an intact copy or start "
                             "the run again)");
  };
  for (const auto* values : {&v.u, &v.F, &v.sigma, &v.fint, &v.stageStart, &v.lastStepDu})
    for (double x : *values)
      if (!std::isfinite(x)) bad("solver/ holds a value that is not finite");
  if (v.stage < 0 || v.stage > 1)
    bad("solver@stage is " + std::to_string(v.stage) + ", not 0 or 1");
  if (v.step < 0 || v.totalSteps < 0) bad("solver@step or total_steps is negative");
  if (!(v.loadFactor >= 0 && v.loadFactor <= 1)) bad("solver@load_factor is outside [0, 1]");
  if (!(v.nextIncrement > 0 && v.nextIncrement <= 1))
    bad("solver@next_increment is outside (0, 1]");
  if (!(v.residualFloor >= 0 && v.residualFloor <= 1))
    bad("solver@residual_floor is outside [0, 1]");
  if (!(v.lastStepIncrement >= 0 && v.lastStepIncrement <= 1))
    bad("solver@last_step_increment is outside [0, 1]");
  // 0 until the isotropic stage has set them.
  if (!(s.height >= 0) || !std::isfinite(s.height) || !std::isfinite(s.topStart) ||
      !(s.areaStart >= 0) || !std::isfinite(s.areaStart))
    bad("height, top_start or area_start is not a finite number >= 0");
  for (const auto& p : s.points)
    if (!std::isfinite(p.eps1) || !std::isfinite(p.qOverSigma0))
      bad("points holds a non-finite value");
  return s;
}

} // namespace femxdem::fem
