// The macro linear solve against the mesh size (issue 8): the biaxial test of the paper's
// Fig. 6 on structured Q8 meshes with a cheap analytic material (neo-Hookean, E = 1000,
// nu = 0.3), so that the timings are those of the FEM alone: per Newton iteration that
// solved a system, the assembly (F at the Gauss points, element loop, pressures; without
// the material call), the numeric factorisation and the substitution, for each linear
// solver. One isotropic step and `steps` axial steps to eps1 = 1 % (3-4 iterations each).
//
//   solver_scaling NXxNY[,NXxNY...] [solvers=eigen-lu,umfpack] [steps=2]
//
// Prints one CSV row per mesh and solver with the medians over all solved iterations.
#include "fem/AnalyticMaterials.hpp"
#include "fem/Biaxial.hpp"
#include "fem/Mesh.hpp"
#include "fem/Solver.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

using namespace femxdem;

namespace {
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    out.push_back(item);
  return out;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
} // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: solver_scaling NXxNY[,NXxNY...] [solvers] [steps]\n");
    return 2;
  }
  const auto meshes = split(argv[1]);
  const auto solvers = split(argc > 2 ? argv[2] : "eigen-lu,umfpack");
  const int steps = argc > 3 ? std::stoi(argv[3]) : 2;
  std::printf("mesh,elements,gauss_points,equations,nonzeros,solver,iterations,"
              "assembly_s,factorize_s,solve_s,linear_s,q_over_sigma0\n");
  for (const auto& m : meshes) {
    int nx = 0, ny = 0;
    if (std::sscanf(m.c_str(), "%dx%d", &nx, &ny) != 2 || nx < 1 || ny < 1) {
      std::fprintf(stderr, "solver_scaling: mesh '%s' must be NXxNY\n", m.c_str());
      return 2;
    }
    const auto mesh = fem::structuredRectangle(nx, ny, 1.0, 2.0);
    for (const auto& name : solvers) {
      auto material =
          fem::makeAnalyticMaterial("neo-hookean", mesh.numGaussPoints(), {1000.0, 0.3});
      fem::BiaxialOptions o;
      o.sigma0 = 1.0;
      o.strain = 0.01;
      o.steps = steps;
      o.isotropicSteps = 1;
      o.solver.linearSolver = fem::parseLinearSolver(name);
      std::vector<fem::IterationTiming> t;
      const auto points = fem::runBiaxial(mesh, *material, o,
                                          [&](const fem::Solver& s, const fem::StepReport*,
                                              const fem::BiaxialPoint&) { t = s.timings(); });
      std::vector<double> as, fa, so, li;
      for (const auto& x : t) {
        as.push_back(x.assembly), fa.push_back(x.factorize), so.push_back(x.solve);
        li.push_back(x.factorize + x.solve);
      }
      std::printf("%s,%d,%d,%d,%lld,%s,%zu,%.4g,%.4g,%.4g,%.4g,%.9f\n", m.c_str(),
                  mesh.numElements(), mesh.numGaussPoints(), t.empty() ? 0 : t.back().equations,
                  static_cast<long long>(t.empty() ? 0 : t.back().nonZeros), name.c_str(), t.size(),
                  median(as), median(fa), median(so), median(li), points.back().qOverSigma0);
      std::fflush(stdout);
    }
  }
  return 0;
}
