// Accuracy and cost of the REV tangents along a biaxial path (docs/tangents.md, issue 5).
//
//   tangent_study REV.h5 OUTDIR [dstrain=1e-3] [strainMax=0.04] [sweepSteps=0,10,30]
//                 [epsRef=1e-6] [epsTest=0: the default rule]
//
// Path: sigma_xx held at its initial value by the servo (stressMask bit 0), h_yy = -dstrain
// per step, xy and yx strain-controlled at 0 (no shear of the cell). At every step n, from
// the state S_n at the start of the step, with the increment h_n the path actually took
// (h_xx from the servo) imposed fully strain-controlled, as the FEM would impose it:
//   reference  central differences, eps = epsRef                       (9 REVs)
//   forward    eq. (5), eps = epsTest, and central with epsTest         (9 REVs)
//   frozen     at S_n (first Newton iteration) and at S_n + h_n (the trial state)
//   initial    frozen tangent of S_0, kept
// Writes OUTDIR/path.csv, OUTDIR/eps.csv (eps sweep at the sweep steps) and
// OUTDIR/tangents.csv (every matrix).
#include "batch/RevStateFile.hpp"
#include "batch/RevTangent.hpp"

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using namespace femxdem::batch;
using Exec = Kokkos::DefaultExecutionSpace;
using Batch = RevBatch<Exec>;

namespace {

std::vector<int> parseList(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  std::string tok;
  while (std::getline(in, tok, ','))
    out.push_back(std::stoi(tok));
  return out;
}

// d sigma_yy / d eps_yy with sigma_xx held and no shear (tension positive): the slope of the
// biaxial curve that a tangent predicts; negative in softening.
double biaxialModulus(const Tangent& T) {
  return -(T[15] - T[12] * T[3] / T[0]);
}

Batch::Config configFor(const RevState& s, int revs) {
  Batch::Config c;
  c.numRevs = revs;
  c.maxParticles = s.numParticles();
  c.params = s.params;
  return c;
}

std::vector<std::int64_t> stepsPerRev(const Batch& b) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.views().stepsTaken);
  return std::vector<std::int64_t>(h.data(), h.data() + b.size());
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: tangent_study REV.h5 OUTDIR [dstrain] [strainMax] [sweepSteps] "
                         "[epsRef] [epsTest]\n");
    return 2;
  }
  Kokkos::ScopeGuard kokkos(argc, argv);
  const std::string revFile = argv[1], dir = argv[2];
  const double dstrain = argc > 3 ? std::atof(argv[3]) : 1e-3;
  const double strainMax = argc > 4 ? std::atof(argv[4]) : 0.04;
  const auto sweep = parseList(argc > 5 ? argv[5] : "0,10,30");
  const double epsRef = argc > 6 ? std::atof(argv[6]) : 1e-6;
  const double epsTest = argc > 7 ? std::atof(argv[7]) : 0.0;
  const std::vector<double> sweepEps{1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3};

  const RevState s0 = readRevState(revFile);
  const double sigma0 = s0.params.sigma0;
  Batch path(configFor(s0, 1));
  path.load(0, s0);
  path.imposeIncrement({{0, 0, 0, 0}});
  path.advance(20000000); // relax the loaded state once (the checks of equilibrium)
  path.commit();
  const Tangent initial = frozenTangent(path, {0}).tangent[0];
  const double sxx0 = path.stresses()[0][0];

  FILE* pc = std::fopen((dir + "/path.csv").c_str(), "w");
  FILE* ec = std::fopen((dir + "/eps.csv").c_str(), "w");
  FILE* tc = std::fopen((dir + "/tangents.csv").c_str(), "w");
  if (!pc || !ec || !tc) {
    std::fprintf(stderr, "tangent_study: cannot write into %s\n", dir.c_str());
    return 1;
  }
  std::fprintf(pc, "step,eps_yy,q,sxx,syy,h_xx,h_yy,err_fwd,err_ctr,err_frozen_start,"
                   "err_frozen_end,err_initial,lam_ref,lam_fwd,lam_frozen_end,lam_initial,"
                   "E_path,E_ref,E_fwd,E_frozen_end,E_initial,steps_path,steps_fwd,steps_ctr,"
                   "cg_iterations,eps_test,eps_ref,contacts,frozen_springs\n");
  std::fprintf(ec, "step,eps,err_fwd,err_ctr\n");
  std::fprintf(tc, "step,method");
  for (int c = 0; c < 16; ++c)
    std::fprintf(tc, ",T%d%d", c / 4, c % 4);
  std::fprintf(tc, "\n");
  auto writeT = [&](int n, const char* m, const Tangent& T) {
    std::fprintf(tc, "%d,%s", n, m);
    for (double x : T)
      std::fprintf(tc, ",%.10g", x / sigma0);
    std::fprintf(tc, "\n");
  };

  const auto t0 = std::chrono::steady_clock::now();
  const int steps = static_cast<int>(std::lround(strainMax / dstrain));
  for (int n = 0; n < steps; ++n) {
    const RevState sn = path.extract(0);
    const auto Fn = path.deformationGradients()[0];
    const auto frozenStart = frozenTangent(path, {0});
    // The path step: sigma_xx servo, yy strained.
    RevLoading l;
    l.dF = {0, 0, 0, -dstrain};
    l.stressMask = 1u;
    l.stressTarget = {sxx0, 0, 0, 0};
    path.impose({l});
    const auto repPath = path.advance(20000000);
    path.commit();
    const auto F1 = path.deformationGradients()[0];
    const auto st = path.stresses()[0];
    const std::array<double, 4> h{F1[0] - Fn[0], F1[1] - Fn[1], F1[2] - Fn[2], F1[3] - Fn[3]};

    TangentLayout central;
    central.differences = Differences::Central;
    Batch ref(configFor(sn, central.numRevs()));
    ref.load(0, sn);
    NumericalTangentOptions o;
    o.differences = Differences::Central;
    o.epsilon = epsRef;
    const auto tref = numericalTangent(ref, central, {h}, o);
    const auto frozenEnd = frozenTangent(ref, {0});

    Batch test(configFor(sn, central.numRevs()));
    test.load(0, sn);
    o.epsilon = epsTest; // 0: the default rule
    const auto tctr = numericalTangent(test, central, {h}, o);
    const double e = tctr.epsilon[0];
    const auto sts = test.stresses();
    Tangent fwd;
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 4; ++a)
        fwd[4 * a + b] = (sts[central.perturbed(0, b, +1)][a] - sts[0][a]) / e;
    const auto taken = stepsPerRev(test);
    std::int64_t stepsFwd = 0, stepsCtr = 0;
    for (int b = 0; b < 4; ++b)
      stepsFwd += taken[central.perturbed(0, b, +1)],
          stepsCtr += taken[central.perturbed(0, b, +1)] + taken[central.perturbed(0, b, -1)];

    const Tangent& R = tref.tangent[0];
    // The path's own slope, tension positive: d sigma_yy / d eps_yy at sigma_xx held.
    const double Epath = -(st[3] - sn.stress[3]) / h[3];
    const auto sum = path.summary(0);
    std::fprintf(pc,
                 "%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,"
                 "%.5g,%.5g,%.5g,%.5g,%.5g,%lld,%lld,%lld,%d,%.3g,%.3g,%d,%d\n",
                 n + 1, 1 - F1[3], (st[3] - st[0]) / sigma0, st[0] / sigma0, st[3] / sigma0, h[0],
                 h[3], relativeDifference(fwd, R), relativeDifference(tctr.tangent[0], R),
                 relativeDifference(frozenStart.tangent[0], R),
                 relativeDifference(frozenEnd.tangent[0], R), relativeDifference(initial, R),
                 minEigenSymmetricStrain(R) / sigma0, minEigenSymmetricStrain(fwd) / sigma0,
                 minEigenSymmetricStrain(frozenEnd.tangent[0]) / sigma0,
                 minEigenSymmetricStrain(initial) / sigma0, Epath / sigma0,
                 biaxialModulus(R) / sigma0, biaxialModulus(fwd) / sigma0,
                 biaxialModulus(frozenEnd.tangent[0]) / sigma0, biaxialModulus(initial) / sigma0,
                 static_cast<long long>(repPath.revSteps), static_cast<long long>(stepsFwd),
                 static_cast<long long>(stepsCtr), frozenEnd.iterations[0], e, epsRef, sum.contacts,
                 frozenEnd.contacts[0]);
    std::fflush(pc);
    writeT(n + 1, "reference", R), writeT(n + 1, "forward", fwd);
    writeT(n + 1, "central", tctr.tangent[0]),
        writeT(n + 1, "frozen_start", frozenStart.tangent[0]);
    writeT(n + 1, "frozen_end", frozenEnd.tangent[0]), writeT(n + 1, "initial", initial);
    std::fflush(tc);

    if (std::find(sweep.begin(), sweep.end(), n) != sweep.end()) {
      TangentLayout sw;
      sw.points = static_cast<int>(sweepEps.size());
      sw.differences = Differences::Central;
      Batch w(configFor(sn, sw.numRevs()));
      for (int g = 0; g < sw.points; ++g)
        w.load(sw.base(g), sn);
      NumericalTangentOptions so;
      so.differences = Differences::Central;
      so.epsilonPerPoint = sweepEps;
      const auto res =
          numericalTangent(w, sw, std::vector<std::array<double, 4>>(sw.points, h), so);
      const auto ws = w.stresses();
      for (int g = 0; g < sw.points; ++g) {
        Tangent f;
        for (int b = 0; b < 4; ++b)
          for (int a = 0; a < 4; ++a)
            f[4 * a + b] = (ws[sw.perturbed(g, b, +1)][a] - ws[sw.base(g)][a]) / sweepEps[g];
        std::fprintf(ec, "%d,%.3g,%.5g,%.5g\n", n + 1, sweepEps[g], relativeDifference(f, R),
                     relativeDifference(res.tangent[g], R));
      }
      std::fflush(ec);
    }
    std::printf("step %d/%d eps_yy %.4f q/sigma0 %.4f err fwd %.3g frozen %.3g initial %.3g "
                "(%.0f s)\n",
                n + 1, steps, 1 - F1[3], (st[3] - st[0]) / sigma0, relativeDifference(fwd, R),
                relativeDifference(frozenEnd.tangent[0], R), relativeDifference(initial, R),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::fflush(stdout);
  }
  std::fclose(pc), std::fclose(ec), std::fclose(tc);
  return 0;
}
