// `femxdem dem ...`: pure-DEM laboratory tests on one REV (paper §3, Fig. 3, 4):
// `dem biaxial` runs a biaxial compression or extension, `dem mohr-coulomb` fits the
// Mohr-Coulomb criterion to a compression and an extension curve.
#include "apps/Commands.hpp"
#include "apps/DemOptions.hpp"
#include "apps/InputChecks.hpp"
#include "apps/KokkosSession.hpp"
#include "batch/BiaxialTest.hpp"
#include "batch/RevStateFile.hpp"
#include "io/OutputFiles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#ifndef FEMXDEM_SCRIPTS_DIR
#define FEMXDEM_SCRIPTS_DIR "scripts"
#endif

namespace femxdem::apps {
namespace {

using Exec = Kokkos::DefaultExecutionSpace;

// The first six columns are those of issue 3, in its order; the others follow.
constexpr const char* kCsvHeader =
    "eps1,q_over_sigma0,eps_v,coordination,cohesive_fraction,inertial_number,"
    "sigma_xx_over_sigma0,sigma_yy_over_sigma0,sigma_xy_over_sigma0,sigma1_over_sigma0,"
    "sigma2_over_sigma0,contacts,cohesive_contacts,tensile_contacts,steps";

struct BiaxialCliOptions {
  std::string rev, mode = "compression", csv, out, servo = "proportional", bondRule = "opening";
  double strain = 0.05, pointEvery = 1e-4, servoTransits = batch::BiaxialOptions{}.servoTransits;
  bool freeShear = false;
  DemOptions dem;
};

void runBiaxialCli(const BiaxialCliOptions& o) {
  checkFinite("--strain", o.strain);
  checkFinite("--point-every", o.pointEvery);
  batch::BiaxialOptions b;
  if (o.mode == "compression")
    b.mode = batch::BiaxialMode::Compression;
  else if (o.mode == "extension")
    b.mode = batch::BiaxialMode::Extension;
  else
    throw std::runtime_error("--mode must be compression or extension, not '" + o.mode + "'");
  b.strain = o.strain;
  b.pointEvery = o.pointEvery;
  b.freeShear = o.freeShear;
  if (o.servo != "proportional" && o.servo != "feed-forward")
    throw std::runtime_error("--servo must be proportional or feed-forward, not '" + o.servo + "'");
  b.servoFeedForward = o.servo == "feed-forward";
  b.servoTransits = o.servoTransits;
  batch::validateBiaxialOptions(b);
  io::checkOutputs({{"--rev", o.rev}}, {{"--csv", o.csv}, {"--out", o.out}});
  checkLoadingRate(o.dem.controls);
  KokkosSession kokkos(o.dem.threads);
  const auto state = batch::readRevState(o.rev);
  if (!state.prepared)
    throw std::runtime_error(o.rev + " is not a prepared REV (attribute prepared = 0); make one "
                                     "with `femxdem rev prepare`");
  // The curve goes to "<csv>.part" and replaces --csv when the test ends: a kill leaves
  // the earlier file and the points so far in the .part.
  io::TextOutput csvFile(o.csv);
  std::ostream& csv = csvFile.stream();
  csv << kCsvHeader << "\n";
  std::printf("femxdem dem biaxial: %s of %s (%d discs) to |eps1| = %g, sigma_xx held at "
              "sigma0 = %g, shear %s, inertial number %.1e, damping %.2f, backend %s\n",
              o.mode.c_str(), o.rev.c_str(), state.numParticles(), o.strain, state.params.sigma0,
              o.freeShear ? "free (sigma_xy = 0)" : "fixed (F_xy = F_yx = 0)",
              o.dem.controls.inertialNumber, o.dem.controls.localDamping, Exec::name());
  const bool tty = isatty(fileno(stderr));
  const int every = std::max(1, static_cast<int>(std::lround(0.1 * o.strain / o.pointEvery)));
  int count = 0;
  auto onPoint = [&](const batch::BiaxialPoint& p) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "%.8g,%.8g,%.8g,%.6g,%.6g,%.4g,%.8g,%.8g,%.8g,%.8g,%.8g,%d,%d,%d,%lld\n", p.eps1,
                  p.q, p.epsV, p.coordination, p.cohesiveFraction, p.inertialNumber, p.stress[0],
                  p.stress[3], 0.5 * (p.stress[1] + p.stress[2]), p.sigma1, p.sigma2, p.contacts,
                  p.cohesiveContacts, p.tensileContacts, static_cast<long long>(p.steps));
    csv << line;
    if (tty || count % every == 0)
      std::fprintf(stderr,
                   "%s  eps1 %+.4f  q/sigma0 %.4f  eps_v %+.5f  z %.3f  cohesive %.3f  "
                   "sigma_xx/sigma0 %.4f  I %.1e%s",
                   tty ? "\r" : "", p.eps1, p.q, p.epsV, p.coordination, p.cohesiveFraction,
                   p.stress[0], p.inertialNumber, tty ? "" : "\n");
    ++count;
  };
  auto controls = o.dem.controls;
  controls.bondBreaksOnSliding = o.bondRule == "opening-or-sliding";
  const auto res = batch::runBiaxial<Exec>(state, b, controls, onPoint);
  if (tty) std::fprintf(stderr, "\n");
  csvFile.commit();
  auto final = res.final;
  batch::writeRevState(o.out, final);
  std::printf("  %d points, %lld DEM steps, %.1f s (%.3g s per million particle-steps)\n",
              res.points, static_cast<long long>(res.steps), res.seconds,
              res.particleSteps > 0 ? 1e6 * res.seconds / res.particleSteps : 0.0);
  std::printf("  peak q/sigma0 %.4f at eps1 = %.4f\n", res.peakQ, res.peakEps1);
  std::printf("  lateral stress control: max |sigma_xx - sigma0| / sigma0 = %.2e\n",
              res.maxLateralError);
  if (res.tension)
    std::printf("  TENSION: the minor principal stress went below zero from eps1 = %.4f "
                "(min sigma2/sigma0 = %.4f, up to %d contacts with f_n < 0)\n",
                res.tensionEps1, res.minSigma2, res.maxTensileContacts);
  else
    std::printf("  no tension: min sigma2/sigma0 = %.4f (up to %d contacts with f_n < 0)\n",
                res.minSigma2, res.maxTensileContacts);
  std::printf("wrote %s and %s\n", o.csv.c_str(), o.out.c_str());
  if (res.end != batch::BiaxialEnd::Completed) {
    std::ostringstream m;
    m << res.message << ". The test is incomplete: " << o.csv << " holds the " << res.points
      << " points up to there and " << o.out << " the last state";
    throw std::runtime_error(m.str());
  }
}

// A curve written by `dem biaxial`: columns by header name.
struct Curve {
  std::vector<double> eps1, s1, s2;
};

Curve readCurve(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open curve file '" + path + "'");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + " is empty");
  std::map<std::string, int> col;
  const auto names = splitFields(line, ',');
  for (std::size_t k = 0; k < names.size(); ++k)
    if (!col.emplace(trimmed(names[k]), static_cast<int>(k)).second)
      throw std::runtime_error(path + ": column '" + trimmed(names[k]) + "' appears twice");
  for (const char* need : {"eps1", "sigma1_over_sigma0", "sigma2_over_sigma0"})
    if (!col.count(need))
      throw std::runtime_error(path + ": no column '" + need +
                               "'; expected a curve written by `femxdem dem biaxial`");
  Curve c;
  int lineNo = 1;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty()) continue;
    std::vector<double> v;
    const auto fields = splitFields(line, ',');
    if (fields.size() != names.size())
      throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": " +
                               std::to_string(fields.size()) + " fields, the header has " +
                               std::to_string(names.size()));
    for (std::size_t k = 0; k < fields.size(); ++k)
      v.push_back(numberAt(fields[k], path, lineNo, "field " + std::to_string(k + 1)));
    c.eps1.push_back(v[col["eps1"]]);
    c.s1.push_back(v[col["sigma1_over_sigma0"]]);
    c.s2.push_back(v[col["sigma2_over_sigma0"]]);
  }
  if (c.eps1.size() < 2) throw std::runtime_error(path + ": fewer than two curve points");
  return c;
}

struct Circle {
  double s1 = 0, s3 = 0, eps1 = 0;
};

Circle peakCircle(const Curve& c) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < c.eps1.size(); ++i)
    if (c.s1[i] - c.s2[i] > c.s1[k] - c.s2[k]) k = i;
  return {c.s1[k], c.s2[k], c.eps1[k]};
}

// Mean principal stresses over the plateau |eps1| > largeStrain.
Circle plateauCircle(const Curve& c, double largeStrain, const std::string& path) {
  Circle out;
  int n = 0;
  for (std::size_t i = 0; i < c.eps1.size(); ++i)
    if (std::abs(c.eps1[i]) > largeStrain) out.s1 += c.s1[i], out.s3 += c.s2[i], ++n;
  if (n < 1) {
    std::ostringstream m;
    m << path << " does not reach |eps1| > " << largeStrain
      << " (the large-strain state of the paper's Fig. 4b); run the test further (--strain)";
    throw std::runtime_error(m.str());
  }
  out.s1 /= n, out.s3 /= n, out.eps1 = largeStrain;
  return out;
}

struct MohrCliOptions {
  std::vector<std::string> compression, extension;
  std::string circles, png;
  double largeStrain = 0.04;
};

// The four circles of one compression / extension pair and the two lines (paper Fig. 4).
struct MohrPair {
  Circle cp, ep, cl, el;
  batch::MohrCoulomb peak, large;
};

MohrPair mohrPair(const std::string& compression, const std::string& extension,
                  double largeStrain) {
  const Curve c = readCurve(compression), e = readCurve(extension);
  MohrPair m;
  m.cp = peakCircle(c), m.ep = peakCircle(e);
  m.cl = plateauCircle(c, largeStrain, compression);
  m.el = plateauCircle(e, largeStrain, extension);
  // dem biaxial writes eps1 = 1 - F_yy: positive in compression, negative in extension.
  auto sign = [](const Curve& k) {
    double s = 0;
    for (double x : k.eps1)
      s += x;
    return s;
  };
  if (!(sign(c) > 0))
    throw std::runtime_error("--compression " + compression +
                             " has eps1 <= 0: it is not a compression curve (dem biaxial --mode "
                             "compression); were the two curves swapped?");
  if (!(sign(e) < 0))
    throw std::runtime_error("--extension " + extension +
                             " has eps1 >= 0: it is not an extension curve (dem biaxial --mode "
                             "extension); were the two curves swapped?");
  m.peak = batch::mohrCoulombFit(m.cp.s1, m.cp.s3, m.ep.s1, m.ep.s3);
  m.large = batch::mohrCoulombFit(m.cl.s1, m.cl.s3, m.el.s1, m.el.s3);
  return m;
}

void printLine(const char* what, const batch::MohrCoulomb& m) {
  if (m.valid)
    std::printf("  %s phi = %.2f deg  C/sigma0 = %.4f\n", what, m.phiDegrees, m.cohesion);
  else
    std::printf("  %s no common tangent (circles nested or concentric)\n", what);
}

void printPair(const MohrPair& m, double largeStrain) {
  std::printf(
      "  circle I   (compression peak, eps1 %+.4f): sigma1/sigma0 %.4f sigma3/sigma0 %.4f\n",
      m.cp.eps1, m.cp.s1, m.cp.s3);
  std::printf(
      "  circle II  (extension peak,   eps1 %+.4f): sigma1/sigma0 %.4f sigma3/sigma0 %.4f\n",
      m.ep.eps1, m.ep.s1, m.ep.s3);
  std::printf("  circle III (compression, mean over |eps1| > %g): sigma1/sigma0 %.4f sigma3/sigma0 "
              "%.4f\n",
              largeStrain, m.cl.s1, m.cl.s3);
  std::printf("  circle IV  (extension,   mean over |eps1| > %g): sigma1/sigma0 %.4f sigma3/sigma0 "
              "%.4f\n",
              largeStrain, m.el.s1, m.el.s3);
  printLine("peak        (I, II):  ", m.peak);
  printLine("large strain (III, IV):", m.large);
}

// Mean and sample standard deviation of one parameter over the pairs.
std::pair<double, double> spread(const std::vector<MohrPair>& pairs,
                                 double (*get)(const MohrPair&)) {
  double sum = 0, sq = 0;
  for (const auto& m : pairs)
    sum += get(m);
  const double mean = sum / pairs.size();
  for (const auto& m : pairs)
    sq += (get(m) - mean) * (get(m) - mean);
  return {mean, pairs.size() > 1 ? std::sqrt(sq / (pairs.size() - 1)) : 0.0};
}

void runMohr(const MohrCliOptions& o) {
  if (o.compression.size() != o.extension.size())
    throw std::runtime_error(
        "--compression names " + std::to_string(o.compression.size()) +
        " curve(s) and --extension " + std::to_string(o.extension.size()) +
        ": give one extension curve per compression curve, in the same order (one pair a seed)");
  const std::string circlesPath =
      o.circles.empty() && !o.png.empty() ? o.png + ".circles.csv" : o.circles;
  std::vector<io::NamedPath> inputs;
  for (const auto& f : o.compression)
    inputs.push_back({"--compression", f});
  for (const auto& f : o.extension)
    inputs.push_back({"--extension", f});
  io::checkOutputs(inputs, {{o.circles.empty() ? "--png" : "--circles", circlesPath, true},
                            {"--png", o.png, true}});
  std::vector<MohrPair> pairs;
  for (std::size_t k = 0; k < o.compression.size(); ++k)
    pairs.push_back(mohrPair(o.compression[k], o.extension[k], o.largeStrain));
  // The circles averaged over the pairs, and their lines (the mean material of Fig. 4).
  MohrPair mean;
  for (const auto& m : pairs) {
    for (auto [to, from] :
         {std::pair{&mean.cp, &m.cp}, {&mean.ep, &m.ep}, {&mean.cl, &m.cl}, {&mean.el, &m.el}}) {
      to->s1 += from->s1 / pairs.size(), to->s3 += from->s3 / pairs.size();
      to->eps1 += from->eps1 / pairs.size();
    }
  }
  mean.peak = batch::mohrCoulombFit(mean.cp.s1, mean.cp.s3, mean.ep.s1, mean.ep.s3);
  mean.large = batch::mohrCoulombFit(mean.cl.s1, mean.cl.s3, mean.el.s1, mean.el.s3);
  bool valid = true;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    std::printf("femxdem dem mohr-coulomb: compression %s, extension %s\n",
                o.compression[k].c_str(), o.extension[k].c_str());
    printPair(pairs[k], o.largeStrain);
    valid = valid && pairs[k].peak.valid && pairs[k].large.valid;
  }
  if (!valid) throw std::runtime_error("no Mohr-Coulomb line touches both circles");
  if (pairs.size() > 1) {
    std::printf("over the %zu pairs (mean +- sample standard deviation):\n", pairs.size());
    const auto pp = spread(pairs, [](const MohrPair& m) { return m.peak.phiDegrees; });
    const auto pc = spread(pairs, [](const MohrPair& m) { return m.peak.cohesion; });
    const auto lp = spread(pairs, [](const MohrPair& m) { return m.large.phiDegrees; });
    const auto lc = spread(pairs, [](const MohrPair& m) { return m.large.cohesion; });
    std::printf("  peak         phi = %.2f +- %.2f deg  C/sigma0 = %.4f +- %.4f\n", pp.first,
                pp.second, pc.first, pc.second);
    std::printf("  large strain phi = %.2f +- %.2f deg  C/sigma0 = %.4f +- %.4f\n", lp.first,
                lp.second, lc.first, lc.second);
    std::printf("the circles averaged over the pairs:\n");
    printPair(mean, o.largeStrain);
    if (!mean.peak.valid || !mean.large.valid)
      throw std::runtime_error("no Mohr-Coulomb line touches both mean circles");
  }
  if (!o.circles.empty() || !o.png.empty()) {
    // One pair: its circles; several: the mean circles and their lines.
    const MohrPair& m = pairs.size() > 1 ? mean : pairs.front();
    const std::string& path = circlesPath;
    io::TextOutput file(path);
    std::ostream& out = file.stream();
    out << "circle,state,sigma1_over_sigma0,sigma3_over_sigma0,phi_deg,c_over_sigma0\n";
    out << "I,peak," << m.cp.s1 << "," << m.cp.s3 << "," << m.peak.phiDegrees << ","
        << m.peak.cohesion << "\n";
    out << "II,peak," << m.ep.s1 << "," << m.ep.s3 << "," << m.peak.phiDegrees << ","
        << m.peak.cohesion << "\n";
    out << "III,large," << m.cl.s1 << "," << m.cl.s3 << "," << m.large.phiDegrees << ","
        << m.large.cohesion << "\n";
    out << "IV,large," << m.el.s1 << "," << m.el.s3 << "," << m.large.phiDegrees << ","
        << m.large.cohesion << "\n";
    file.commit();
    std::printf("wrote %s\n", path.c_str());
    if (!o.png.empty()) {
      // The figure is drawn by the project's matplotlib script (docs/biaxial.md).
      const char* py = std::getenv("FEMXDEM_PYTHON");
      const std::string cmd = std::string(py ? py : "/usr/bin/python3") + " '" +
                              FEMXDEM_SCRIPTS_DIR + "/plot_mohr.py' '" + path + "' '" + o.png + "'";
      if (std::system(cmd.c_str()) != 0)
        throw std::runtime_error("drawing " + o.png + " failed: `" + cmd +
                                 "` (needs python3 with matplotlib; set FEMXDEM_PYTHON)");
      std::printf("wrote %s\n", o.png.c_str());
    }
  }
}

} // namespace

void addDemCommands(CLI::App& root) {
  auto* dem = root.add_subcommand("dem", "pure-DEM laboratory tests on one REV");
  dem->require_subcommand(1);

  auto bo = std::make_shared<BiaxialCliOptions>();
  auto* b = dem->add_subcommand("biaxial",
                                "biaxial compression/extension at constant lateral stress sigma0 "
                                "(paper Fig. 3a)");
  b->add_option("--rev", bo->rev, "prepared REV file (rev prepare)")->required();
  b->add_option("--mode", bo->mode, "compression or extension")->capture_default_str();
  b->add_option("--strain", bo->strain, "final |eps1| (nominal, 1 - F_yy)")->capture_default_str();
  b->add_option("--point-every", bo->pointEvery, "|eps1| between curve points")
      ->capture_default_str();
  b->add_flag("--free-shear", bo->freeShear,
              "hold sigma_xy = 0 through F_xy instead of a rectangular cell");
  b->add_option("--servo", bo->servo,
                "the lateral stress servo: proportional (sigma_xx lags sigma0 by the lateral "
                "strain rate over the gain) or feed-forward (each increment starts from the "
                "lateral strain rate of the one before; docs/validation.md compares them)")
      ->capture_default_str();
  b->add_option("--bond-rule", bo->bondRule,
                "where a contact loses its bond: opening (the paper's rule, the default) or "
                "opening-or-sliding (also where it slides; a study of the rule, "
                "docs/validation.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"opening", "opening-or-sliding"}));
  b->add_option("--servo-transits", bo->servoTransits,
                "the lateral servo's time constant in shear-wave transits of the cell: its "
                "strain rate is (sigma_xx - sigma0) over (k_n / 2) times this time")
      ->capture_default_str()
      ->check(finiteIn(0.01, 100));
  b->add_option("--csv", bo->csv, "curve to write")->required();
  b->add_option("--out", bo->out, "final REV state to write (HDF5)")->required();
  addDemOptions(b, bo->dem);
  b->callback(guarded([bo]() { runBiaxialCli(*bo); }));

  auto mo = std::make_shared<MohrCliOptions>();
  auto* m = dem->add_subcommand("mohr-coulomb",
                                "phi and C/sigma0 at peak and at large strain from a compression "
                                "and an extension curve (paper Fig. 4)");
  m->add_option("--compression", mo->compression,
                "curve(s) of dem biaxial --mode compression; several (one a seed): each pair's "
                "sets, their mean and spread, and the lines of the mean circles")
      ->required();
  m->add_option("--extension", mo->extension,
                "curve(s) of dem biaxial --mode extension, as many as --compression, same order")
      ->required();
  m->add_option("--large-strain", mo->largeStrain, "plateau: points with |eps1| above this")
      ->check(finiteIn(0, 0.9, true, true))
      ->capture_default_str();
  m->add_option("--circles", mo->circles, "CSV of the four Mohr circles and the fits");
  m->add_option("--png", mo->png, "Mohr-circle figure (drawn by scripts/plot_mohr.py)");
  m->callback(guarded([mo]() { runMohr(*mo); }));
}

} // namespace femxdem::apps
