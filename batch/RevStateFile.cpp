#include "batch/RevStateFile.hpp"

#include "batch/RevBatch.hpp"
#include "batch/RevPreparation.hpp"
#include "io/Hdf5File.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace femxdem::batch {

constexpr std::int64_t kFormatVersion = 1;

void writeRevState(const std::string& path, const RevState& s) {
  auto f = io::Hdf5File::create(path);
  auto vec4 = [](const std::array<double, 4>& a) {
    return std::vector<double>(a.begin(), a.end());
  };
  f.write("/cell/H", vec4(s.H), {2, 2});
  f.write("/cell/H0", vec4(s.H0), {2, 2});
  f.write("/cell/F", vec4(s.F), {2, 2});
  f.write("/particles/x", s.x);
  f.write("/particles/y", s.y);
  f.write("/particles/r", s.r);
  const std::size_t n = s.r.size();
  f.write("/particles/vx", s.vx.size() == n ? s.vx : std::vector<double>(n, 0.0));
  f.write("/particles/vy", s.vy.size() == n ? s.vy : std::vector<double>(n, 0.0));
  f.write("/particles/omega", s.omega.size() == n ? s.omega : std::vector<double>(n, 0.0));
  f.write("/contacts/i", s.ci);
  f.write("/contacts/j", s.cj);
  f.write("/contacts/fn", s.fn);
  f.write("/contacts/ft", s.ft);
  f.write("/contacts/cohesive", s.cohesive);
  f.write("/stress",
          std::vector<double>{s.stress[0], s.stress[3], 0.5 * (s.stress[1] + s.stress[2])});
  f.write("/stress_full", vec4(s.stress), {2, 2});
  const auto& p = s.params;
  f.writeAttribute("/", "sigma0", p.sigma0);
  f.writeAttribute("/", "kn", p.kn());
  f.writeAttribute("/", "kt", p.kt());
  f.writeAttribute("/", "mu", p.mu);
  f.writeAttribute("/", "fc", p.fc());
  f.writeAttribute("/", "seed", static_cast<std::int64_t>(s.seed));
  f.writeAttribute("/", "kappa", p.kappa);
  f.writeAttribute("/", "kn_kt", p.knOverKt);
  f.writeAttribute("/", "pstar", p.pstar);
  f.writeAttribute("/", "radius_ratio", p.radiusRatio);
  f.writeAttribute("/", "density", p.density);
  f.writeAttribute("/", "mean_diameter", p.meanDiameter);
  f.writeAttribute("/", "prepared", static_cast<std::int64_t>(s.prepared ? 1 : 0));
  f.writeAttribute("/", "format_version", kFormatVersion);
  f.commit();
}

namespace {

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
bool allFinite(const std::array<double, 4>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
double det(const std::array<double, 4>& m) {
  return m[0] * m[3] - m[1] * m[2];
}

} // namespace

void validateRevState(const RevState& s, const std::string& path) {
  const std::string hint = " (the file is damaged or was not written by femxdem; make the REV "
                           "again with `femxdem rev prepare`)";
  auto bad = [&](const std::string& what) { throw RevBatchError(path + ": " + what + hint); };
  const auto& p = s.params;
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(p.sigma0)) bad("attribute sigma0 must be a positive number");
  if (!positive(p.kappa) || !positive(p.knOverKt)) bad("attributes kn and kt must be positive");
  if (!std::isfinite(p.mu) || p.mu < 0) bad("attribute mu must be a number >= 0");
  if (!std::isfinite(p.pstar) || p.pstar < 0) bad("attribute fc must be a number <= 0");
  if (!positive(p.meanDiameter)) bad("attribute mean_diameter must be positive");
  if (!positive(p.density)) bad("attribute density must be positive");
  if (!std::isfinite(p.radiusRatio) || p.radiusRatio < 1)
    bad("attribute radius_ratio must be >= 1");
  for (auto [name, m] : {std::pair{"/cell/H", &s.H}, {"/cell/H0", &s.H0}, {"/cell/F", &s.F}})
    if (!allFinite(*m) || !(det(*m) > 0)) {
      std::ostringstream o;
      o << name << " = [" << (*m)[0] << " " << (*m)[1] << "; " << (*m)[2] << " " << (*m)[3]
        << "] must be finite with a positive determinant (it has " << det(*m) << ")";
      bad(o.str());
    }
  const std::size_t n = s.r.size();
  if (n < 2) bad("/particles/r holds " + std::to_string(n) + " discs");
  for (auto [name, v] : {std::pair{"/particles/vx", &s.vx},
                         {"/particles/vy", &s.vy},
                         {"/particles/omega", &s.omega}})
    if (v->size() != n || !allFinite(*v))
      bad(std::string(name) + " must hold one finite number per disc (" + std::to_string(n) + ")");
  for (std::size_t k = 0; k < s.ci.size(); ++k) {
    const std::int32_t i = s.ci[k], j = s.cj[k];
    if (i < 0 || j < 0 || i >= static_cast<std::int32_t>(n) || j >= static_cast<std::int32_t>(n) ||
        i == j) {
      std::ostringstream o;
      o << "contact " << k << " joins discs " << i << " and " << j << ", not two of the " << n
        << " discs (/contacts/i, /contacts/j)";
      bad(o.str());
    }
    if (!std::isfinite(s.fn[k]) || !std::isfinite(s.ft[k]))
      bad("contact " + std::to_string(k) + " has a force that is not finite (/contacts/fn, ft)");
    if (s.cohesive[k] > 1)
      bad("contact " + std::to_string(k) + ": /contacts/cohesive must be 0 or 1");
  }
  if (!allFinite(s.stress)) bad("/stress_full must be finite");
  // Discs may overlap at their contacts by about f_n / k_n, a / kappa for a contact force
  // of a sigma0: allow a hundred times that (and at least 5 % of the smaller radius).
  try {
    validatePacking(s, std::max(0.05, 100.0 / p.kappa), PackingSource::RevFile);
  } catch (const RevBatchError& e) {
    bad(e.what());
  }
}

RevState readRevState(const std::string& path) {
  auto f = io::Hdf5File::openRead(path);
  RevState s;
  auto mat = [&](const char* name) {
    std::vector<std::uint64_t> d;
    auto v = f.readDoubles(name, &d);
    if (v.size() != 4) throw RevBatchError(path + ": " + name + " must be a 2x2 matrix");
    return std::array<double, 4>{v[0], v[1], v[2], v[3]};
  };
  // Per-disc and per-contact data are one value per disc or contact: a list, not a table.
  auto list = [&](auto read, const char* name) {
    std::vector<std::uint64_t> d;
    auto v = (f.*read)(name, &d);
    if (d.size() != 1)
      throw RevBatchError(path + ": " + name + " must be a list (one dimension), it has " +
                          std::to_string(d.size()));
    return v;
  };
  if (!f.exists("/cell/H") || !f.exists("/particles/r"))
    throw RevBatchError(path + " is not a femxdem REV file (no /cell/H or /particles/r)");
  if (f.hasAttribute("/", "format_version")) {
    const std::int64_t version = f.readAttributeInt("/", "format_version");
    if (version < 1 || version > kFormatVersion)
      throw RevBatchError(path + ": format_version " + std::to_string(version) +
                          "; this femxdem reads REV files of format version 1 to " +
                          std::to_string(kFormatVersion) + " (docs/rev-file-format.md)");
  }
  s.H = mat("/cell/H");
  s.H0 = f.exists("/cell/H0") ? mat("/cell/H0") : s.H;
  s.F = f.exists("/cell/F") ? mat("/cell/F") : std::array<double, 4>{1, 0, 0, 1};
  s.x = list(&io::Hdf5File::readDoubles, "/particles/x");
  s.y = list(&io::Hdf5File::readDoubles, "/particles/y");
  s.r = list(&io::Hdf5File::readDoubles, "/particles/r");
  if (s.r.size() > static_cast<std::size_t>(kMaxParticlesPerRev))
    throw RevBatchError(path + ": " + std::to_string(s.r.size()) +
                        " discs, more than a REV holds (" + std::to_string(kMaxParticlesPerRev) +
                        ")");
  if (s.x.size() != s.r.size() || s.y.size() != s.r.size())
    throw RevBatchError(path + ": /particles/x, y and r differ in length");
  if (f.exists("/particles/vx")) {
    s.vx = list(&io::Hdf5File::readDoubles, "/particles/vx");
    s.vy = list(&io::Hdf5File::readDoubles, "/particles/vy");
    s.omega = list(&io::Hdf5File::readDoubles, "/particles/omega");
  } else {
    s.vx.assign(s.r.size(), 0.0), s.vy.assign(s.r.size(), 0.0), s.omega.assign(s.r.size(), 0.0);
  }
  s.ci = list(&io::Hdf5File::readInts, "/contacts/i");
  s.cj = list(&io::Hdf5File::readInts, "/contacts/j");
  s.fn = list(&io::Hdf5File::readDoubles, "/contacts/fn");
  s.ft = list(&io::Hdf5File::readDoubles, "/contacts/ft");
  s.cohesive = list(&io::Hdf5File::readBytes, "/contacts/cohesive");
  const std::size_t nc = s.ci.size();
  if (s.cj.size() != nc || s.fn.size() != nc || s.ft.size() != nc || s.cohesive.size() != nc)
    throw RevBatchError(path + ": the /contacts datasets differ in length");
  if (f.exists("/stress_full")) {
    s.stress = mat("/stress_full");
  }
  auto& p = s.params;
  p.sigma0 = f.readAttributeDouble("/", "sigma0");
  p.mu = f.readAttributeDouble("/", "mu");
  const double kn = f.readAttributeDouble("/", "kn"), kt = f.readAttributeDouble("/", "kt");
  const double fc = f.readAttributeDouble("/", "fc");
  p.kappa = kn / p.sigma0;
  p.knOverKt = kn / kt;
  p.meanDiameter =
      f.hasAttribute("/", "mean_diameter") ? f.readAttributeDouble("/", "mean_diameter") : 1.0;
  p.pstar = -fc / (p.meanDiameter * p.sigma0);
  if (f.hasAttribute("/", "radius_ratio"))
    p.radiusRatio = f.readAttributeDouble("/", "radius_ratio");
  if (f.hasAttribute("/", "density")) p.density = f.readAttributeDouble("/", "density");
  s.seed = static_cast<std::uint64_t>(f.readAttributeInt("/", "seed"));
  s.prepared = f.hasAttribute("/", "prepared") && f.readAttributeInt("/", "prepared") != 0;
  if (!(p.sigma0 > 0) || !(kn > 0) || !(kt > 0) || !std::isfinite(fc) || fc > 0)
    throw RevBatchError(path + ": parameters must have sigma0, kn, kt > 0 and fc <= 0");
  validateRevState(s, path);
  return s;
}

} // namespace femxdem::batch
