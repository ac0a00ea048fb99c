// The settings a checkpoint records, the fingerprints of the mesh and the REV, and the
// reading of them by --resume.
#include "apps/FemRunArgs.hpp"
#include "apps/ProblemFile.hpp"

#include "fem/Checkpoint.hpp"
#include "fem/Output.hpp"
#include "io/Hdf5File.hpp"

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace femxdem::apps {

std::string settingText(const std::string& x) {
  return x;
}
std::string settingText(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x); // round-trips exactly
  return b;
}
std::string settingText(int x) {
  return std::to_string(x);
}
std::string settingText(long long x) {
  return std::to_string(x);
}
std::string settingText(const std::vector<int>& x) {
  std::string out;
  for (std::size_t i = 0; i < x.size(); ++i)
    out += (i ? "," : "") + std::to_string(x[i]);
  return out;
}
std::string settingText(batch::ContactPrecision x) {
  return contactPrecisionName(x);
}
void parseSetting(const std::string& t, std::string& x) {
  x = t;
}
void parseSetting(const std::string& t, batch::ContactPrecision& x) {
  x = contactPrecisionFromName(t);
}
void parseSetting(const std::string& t, double& x) {
  x = std::stod(t);
}
void parseSetting(const std::string& t, int& x) {
  x = std::stoi(t);
}
void parseSetting(const std::string& t, long long& x) {
  x = std::stoll(t);
}
void parseSetting(const std::string& t, std::vector<int>& x) {
  x.clear();
  std::stringstream in(t);
  std::string item;
  while (std::getline(in, item, ','))
    x.push_back(std::stoi(item));
}

namespace {
struct Fingerprint {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i)
      h = (h ^ c[i]) * 1099511628211ull;
  }
  void text(const std::string& t) { // its length first: "ab" + "c" is not "a" + "bc"
    const std::uint64_t n = t.size();
    bytes(&n, sizeof n);
    bytes(t.data(), t.size());
  }
  template <class T> void add(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  template <class T, std::size_t N> void add(const std::array<T, N>& v) {
    bytes(v.data(), N * sizeof(T));
  }
  std::string hex() const {
    char b[20];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};
} // namespace

std::string fingerprint(const fem::Mesh& m) {
  Fingerprint f;
  f.add(m.x), f.add(m.conn);
  for (const auto& [name, edges] : m.boundaries) {
    f.bytes(name.data(), name.size());
    f.add(edges);
  }
  return f.hex();
}
std::string fingerprint(const batch::RevState& r) {
  Fingerprint f;
  const auto& p = r.params;
  const double q[] = {p.sigma0, p.kn(), p.kt(), p.mu, p.fc(), p.density, p.meanDiameter};
  f.bytes(q, sizeof q);
  f.add(r.H), f.add(r.H0), f.add(r.F), f.add(r.x), f.add(r.y), f.add(r.r), f.add(r.vx);
  f.add(r.vy), f.add(r.omega), f.add(r.ci), f.add(r.cj), f.add(r.ft), f.add(r.cohesive);
  return f.hex();
}

std::string fingerprint(const ProblemFile& p) {
  Fingerprint f;
  f.text(p.meshFile), f.text(p.law), f.text(p.rev);
  const double q[] = {
      static_cast<double>(p.nx), static_cast<double>(p.ny), p.width, p.height, p.E, p.nu};
  f.bytes(q, sizeof q);
  f.add(p.revSeeds);
  const auto& in = p.problem.initial;
  if (in.unitWeight != 0 || in.geostatic) { // a problem without [initial] keeps its print
    const double i[] = {in.unitWeight, double(in.geostatic), in.k0, in.surcharge, in.surface};
    f.bytes(i, sizeof i);
  }
  for (const auto& s : p.problem.stages) {
    f.text(s.name);
    f.bytes(&s.steps, sizeof s.steps);
    for (const auto& g : s.groups) {
      f.text(g.group), f.text(g.strainFrom);
      const int dofs[] = {static_cast<int>(g.dof[0]), static_cast<int>(g.dof[1]),
                          g.pressured ? 1 : 0};
      f.bytes(dofs, sizeof dofs);
      const double v[] = {g.value[0],
                          g.value[1],
                          g.pressure,
                          g.pressureStart,
                          g.traction[0],
                          g.traction[1],
                          double(g.tractioned[0]),
                          double(g.tractioned[1])};
      f.bytes(v, sizeof v);
      if (g.rotatedHeld[0] || g.rotatedHeld[1]) { // a problem without them keeps its print
        const double r[] = {double(g.rotatedHeld[0]), double(g.rotatedHeld[1]), g.rotatedValue[0],
                            g.rotatedValue[1]};
        f.bytes(r, sizeof r);
      }
    }
  }
  return f.hex();
}

std::string regionsFingerprint(const ProblemFile& p, const fem::Mesh& m) {
  Fingerprint f;
  for (const auto& [region, spec] : p.regionMaterials) {
    f.text(region), f.text(spec.law), f.text(spec.rev);
    const double q[] = {spec.E, spec.nu};
    f.bytes(q, sizeof q);
    f.add(spec.revSeeds);
    const auto it = m.regions.find(region);
    f.add(it == m.regions.end() ? std::vector<int>() : it->second);
  }
  return f.hex();
}

bool givenOption(const CLI::App& cmd, const std::string& key) {
  const CLI::Option* o = cmd.get_option_no_throw(key);
  if (!o && key.rfind("--", 0) == 0) o = cmd.get_option_no_throw(key.substr(2));
  return o && o->count() > 0;
}

namespace {
// Newton's own controls, which a resumed run may change (the way on from a step that failed
// at the REVs' noise floor, or from an iteration limit): the steps from the checkpoint on
// then differ from those of the uninterrupted run, by the user's choice.
bool changeableOnResume(const std::string& key) {
  return key == "--newton-tol" || key == "--max-iterations" || key == "--max-cuts" ||
         key == "--residual-scale" || key == "--frozen-tol" || key == "--quasi-newton" ||
         key == "--noise-factor" || key == "--rev-iterates" || key == "--tangent-update" ||
         key == "--max-floor" || key == "--extra-iterations" || key == "--extrapolate";
}

// Settings added after checkpoints were first written: what a checkpoint without one stands
// for. nullptr: nothing (the setting must be recorded); "": the option's default, which
// those runs had; else the value those runs had where it is not the default (--max-floor:
// before it existed no step was accepted at a floor; --extra-iterations: none was given).
const char* whereNotRecorded(const std::string& key) {
  if (key == "--max-floor" || key == "--extra-iterations") return "0";
  // Its default was iteration until attempt became the default with REVs.
  if (key == "--tangent-update") return "iteration";
  if (key == "--residual-scale" || key == "--frozen-tol" || key == "--quasi-newton" ||
      key == "--noise-factor" || key == "--rev-iterates" || key == "--problem" ||
      key == "--extrapolate")
    return "";
  return nullptr;
}
} // namespace

std::string resumeSettings(BiaxialArgs& a, const CLI::App& cmd) {
  namespace fs = std::filesystem;
  const std::string dir = a.resume;
  // A finished run has its results and no checkpoint; results beside a checkpoint are
  // those of an earlier run that an --overwrite run, killed, has not replaced yet.
  const std::string cp = fem::CheckpointDir(dir).latest();
  if (cp.empty() && fs::exists(fs::path(dir) / fem::ResultWriter::kXdmf))
    throw std::invalid_argument("--resume " + dir + ": the run there has finished (" +
                                fem::ResultWriter::kXdmf + " exists); nothing to resume");
  if (cp.empty())
    throw std::invalid_argument(
        "--resume " + dir + ": no checkpoint in " + dir +
        "/checkpoint (the run stopped before its first step converged, or "
        "the directory is not a femxdem fem biaxial or fem solve run); start it "
        "again "
        "without --resume");
  auto f = io::Hdf5File::openRead((fs::path(cp) / kStateFile).string());
  std::string mismatches;
  visitRunSettings(a, [&](const char* key, auto& field) {
    const std::string name = key[0] == '-' ? key + 2 : key;
    if (!f.hasAttribute("/options", name)) {
      const char* was = whereNotRecorded(key);
      if (!was)
        throw std::invalid_argument(f.path() + " does not record the setting " + key +
                                    ": it is not the checkpoint of a femxdem fem run, "
                                    "or it is damaged");
      if (*was && !givenOption(cmd, key)) parseSetting(was, field);
      return; // an option given again holds from here on
    }
    const std::string stored = f.readAttributeString("/options", name);
    const bool given = key[0] == '-' && givenOption(cmd, key);
    if (given && changeableOnResume(key)) return; // the new value holds from here on
    if ((given || key[0] != '-') && settingText(field) != stored)
      mismatches +=
          std::string("\n  ") + key + " " + settingText(field) + " (the run has " + stored + ")";
    try {
      parseSetting(stored, field);
    } catch (const std::exception&) { // std::stoi's own message is "stoi"
      throw std::invalid_argument(f.path() + ": the recorded setting " + key + " = '" + stored +
                                  "' is not a valid value (the checkpoint is damaged)");
    }
  });
  if (!mismatches.empty())
    throw std::invalid_argument("--resume " + dir +
                                ": these settings differ from the run's:" + mismatches +
                                "\n  leave them out to go on with the run's own settings, or "
                                "start a new run in another directory");
  if (givenOption(cmd, "--out") && a.out != dir)
    throw std::invalid_argument("--resume " + dir + " goes on writing into " + dir +
                                "; leave out --out " + a.out);
  a.out = dir;
  return cp;
}

} // namespace femxdem::apps
