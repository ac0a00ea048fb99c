#include "fem/Solver.hpp"

#include "fem/Kinematics.hpp"

#include <Eigen/QR>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#ifdef FEMXDEM_HAVE_UMFPACK
#include <Eigen/UmfPackSupport>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

namespace femxdem::fem {

bool umfpackAvailable() {
#ifdef FEMXDEM_HAVE_UMFPACK
  return true;
#else
  return false;
#endif
}

LinearSolver parseLinearSolver(const std::string& name) {
  if (name == "eigen-lu") return LinearSolver::EigenLU;
  if (name == "umfpack") {
    if (!umfpackAvailable())
      throw std::invalid_argument("--linear-solver umfpack: this femxdem is built without "
                                  "UMFPACK (configure with FEMXDEM_ENABLE_UMFPACK=ON and "
                                  "libsuitesparse-dev), use eigen-lu");
    return LinearSolver::Umfpack;
  }
  throw std::invalid_argument("--linear-solver '" + name + "': use eigen-lu or umfpack");
}

std::string linearSolverName(LinearSolver s) {
  return s == LinearSolver::Umfpack ? "umfpack" : "eigen-lu";
}

ResidualScale parseResidualScale(const std::string& name) {
  if (name == "reactions") return ResidualScale::Reactions;
  if (name == "nodal-forces") return ResidualScale::NodalForces;
  throw std::invalid_argument("--residual-scale '" + name + "': use reactions or nodal-forces");
}

std::string residualScaleName(ResidualScale s) {
  return s == ResidualScale::NodalForces ? "nodal-forces" : "reactions";
}

namespace {
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// A noise floor of the material: the step was cut and cut again, every cut attempt used
// all its iterations, and the residual of the second half of each attempt stayed at the
// same level (within a factor 3) however small the step became. A step too large shows the
// opposite: residuals that fall once the step is small enough. Returns that level (the
// smallest median), or 0 where the attempts do not look like it.
double residualFloor(const std::vector<StepReport::FailedAttempt>& failed, int maxIterations) {
  if (failed.size() < 3) return 0.0;
  double lo = 1e300, hi = 0.0;
  for (std::size_t k = failed.size() - 3; k < failed.size(); ++k) {
    const auto& r = failed[k].residuals;
    if (static_cast<int>(r.size()) <= maxIterations) return 0.0; // ended otherwise
    const double m =
        median(std::vector<double>(r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end()));
    lo = std::min(lo, m), hi = std::max(hi, m);
  }
  return hi <= 3.0 * lo ? lo : 0.0;
}
// SolverOptions::andersonDepth: the iterates x_k and their corrections f_k so far.
class AndersonMixer {
public:
  void clear() { x_.clear(), f_.clear(); }
  // The step to take from x with the plain correction f.
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& f, int depth) {
    x_.push_back(x), f_.push_back(f);
    while (static_cast<int>(x_.size()) > depth + 1)
      x_.erase(x_.begin()), f_.erase(f_.begin());
    const int m = static_cast<int>(x_.size()) - 1;
    if (m < 1) return f;
    Eigen::MatrixXd dX(x.size(), m), dF(x.size(), m);
    for (int j = 0; j < m; ++j)
      dX.col(j) = x_[j + 1] - x_[j], dF.col(j) = f_[j + 1] - f_[j];
    const Eigen::VectorXd gamma = dF.colPivHouseholderQr().solve(f);
    Eigen::VectorXd step = f - (dX + dF) * gamma;
    if (!step.allFinite() || step.norm() > 10.0 * f.norm()) {
      clear();
      x_.push_back(x), f_.push_back(f);
      return f;
    }
    return step;
  }

private:
  std::vector<Eigen::VectorXd> x_, f_;
};
} // namespace

struct Solver::Impl {
  using Matrix = Eigen::SparseMatrix<double>;
  std::vector<int> freeIndex; // dof -> free equation, -1 when prescribed
  int numFree = 0;
  std::vector<Eigen::Triplet<double>> triplets;
  Matrix K;
  LinearSolver kind = LinearSolver::EigenLU;
  Eigen::SparseLU<Matrix, Eigen::COLAMDOrdering<int>> lu;
#ifdef FEMXDEM_HAVE_UMFPACK
  Eigen::UmfPackLU<Matrix> umfpack;
#endif
  bool patternAnalysed = false;

  // Factorises K; "" on success, else why not.
  std::string factorize() {
#ifdef FEMXDEM_HAVE_UMFPACK
    if (kind == LinearSolver::Umfpack) {
      if (!patternAnalysed) umfpack.analyzePattern(K), patternAnalysed = true;
      umfpack.factorize(K);
      if (umfpack.info() != Eigen::Success)
        return "tangent stiffness is singular (UMFPACK status " +
               std::to_string(umfpack.umfpackFactorizeReturncode()) + ")";
      return "";
    }
#endif
    if (!patternAnalysed) lu.analyzePattern(K), patternAnalysed = true;
    lu.factorize(K);
    if (lu.info() != Eigen::Success)
      return "tangent stiffness is singular (" + lu.lastErrorMessage() + ")";
    return "";
  }
  Eigen::VectorXd solve(const Eigen::Map<Eigen::VectorXd>& b) {
#ifdef FEMXDEM_HAVE_UMFPACK
    if (kind == LinearSolver::Umfpack) return umfpack.solve(b);
#endif
    return lu.solve(b);
  }
};

Solver::Solver(const Mesh& mesh, BatchedMaterial& material, SolverOptions options)
    : mesh_(mesh), material_(material), opt_(options), impl_(std::make_shared<Impl>()) {
  validateMesh(mesh_);
  if (opt_.linearSolver == LinearSolver::Umfpack && !umfpackAvailable())
    throw SolverError("the UMFPACK linear solver is not built into this femxdem");
  impl_->kind = opt_.linearSolver;
  const int np = mesh_.numGaussPoints();
  if (material_.numPoints() != static_cast<std::size_t>(np))
    throw SolverError("material '" + material_.name() + "' has " +
                      std::to_string(material_.numPoints()) + " points but the mesh " +
                      mesh_.source + " has " + std::to_string(np) +
                      " Gauss points (4 per element); build it with mesh.numGaussPoints()");
  const auto names = material_.tangentNames();
  if (opt_.tangent < 0 || opt_.tangent >= static_cast<int>(names.size()))
    throw SolverError("tangent index " + std::to_string(opt_.tangent) + " out of range for '" +
                      material_.name() + "'");
  dNdX_.resize(static_cast<std::size_t>(np) * 16);
  wdet_.resize(static_cast<std::size_t>(np));
  nodalArea_.assign(static_cast<std::size_t>(mesh_.numNodes()), 0.0);
  for (int e = 0; e < mesh_.numElements(); ++e) {
    const int* c = &mesh_.conn[static_cast<std::size_t>(8 * e)];
    for (int g = 0; g < 4; ++g) {
      double N[8], dxi[8], deta[8];
      Q8::shape(Gauss2x2::xi(g), Gauss2x2::eta(g), N, dxi, deta);
      double J[4] = {0, 0, 0, 0}; // dX_i/dxi_j
      for (int a = 0; a < 8; ++a) {
        J[0] += dxi[a] * mesh_.x[2 * c[a]], J[1] += deta[a] * mesh_.x[2 * c[a]];
        J[2] += dxi[a] * mesh_.x[2 * c[a] + 1], J[3] += deta[a] * mesh_.x[2 * c[a] + 1];
      }
      const double det = J[0] * J[3] - J[1] * J[2];
      const std::size_t p = static_cast<std::size_t>(4 * e + g);
      wdet_[p] = det; // 2x2 Gauss weights are 1
      for (int a = 0; a < 8; ++a)
        nodalArea_[static_cast<std::size_t>(c[a])] += det * N[a];
      for (int a = 0; a < 8; ++a) { // dN/dX = J^-T dN/dxi
        dNdX_[(p * 8 + a) * 2 + 0] = (J[3] * dxi[a] - J[2] * deta[a]) / det;
        dNdX_[(p * 8 + a) * 2 + 1] = (-J[1] * dxi[a] + J[0] * deta[a]) / det;
      }
    }
  }
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (int n = 0; n < mesh_.numNodes(); ++n) {
    xmin = std::min(xmin, mesh_.x[2 * n]), xmax = std::max(xmax, mesh_.x[2 * n]);
    ymin = std::min(ymin, mesh_.x[2 * n + 1]), ymax = std::max(ymax, mesh_.x[2 * n + 1]);
  }
  length_ = std::hypot(xmax - xmin, ymax - ymin);
  u_.assign(static_cast<std::size_t>(numDofs()), 0.0);
  fint_.assign(u_.size(), 0.0);
  F_.assign(static_cast<std::size_t>(4 * np), 0.0);
  for (int p = 0; p < np; ++p)
    F_[4 * p] = F_[4 * p + 3] = 1.0;
  // Stress of the committed initial state (may be a prestress for a DEM material).
  material_.evaluate(F_, sigma_, nullptr, opt_.tangent);
  material_.restore();
}

std::vector<double> Solver::gaussPoints() const {
  return atGaussPoints(mesh_, mesh_.x);
}

SolverState Solver::state() const {
  SolverState s = progress_;
  s.u = u_, s.F = F_, s.sigma = sigma_, s.fint = fint_;
  s.totalSteps = totalSteps_;
  return s;
}

void Solver::setState(const SolverState& s) {
  const std::size_t nd = u_.size(), np4 = F_.size();
  if (s.u.size() != nd || s.fint.size() != nd || s.stageStart.size() != nd || s.F.size() != np4 ||
      s.sigma.size() != np4)
    throw SolverError(
        "the checkpoint's solver state of " + std::to_string(s.u.size() / 2) + " nodes and " +
        std::to_string(s.F.size() / 4) + " Gauss points does not fit the mesh " + mesh_.source +
        " (" + std::to_string(nd / 2) + " nodes, " + std::to_string(np4 / 4) + " Gauss points)");
  if (s.stage < 0 || s.step < 0 || s.totalSteps < 0 || !(s.loadFactor >= 0.0) ||
      !(s.loadFactor <= 1.0) || !(s.nextIncrement > 0.0) || !(s.nextIncrement <= 1.0) ||
      !(s.lastStepIncrement >= 0.0) || !(s.lastStepIncrement <= 1.0))
    throw SolverError("solver state: stage, step or load factor out of range");
  if (!s.lastStepDu.empty() && s.lastStepDu.size() != nd)
    throw SolverError("solver state: the last step's change of u has " +
                      std::to_string(s.lastStepDu.size()) + " values, u has " + std::to_string(nd) +
                      " (a damaged checkpoint)");
  u_ = s.u, F_ = s.F, sigma_ = s.sigma, fint_ = s.fint;
  totalSteps_ = s.totalSteps;
  stageCount_ = s.stage;
  progress_ = s;
  progress_.u.clear(), progress_.F.clear(), progress_.sigma.clear(), progress_.fint.clear();
  resumePending_ = true;
}

std::vector<int> Solver::groupDofs(const std::string& group, int component) const {
  std::vector<int> d;
  for (int n : groupNodes(mesh_, group))
    d.push_back(2 * n + component);
  return d;
}

void Solver::toLocal(std::vector<double>& v) const {
  for (const auto& r : rotated_) {
    double* x = &v[2 * static_cast<std::size_t>(r.node)];
    const double a = r.n[0] * x[0] + r.n[1] * x[1], b = -r.n[1] * x[0] + r.n[0] * x[1];
    x[0] = a, x[1] = b;
  }
}

void Solver::toGlobal(std::vector<double>& v) const {
  for (const auto& r : rotated_) {
    double* x = &v[2 * static_cast<std::size_t>(r.node)];
    const double a = x[0], b = x[1]; // u = a n + b t
    x[0] = a * r.n[0] - b * r.n[1], x[1] = a * r.n[1] + b * r.n[0];
  }
}

void Solver::rotateBlock(int nn, const int* nodes, double* K) const {
  const int m = 2 * nn;
  for (int a = 0; a < nn; ++a) {
    const int k = rotatedOf_[static_cast<std::size_t>(nodes[a])];
    if (k < 0) continue;
    const double nx = rotated_[static_cast<std::size_t>(k)].n[0];
    const double ny = rotated_[static_cast<std::size_t>(k)].n[1];
    // Rows 2a, 2a+1 <- Q^T rows; columns 2a, 2a+1 <- columns Q; Q = [n t].
    for (int j = 0; j < m; ++j) {
      double& r0 = K[(2 * a) * m + j];
      double& r1 = K[(2 * a + 1) * m + j];
      const double x = r0, y = r1;
      r0 = nx * x + ny * y, r1 = -ny * x + nx * y;
    }
    for (int i = 0; i < m; ++i) {
      double& c0 = K[i * m + 2 * a];
      double& c1 = K[i * m + 2 * a + 1];
      const double x = c0, y = c1;
      c0 = x * nx + y * ny, c1 = -x * ny + y * nx;
    }
  }
}

std::vector<double> Solver::boundaryForce() const {
  std::vector<double> f = fint_;
  for (std::size_t d = 0; d < fbody_.size() && d < f.size(); ++d)
    f[d] -= fbody_[d];
  return f;
}

void Solver::assemble(const Stage& stage, double lam, const std::vector<double>& dup,
                      std::vector<double>& R, std::vector<double>& rhs, bool withK,
                      bool materialTangent, double& fextNorm) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t np = static_cast<std::size_t>(4 * mesh_.numElements());
  // 1. Deformation gradients at all Gauss points: F = I + sum_a u_a (x) dN_a/dX.
  for (std::size_t p = 0; p < np; ++p) {
    const int* c = &mesh_.conn[8 * (p / 4)];
    double f[4] = {1, 0, 0, 1};
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 2; ++i)
        for (int J = 0; J < 2; ++J)
          f[2 * i + J] += u_[2 * c[a] + i] * dNdX_[(p * 8 + a) * 2 + J];
    std::copy(f, f + 4, &F_[4 * p]);
  }
  // 2. One batched material call.
  const auto tm = std::chrono::steady_clock::now();
  material_.evaluate(F_, sigma_, materialTangent ? &dsdF_ : nullptr, opt_.tangent);
  lastMaterialSeconds_ = since(tm);
  assembleSystem(stage, lam, dup, R, rhs, withK, fextNorm);
  lastAssemblySeconds_ = since(t0) - lastMaterialSeconds_;
}

void Solver::secantCorrect(std::vector<double>& Fp, std::vector<double>& sp,
                           const std::vector<double>& Fc) {
  // Good Broyden, one 4x4 per Gauss point: C += (dsigma - C dF) dF^T / |dF|^2 with dF, dsigma
  // the change since the point's last update (the committed state at the first). A point
  // keeps its tangent, and its last update state, where its iterate moved by less than
  // 1/20 of its own strain since the commit or of the largest move of any point: there the
  // difference would be mostly the stress noise over a small strain.
  const std::size_t np = F_.size() / 4;
  std::vector<double> n2(np, 0.0), t2(np, 0.0);
  double most = 0.0;
  for (std::size_t p = 0; p < np; ++p) {
    for (int c = 0; c < 4; ++c) {
      const double d = F_[4 * p + c] - Fp[4 * p + c], t = F_[4 * p + c] - Fc[4 * p + c];
      n2[p] += d * d, t2[p] += t * t;
    }
    most = std::max(most, n2[p]);
  }
  if (!(most > 0.0)) return;
  for (std::size_t p = 0; p < np; ++p) {
    if (!(n2[p] >= 2.5e-3 * most && n2[p] >= 2.5e-3 * t2[p])) continue;
    double dF[4], ds[4];
    for (int c = 0; c < 4; ++c)
      dF[c] = F_[4 * p + c] - Fp[4 * p + c], ds[c] = sigma_[4 * p + c] - sp[4 * p + c];
    double* C = &dsdF_[16 * p];
    for (int a = 0; a < 4; ++a) {
      double r = ds[a];
      for (int b = 0; b < 4; ++b)
        r -= C[4 * a + b] * dF[b];
      for (int b = 0; b < 4; ++b)
        C[4 * a + b] += r * dF[b] / n2[p];
    }
    for (int c = 0; c < 4; ++c)
      Fp[4 * p + c] = F_[4 * p + c], sp[4 * p + c] = sigma_[4 * p + c];
  }
}

void Solver::assembleSystem(const Stage& stage, double lam, const std::vector<double>& dup,
                            std::vector<double>& R, std::vector<double>& rhs, bool withK,
                            double& fextNorm) {
  Impl& im = *impl_;
  const int ne = mesh_.numElements();
  // 3. Element loop.
  std::fill(fint_.begin(), fint_.end(), 0.0);
  std::vector<double> nodalForce(fint_.size(), 0.0); // q_d of ResidualScale::NodalForces
  rhs.assign(static_cast<std::size_t>(im.numFree), 0.0);
  im.triplets.clear();
  for (int e = 0; e < ne; ++e) {
    const int* c = &mesh_.conn[static_cast<std::size_t>(8 * e)];
    double fe[16] = {};
    double Ke[16][16] = {};
    for (int g = 0; g < 4; ++g) {
      const std::size_t p = static_cast<std::size_t>(4 * e + g);
      double P[4], A[16];
      cauchyToFirstPiola(&F_[4 * p], &sigma_[4 * p], withK ? &dsdF_[16 * p] : nullptr, P,
                         withK ? A : nullptr);
      const double* B = &dNdX_[p * 16];
      const double w = wdet_[p];
      for (int a = 0; a < 8; ++a)
        for (int i = 0; i < 2; ++i)
          fe[2 * a + i] += w * (P[2 * i] * B[2 * a] + P[2 * i + 1] * B[2 * a + 1]);
      if (!withK) continue;
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b)
          for (int i = 0; i < 2; ++i)
            for (int m = 0; m < 2; ++m) {
              double k = 0.0;
              for (int J = 0; J < 2; ++J)
                for (int N = 0; N < 2; ++N)
                  k += B[2 * a + J] * A[4 * (2 * i + J) + 2 * m + N] * B[2 * b + N];
              Ke[2 * a + i][2 * b + m] += w * k;
            }
    }
    if (withK && !rotated_.empty()) rotateBlock(8, c, &Ke[0][0]);
    for (int r = 0; r < 16; ++r) {
      const int dr = 2 * c[r / 2] + r % 2;
      fint_[static_cast<std::size_t>(dr)] += fe[r];
      nodalForce[static_cast<std::size_t>(dr)] += std::abs(fe[r]);
      if (!withK) continue;
      const int fr = im.freeIndex[static_cast<std::size_t>(dr)];
      if (fr < 0) continue;
      for (int q = 0; q < 16; ++q) {
        const int dq = 2 * c[q / 2] + q % 2;
        const int fq = im.freeIndex[static_cast<std::size_t>(dq)];
        if (fq >= 0)
          im.triplets.emplace_back(fr, fq, Ke[r][q]);
        else
          rhs[static_cast<std::size_t>(fr)] -= Ke[r][q] * dup[static_cast<std::size_t>(dq)];
      }
    }
  }
  // 4. Follower pressures: traction -p n da on the current edge; with the edge traversed
  // counter-clockwise, n da = (t_y, -t_x) ds, t = dx/ds. Load stiffness d f_ext / du:
  // d f_ax/d u_by = -p int N_a N_b' ds, d f_ay/d u_bx = +p int N_a N_b' ds.
  std::vector<double> fext(u_.size(), 0.0);
  static const double s3[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  static const double w3[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  for (const auto& load : stage.pressures) {
    const double p = load.start + lam * (load.end - load.start);
    if (p == 0.0) continue;
    for (const auto& edge : orientedEdges(mesh_, load.group)) {
      double x[3][2];
      for (int q = 0; q < 3; ++q)
        for (int i = 0; i < 2; ++i)
          x[q][i] = mesh_.x[2 * edge.nodes[q] + i] + u_[2 * edge.nodes[q] + i];
      double Kl[6][6] = {};
      for (int gp = 0; gp < 3; ++gp) {
        double N[3], dN[3];
        Line3::shape(s3[gp], N, dN);
        double t[2] = {0, 0};
        for (int q = 0; q < 3; ++q)
          t[0] += dN[q] * x[q][0], t[1] += dN[q] * x[q][1];
        for (int a = 0; a < 3; ++a) {
          const int n = edge.nodes[a];
          fext[2 * n] += -p * w3[gp] * N[a] * t[1];
          fext[2 * n + 1] += p * w3[gp] * N[a] * t[0];
          for (int b = 0; b < 3; ++b) {
            Kl[2 * a][2 * b + 1] += -p * w3[gp] * N[a] * dN[b];
            Kl[2 * a + 1][2 * b] += p * w3[gp] * N[a] * dN[b];
          }
        }
      }
      if (!withK) continue;
      if (!rotated_.empty()) rotateBlock(3, edge.nodes.data(), &Kl[0][0]);
      for (int r = 0; r < 6; ++r) {
        const int dr = 2 * edge.nodes[r / 2] + r % 2;
        const int fr = im.freeIndex[static_cast<std::size_t>(dr)];
        if (fr < 0) continue;
        for (int q = 0; q < 6; ++q) {
          const int dq = 2 * edge.nodes[q / 2] + q % 2;
          const int fq = im.freeIndex[static_cast<std::size_t>(dq)];
          if (fq >= 0)
            im.triplets.emplace_back(fr, fq, -Kl[r][q]); // K = K_int - d f_ext/du
          else
            rhs[static_cast<std::size_t>(fr)] += Kl[r][q] * dup[static_cast<std::size_t>(dq)];
        }
      }
    }
  }
  // 5. Dead tractions: f_a += int N_a t0 |dX/ds| ds over the reference edge (no stiffness:
  // the load does not follow the body).
  for (const auto& load : stage.tractions) {
    double t0[2];
    for (int i = 0; i < 2; ++i)
      t0[i] = load.start[i] + lam * (load.end[i] - load.start[i]);
    if (t0[0] == 0.0 && t0[1] == 0.0) continue;
    for (const auto& edge : orientedEdges(mesh_, load.group))
      for (int gp = 0; gp < 3; ++gp) {
        double N[3], dN[3];
        Line3::shape(s3[gp], N, dN);
        double dX[2] = {0, 0};
        for (int q = 0; q < 3; ++q)
          for (int i = 0; i < 2; ++i)
            dX[i] += dN[q] * mesh_.x[2 * edge.nodes[q] + i];
        const double ds0 = std::hypot(dX[0], dX[1]);
        for (int a = 0; a < 3; ++a)
          for (int i = 0; i < 2; ++i)
            fext[2 * edge.nodes[a] + i] += w3[gp] * N[a] * t0[i] * ds0;
      }
  }
  // 6. Dead body force: f_a = b int N_a dA0 over the reference mesh (gravity).
  double b[2];
  for (int i = 0; i < 2; ++i)
    b[i] = stage.bodyForce.start[i] + lam * (stage.bodyForce.end[i] - stage.bodyForce.start[i]);
  fbody_.clear();
  if (b[0] != 0.0 || b[1] != 0.0) {
    fbody_.assign(u_.size(), 0.0);
    for (std::size_t d = 0; d < fext.size(); ++d) {
      fbody_[d] = nodalArea_[d / 2] * b[d % 2];
      fext[d] += fbody_[d];
    }
  }
  R.resize(u_.size());
  fextNorm = 0.0;
  nodalForceNorm_ = 0.0;
  for (std::size_t d = 0; d < u_.size(); ++d)
    R[d] = fint_[d] - fext[d];
  toLocal(R); // the equations of rotated nodes are in their frame
  for (std::size_t d = 0; d < u_.size(); ++d) {
    fextNorm += fext[d] * fext[d];
    const int f = im.freeIndex[d];
    if (f >= 0) {
      const double q = nodalForce[d] + std::abs(fext[d]);
      nodalForceNorm_ += q * q;
    }
    if (f >= 0 && withK) rhs[static_cast<std::size_t>(f)] -= R[d];
  }
  fextNorm = std::sqrt(fextNorm);
  nodalForceNorm_ = std::sqrt(nodalForceNorm_);
}

Solver::Attempt Solver::attempt(const Stage& stage, const std::vector<double>& stageStart,
                                double lam0, double lam1) {
  Impl& im = *impl_;
  Attempt out;
  const std::vector<double> uStart = u_;
  // SolverOptions::extrapolate: start from (a part of) the load path's linear extrapolation;
  // dup below takes the prescribed DOFs the rest of the way to their targets.
  if (opt_.extrapolate > 0.0 && progress_.lastStepIncrement > 0.0 &&
      progress_.lastStepDu.size() == u_.size()) {
    const double ratio = opt_.extrapolate * (lam1 - lam0) / progress_.lastStepIncrement;
    for (std::size_t d = 0; d < u_.size(); ++d)
      u_[d] += ratio * progress_.lastStepDu[d];
  }
  std::vector<double> dup(u_.size(), 0.0), R, rhs;
  for (std::size_t k = 0; k < stage.dofs.size(); ++k) {
    const auto d = static_cast<std::size_t>(stage.dofs[k]);
    dup[d] = stageStart[d] + lam1 * stage.increments[k] - u_[d];
  }
  if (!rotated_.empty()) { // in the (n, t) frame of each rotated node
    std::vector<double> gap(u_.size(), 0.0);
    for (const auto& r : rotated_)
      for (int c = 0; c < 2; ++c) {
        const auto d = 2 * static_cast<std::size_t>(r.node) + static_cast<std::size_t>(c);
        gap[d] = stageStart[d] - u_[d];
      }
    toLocal(gap);
    for (const auto& r : rotated_)
      for (int c = 0; c < 2; ++c)
        if (r.held[c]) {
          const auto d = 2 * static_cast<std::size_t>(r.node) + static_cast<std::size_t>(c);
          dup[d] = gap[d] + lam1 * r.increment[c];
        }
  }
  // The committed state (iteration 0 evaluates there), and each point's state at its last
  // secant update.
  std::vector<double> Fc, Fp, sp;
  double first = -1.0, lastIncrement = 0.0, previous = -1.0;
  bool stalled = false; // the residual fell by less than half in some iteration
  // SolverOptions::noiseFactor: the residual's noise measured in this attempt (absolute),
  // the increment it alone makes, and that noise on the free DOFs for the solve.
  bool probed = false;
  double noiseResidual = 0.0, noiseIncrement = 0.0;
  std::vector<double> noiseRhs;
  double rn = 0.0, scale = 0.0, rel = 0.0, fextNorm = 0.0;
  AndersonMixer anderson;
  auto measure = [&]() {
    rn = 0.0;
    double fn = 0.0;
    for (std::size_t d = 0; d < R.size(); ++d) {
      if (im.freeIndex[d] >= 0) rn += R[d] * R[d];
      fn += fint_[d] * fint_[d];
    }
    rn = std::sqrt(rn);
    scale = opt_.residualScale == ResidualScale::NodalForces ? nodalForceNorm_
                                                             : std::max(std::sqrt(fn), fextNorm);
    rel = scale > 0.0 ? rn / scale : rn;
    out.residuals.push_back(rel);
  };
  try {
    // SolverOptions::extraIterations and floorWindow may extend the attempt; it is judged
    // at maxIterations, and again at the end of the extra iterations.
    int lastIteration = opt_.maxIterations, judgeAt = opt_.maxIterations;
    bool extended = false;
    double attemptFloor = 0.0; // this attempt's own floor, once measured
    for (int it = 0; it <= lastIteration; ++it) {
      const bool secant = opt_.secantUpdate && it > 0;
      // SolverOptions::tangentPerAttempt: iteration 0's factorised K serves the attempt.
      const bool keep = opt_.tangentPerAttempt && !opt_.secantUpdate && it > 0;
      const double incLimit =
          std::max(opt_.incrementTol * length_, probed ? opt_.noiseFactor * noiseIncrement : 0.0);
      // Where the last increment already meets its criterion this iteration may be the one
      // that confirms convergence: the stress alone first, the tangent only if it is not.
      const bool mayConverge = it > 0 && lastIncrement <= incLimit;
      const bool wantK = !mayConverge && !secant && !keep;
      assemble(stage, lam1, dup, R, rhs, wantK, wantK, fextNorm);
      if (it == 0 && opt_.secantUpdate) Fc = Fp = F_, sp = sigma_;
      bool haveK = wantK;
      measure();
      if (opt_.onIteration) opt_.onIteration({totalSteps_ + 1, cutsOfStep_, it, rel, lam1});
      if (!std::isfinite(rn)) {
        out.failure = "residual is not finite";
        break;
      }
      // Reference for divergence: the larger of the first two residuals (iteration 0 may
      // be ~0 when only prescribed displacements change).
      if (it <= 1) first = std::max(first, rn);
      const double resLimit = std::max({opt_.residualTol * scale, opt_.absoluteResidualTol,
                                        probed ? opt_.noiseFactor * noiseResidual : 0.0});
      // Fell by less than half: the same test decides the noise probe below.
      const bool stalledNow = it >= 2 && previous > 0 && rel > 0.5 * previous;
      stalled = stalled || stalledNow;
      const bool fixed = rn <= resLimit && lastIncrement <= incLimit;
      // SolverOptions::maxFloor: the residual alone decides (at the floor the increments
      // are those of the material's scatter, which the floor already bounds). The floor of
      // the cut attempts, else this attempt's own once its residual stopped falling.
      double floor = 0.0;
      if (!fixed && stalled && progress_.residualFloor > 0 && rel <= progress_.residualFloor)
        floor = progress_.residualFloor;
      // The attempt would fail here: has its residual stopped falling? Then its floor is
      // the median L of its last floorWindow residuals, and floorWindow more iterations may
      // reach it. Is it still falling fast enough to reach the tolerance within
      // extraIterations? Then it goes on for them.
      const auto& hist = out.residuals;
      const auto w = static_cast<std::ptrdiff_t>(opt_.floorWindow);
      if (!fixed && it == judgeAt && w > 0 && static_cast<std::ptrdiff_t>(hist.size()) > 2 * w) {
        const double before = median(std::vector<double>(hist.end() - 2 * w, hist.end() - w));
        const double last = median(std::vector<double>(hist.end() - w, hist.end()));
        if (opt_.maxFloor > 0 && last > 0.9 * before && last > opt_.residualTol &&
            last <= opt_.maxFloor) {
          attemptFloor = last;
          lastIteration = it + opt_.floorWindow;
        } else if (!extended && opt_.extraIterations > 0 && last <= 0.9 * before &&
                   last > opt_.residualTol) {
          // The rate per iteration over the last window, and the iterations it needs.
          const double rate = std::pow(last / before, 1.0 / static_cast<double>(w));
          const double need = std::log(opt_.residualTol / last) / std::log(rate);
          if (need <= opt_.extraIterations) {
            extended = true;
            lastIteration = judgeAt = it + opt_.extraIterations;
          }
        }
      }
      if (!fixed && floor == 0.0 && attemptFloor > 0 && rel <= attemptFloor) floor = attemptFloor;
      const bool atFloor = floor > 0;
      if (it > 0 && (fixed || atFloor)) {
        out.converged = true;
        out.noise = probed && scale > 0 ? noiseResidual / scale : 0.0;
        out.floor = floor;
        out.acceptedAtNoise =
            !atFloor && probed &&
            !((rn <= opt_.residualTol * scale || rn <= opt_.absoluteResidualTol) &&
              lastIncrement <= opt_.incrementTol * length_);
        return out; // keep u_ and the material's trial state
      }
      if (it > 1 && rn > opt_.divergenceFactor * first) {
        out.failure = "residual grew by more than " + std::to_string(opt_.divergenceFactor);
        break;
      }
      if (it == lastIteration) {
        out.failure = "no convergence in " + std::to_string(it) + " iterations";
        break;
      }
      // Stalled above the tolerance (fell by less than half): how much of this residual is
      // the material's noise? The same state once more, moved by noiseProbe of the step.
      if (opt_.noiseFactor > 0 && !probed && stalledNow) {
        const std::vector<double> Rk = R;
        std::vector<double> move(u_.size());
        for (std::size_t d = 0; d < u_.size(); ++d)
          move[d] = u_[d] - uStart[d];
        toLocal(move); // along the free DOFs, those of rotated nodes in their frame
        for (std::size_t d = 0; d < u_.size(); ++d)
          move[d] = im.freeIndex[d] >= 0 ? opt_.noiseProbe * move[d] : 0.0;
        toGlobal(move);
        for (std::size_t d = 0; d < u_.size(); ++d)
          u_[d] += move[d];
        assemble(stage, lam1, dup, R, rhs, !secant && !keep, !secant && !keep, fextNorm);
        haveK = !secant && !keep;
        measure();
        if (!std::isfinite(rn)) {
          out.failure = "residual is not finite";
          break;
        }
        noiseRhs.assign(static_cast<std::size_t>(im.numFree), 0.0);
        double n2 = 0.0;
        for (std::size_t d = 0; d < R.size(); ++d)
          if (im.freeIndex[d] >= 0) {
            const double x = (R[d] - Rk[d]) / std::sqrt(2.0); // one sample's share
            noiseRhs[static_cast<std::size_t>(im.freeIndex[d])] = x;
            n2 += x * x;
          }
        noiseResidual = std::sqrt(n2);
        out.noise = scale > 0 ? noiseResidual / scale : 0.0;
        probed = true;
        anderson.clear(); // the iterate moved without a correction
      }
      previous = rel;
      if (secant) { // the secants of this trial state
        secantCorrect(Fp, sp, Fc);
        const auto tk = std::chrono::steady_clock::now();
        assembleSystem(stage, lam1, dup, R, rhs, true, fextNorm);
        lastAssemblySeconds_ += since(tk);
      } else if (keep) { // the right-hand side alone (the prescribed values are reached)
        rhs.assign(static_cast<std::size_t>(im.numFree), 0.0);
        for (std::size_t d = 0; d < R.size(); ++d)
          if (im.freeIndex[d] >= 0) rhs[static_cast<std::size_t>(im.freeIndex[d])] = -R[d];
      } else if (!haveK) { // not converged after all: the tangent of this trial state
        const auto tt = std::chrono::steady_clock::now();
        material_.trialTangent(F_, dsdF_, opt_.tangent);
        lastMaterialSeconds_ += since(tt);
        const auto tk = std::chrono::steady_clock::now();
        assembleSystem(stage, lam1, dup, R, rhs, true, fextNorm);
        lastAssemblySeconds_ += since(tk);
      }
      IterationTiming timing;
      timing.material = lastMaterialSeconds_;
      const auto ta = std::chrono::steady_clock::now();
      if (!keep) {
        im.K.resize(im.numFree, im.numFree);
        im.K.setFromTriplets(im.triplets.begin(), im.triplets.end());
      }
      timing.assembly = lastAssemblySeconds_ + since(ta);
      timing.equations = im.numFree;
      timing.nonZeros = im.K.nonZeros();
      const auto tf = std::chrono::steady_clock::now();
      const std::string singular = keep ? std::string() : im.factorize();
      timing.factorize = since(tf);
      if (!singular.empty()) {
        timings_.push_back(timing);
        out.failure = singular;
        break;
      }
      Eigen::Map<Eigen::VectorXd> b(rhs.data(), im.numFree);
      const auto ts = std::chrono::steady_clock::now();
      Eigen::VectorXd du = im.solve(b);
      if (!noiseRhs.empty()) { // the increment the measured noise alone makes, with this K
        Eigen::Map<Eigen::VectorXd> nb(noiseRhs.data(), im.numFree);
        noiseIncrement = im.solve(nb).cwiseAbs().maxCoeff();
        noiseRhs.clear();
      }
      timing.solve = since(ts);
      timings_.push_back(timing);
      if (opt_.andersonDepth > 0 && it > 0) { // the prescribed values are reached
        Eigen::VectorXd x(im.numFree);
        std::vector<double> ul = u_;
        toLocal(ul);
        for (std::size_t d = 0; d < u_.size(); ++d)
          if (im.freeIndex[d] >= 0) x[im.freeIndex[d]] = ul[d];
        du = anderson.next(x, du, opt_.andersonDepth);
      }
      lastIncrement = 0.0;
      std::vector<double> inc(u_.size());
      for (std::size_t d = 0; d < u_.size(); ++d) {
        const int f = im.freeIndex[d];
        inc[d] = f >= 0 ? du[f] : dup[d];
        lastIncrement = std::max(lastIncrement, std::abs(inc[d]));
      }
      toGlobal(inc); // rotated nodes' increments are in their frame
      for (std::size_t d = 0; d < u_.size(); ++d)
        u_[d] += inc[d];
      std::fill(dup.begin(), dup.end(), 0.0); // prescribed values reached after iteration 0
      if (!std::isfinite(lastIncrement)) {
        out.failure = "increment is not finite";
        break;
      }
    }
  } catch (const MaterialFailure& e) {
    out.failure = e.what();
  }
  u_ = uStart; // failed attempt: back to the committed state
  return out;
}

void Solver::runStage(const Stage& stage, const std::function<void(const StepReport&)>& onStep) {
  if (stage.steps < 1) throw SolverError("stage '" + stage.name + "': steps must be >= 1");
  if (stage.dofs.size() != stage.increments.size())
    throw SolverError("stage '" + stage.name + "': dofs and increments differ in size");
  Impl& im = *impl_;
  im.freeIndex.assign(u_.size(), 0);
  for (int d : stage.dofs) {
    if (d < 0 || d >= numDofs())
      throw SolverError("stage '" + stage.name + "': prescribed DOF out of range");
    im.freeIndex[static_cast<std::size_t>(d)] = -1;
  }
  rotated_ = stage.rotated;
  rotatedOf_.clear();
  if (!rotated_.empty()) rotatedOf_.assign(static_cast<std::size_t>(mesh_.numNodes()), -1);
  for (std::size_t k = 0; k < rotated_.size(); ++k) {
    const auto& r = rotated_[k];
    if (r.node < 0 || r.node >= mesh_.numNodes())
      throw SolverError("stage '" + stage.name + "': rotated support at a node out of range");
    const double len = std::hypot(r.n[0], r.n[1]);
    if (!(std::abs(len - 1.0) < 1e-12))
      throw SolverError("stage '" + stage.name + "': a rotated support's n is not a unit vector");
    for (int c = 0; c < 2; ++c) {
      auto& f = im.freeIndex[2 * static_cast<std::size_t>(r.node) + static_cast<std::size_t>(c)];
      if (rotatedOf_[static_cast<std::size_t>(r.node)] >= 0 || f < 0)
        throw SolverError("stage '" + stage.name + "': node " + std::to_string(r.node) +
                          " has a rotated support and another condition");
      if (r.held[c]) f = -1;
    }
    rotatedOf_[static_cast<std::size_t>(r.node)] = static_cast<int>(k);
  }
  im.numFree = 0;
  for (int& f : im.freeIndex)
    if (f >= 0) f = im.numFree++;
  im.patternAnalysed = false;
  for (const auto& p : stage.pressures)
    orientedEdges(mesh_, p.group); // fails early
  for (const auto& t : stage.tractions)
    orientedEdges(mesh_, t.group);
  const double nominal = 1.0 / stage.steps;
  std::vector<double> stageStart = u_;
  double lam = 0.0, dlam = nominal;
  int cuts = 0, step = 0;
  if (resumePending_ && progress_.stage == stageCount_) { // go on where the state left off
    stageStart = progress_.stageStart;
    lam = progress_.loadFactor;
    dlam = progress_.nextIncrement;
    step = progress_.step;
    resumePending_ = false;
  } else {
    progress_.residualFloor = 0.0; // a new stage measures its own floor
    progress_.lastStepDu.clear();  // and extrapolates from its own steps
    progress_.lastStepIncrement = 0.0;
  }
  progress_.stage = stageCount_;
  progress_.stageStart = stageStart;
  std::string lastFailure;
  std::vector<StepReport::FailedAttempt> failed;
  while (lam < 1.0 - 1e-14) {
    const double target = std::min(1.0, lam + dlam);
    cutsOfStep_ = cuts;
    // SolverOptions::extrapolate: the committed u, for this step's change (attempt() keeps
    // its own copy to go back to; this one outlives it).
    std::vector<double> uCommitted;
    if (opt_.extrapolate > 0.0) uCommitted = u_;
    Attempt a = attempt(stage, stageStart, lam, target);
    if (!a.converged) {
      material_.restore();
      lastFailure = a.failure;
      failed.push_back({lam, target, a.residuals, a.failure, a.noise});
      const double floor = residualFloor(failed, opt_.maxIterations);
      // SolverOptions::maxFloor: the next attempts accept at it.
      if (opt_.maxFloor > 0 && floor > 0 && floor <= opt_.maxFloor) progress_.residualFloor = floor;
      if (++cuts > opt_.maxCuts) {
        std::ostringstream msg;
        msg << "stage '" << stage.name << "': Newton failed from load factor " << lam << " to "
            << target << " after " << opt_.maxCuts << " step cuts (last: " << lastFailure << ")";
        if (floor > 0) {
          msg << "; the relative residual stayed at ~" << std::setprecision(2) << floor
              << " in every cut attempt however small the step, above the tolerance "
              << opt_.residualTol;
          if (opt_.maxFloor > 0) msg << " and above the highest floor accepted, " << opt_.maxFloor;
          msg << ": the material's response is that noisy here, a smaller step cannot help; "
                 "allow a residual above that level, or make the material smoother";
        } else
          msg << "; use more steps, a smaller load, or allow more cuts";
        throw SolverError(msg.str(), floor);
      }
      dlam = 0.5 * (target - lam); // of the increment tried (clipped at the stage end)
      continue;
    }
    // Converged: u_, F_, sigma_ and fint_ hold the final state of the step.
    material_.commit();
    const double from = lam;
    lam = target;
    ++step;
    ++totalSteps_;
    dlam = std::min(nominal, 2.0 * dlam); // recover the nominal step after a cut
    progress_.step = step;
    progress_.loadFactor = lam;
    progress_.nextIncrement = dlam;
    if (opt_.extrapolate > 0.0) {
      progress_.lastStepDu.resize(u_.size());
      for (std::size_t d = 0; d < u_.size(); ++d)
        progress_.lastStepDu[d] = u_[d] - uCommitted[d];
      progress_.lastStepIncrement = lam - from;
    } else { // none kept (a state resumed from one that had it would carry it on stale)
      progress_.lastStepDu.clear();
      progress_.lastStepIncrement = 0.0;
    }
    if (onStep) {
      StepReport r;
      r.stage = stage.name;
      r.stageIndex = stageCount_;
      r.step = step;
      r.totalSteps = totalSteps_;
      r.loadFactor = lam;
      r.cuts = cuts;
      r.residuals = a.residuals;
      r.noise = a.noise;
      r.acceptedAtNoise = a.acceptedAtNoise;
      r.floor = a.floor > 0 ? a.floor : progress_.residualFloor;
      r.acceptedAtFloor = a.floor > 0;
      r.lastFailure = lastFailure;
      r.loadFactorFrom = from;
      r.failedAttempts = std::move(failed);
      onStep(r);
    }
    cuts = 0;
    lastFailure.clear();
    failed.clear();
  }
  ++stageCount_;
}

} // namespace femxdem::fem
