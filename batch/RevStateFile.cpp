#include "batch/RevStateFile.hpp"

#include "batch/RevBatch.hpp"
#include "io/Hdf5File.hpp"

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

RevState readRevState(const std::string& path) {
  auto f = io::Hdf5File::openRead(path);
  RevState s;
  auto mat = [&](const char* name) {
    std::vector<std::uint64_t> d;
    auto v = f.readDoubles(name, &d);
    if (v.size() != 4) throw RevBatchError(path + ": " + name + " must be a 2x2 matrix");
    return std::array<double, 4>{v[0], v[1], v[2], v[3]};
  };
  if (!f.exists("/cell/H") || !f.exists("/particles/r"))
    throw RevBatchError(path + " is not a femxdem REV file (no /cell/H or /particles/r)");
  s.H = mat("/cell/H");
  s.H0 = f.exists("/cell/H0") ? mat("/cell/H0") : s.H;
  s.F = f.exists("/cell/F") ? mat("/cell/F") : std::array<double, 4>{1, 0, 0, 1};
  s.x = f.readDoubles("/particles/x");
  s.y = f.readDoubles("/particles/y");
  s.r = f.readDoubles("/particles/r");
  if (s.x.size() != s.r.size() || s.y.size() != s.r.size())
    throw RevBatchError(path + ": /particles/x, y and r differ in length");
  if (f.exists("/particles/vx")) {
    s.vx = f.readDoubles("/particles/vx");
    s.vy = f.readDoubles("/particles/vy");
    s.omega = f.readDoubles("/particles/omega");
  }
  s.ci = f.readInts("/contacts/i");
  s.cj = f.readInts("/contacts/j");
  s.fn = f.readDoubles("/contacts/fn");
  s.ft = f.readDoubles("/contacts/ft");
  s.cohesive = f.readBytes("/contacts/cohesive");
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
  return s;
}

} // namespace femxdem::batch
