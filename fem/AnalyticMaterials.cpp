#include "fem/AnalyticMaterials.hpp"

#include <cmath>
#include <sstream>

namespace femxdem::fem {

namespace {
constexpr double kI[4] = {1.0, 0.0, 0.0, 1.0};
inline double delta(int i, int j) {
  return i == j ? 1.0 : 0.0;
}

void checkSize(const std::vector<double>& F, std::size_t n, const char* who) {
  if (F.size() != 4 * n) {
    std::ostringstream msg;
    msg << who << ": F has " << F.size() << " values, expected 4 x " << n << " points";
    throw std::invalid_argument(msg.str());
  }
}

template <class PointLaw>
void evaluateAll(const ElasticConstants& c, std::size_t n, const std::vector<double>& F,
                 std::vector<double>& cauchy, std::vector<double>* dCauchydF, int tangent,
                 const char* who, PointLaw law) {
  checkSize(F, n, who);
  if (tangent < 0 || tangent > 1)
    throw std::invalid_argument(std::string(who) + ": tangent index must be 0 (exact) or 1 "
                                                   "(initial)");
  cauchy.resize(4 * n);
  if (dCauchydF) dCauchydF->resize(16 * n);
  double initial[16];
  double dummy[4];
  if (dCauchydF && tangent == 1) law(c, kI, dummy, initial);
  for (std::size_t p = 0; p < n; ++p) {
    double* C = (dCauchydF && tangent == 0) ? dCauchydF->data() + 16 * p : nullptr;
    try {
      law(c, F.data() + 4 * p, cauchy.data() + 4 * p, C);
    } catch (const MaterialFailure& e) {
      throw MaterialFailure(std::string(who) + ", Gauss point " + std::to_string(p) + ": " +
                            e.what());
    }
    if (dCauchydF && tangent == 1)
      for (int k = 0; k < 16; ++k)
        (*dCauchydF)[16 * p + k] = initial[k];
  }
}
} // namespace

void ElasticConstants::check() const {
  if (!(E > 0.0) || !std::isfinite(E))
    throw std::invalid_argument("Young's modulus E = " + std::to_string(E) +
                                " must be positive and finite");
  if (!(nu > -1.0 && nu < 0.5))
    throw std::invalid_argument("Poisson ratio nu = " + std::to_string(nu) +
                                " must lie in (-1, 0.5)");
}

LinearElastic::LinearElastic(std::size_t numPoints, ElasticConstants c) : n_(numPoints), c_(c) {
  c_.check();
}

void LinearElastic::stress(const ElasticConstants& c, const double F[4], double sigma[4],
                           double* dsdF) {
  const double lam = c.lambda(), mu = c.mu();
  double eps[4];
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k)
      eps[2 * i + k] = 0.5 * (F[2 * i + k] + F[2 * k + i]) - kI[2 * i + k];
  const double tr = eps[0] + eps[3];
  for (int a = 0; a < 4; ++a)
    sigma[a] = lam * tr * kI[a] + 2.0 * mu * eps[a];
  if (!dsdF) return;
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k)
      for (int m = 0; m < 2; ++m)
        for (int N = 0; N < 2; ++N)
          dsdF[4 * (2 * i + k) + 2 * m + N] =
              lam * delta(i, k) * delta(m, N) +
              mu * (delta(i, m) * delta(k, N) + delta(i, N) * delta(k, m));
}

void LinearElastic::evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                             std::vector<double>* dCauchydF, int tangent) {
  evaluateAll(c_, n_, F, cauchy, dCauchydF, tangent, "elastic material", &LinearElastic::stress);
}

NeoHookean::NeoHookean(std::size_t numPoints, ElasticConstants c) : n_(numPoints), c_(c) {
  c_.check();
}

void NeoHookean::stress(const ElasticConstants& c, const double F[4], double sigma[4],
                        double* dsdF) {
  const double lam = c.lambda(), mu = c.mu();
  const double J = F[0] * F[3] - F[1] * F[2];
  if (!(J > 0.0)) {
    std::ostringstream msg;
    msg << "neo-Hookean: det F = " << J << " <= 0 (element inverted); reduce the load step";
    throw MaterialFailure(msg.str());
  }
  const double lnJ = std::log(J);
  const double Finv[4] = {F[3] / J, -F[1] / J, -F[2] / J, F[0] / J};
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) {
      const double b = F[2 * i] * F[2 * k] + F[2 * i + 1] * F[2 * k + 1];
      sigma[2 * i + k] = (mu / J) * (b - delta(i, k)) + (lam / J) * lnJ * delta(i, k);
    }
  if (!dsdF) return;
  // d sigma_ik/dF_mN = -sigma_ik Finv_Nm + (mu/J)(d_im F_kN + d_km F_iN)
  //                    + (lambda/J) Finv_Nm d_ik       (using dJ/dF_mN = J Finv_Nm)
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k)
      for (int m = 0; m < 2; ++m)
        for (int N = 0; N < 2; ++N) {
          const double FinvNm = Finv[2 * N + m];
          dsdF[4 * (2 * i + k) + 2 * m + N] =
              -sigma[2 * i + k] * FinvNm +
              (mu / J) * (delta(i, m) * F[2 * k + N] + delta(k, m) * F[2 * i + N]) +
              (lam / J) * FinvNm * delta(i, k);
        }
}

void NeoHookean::evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                          std::vector<double>* dCauchydF, int tangent) {
  evaluateAll(c_, n_, F, cauchy, dCauchydF, tangent, "neo-Hookean material", &NeoHookean::stress);
}

std::unique_ptr<BatchedMaterial> makeAnalyticMaterial(const std::string& name,
                                                      std::size_t numPoints, ElasticConstants c) {
  if (name == "elastic") return std::make_unique<LinearElastic>(numPoints, c);
  if (name == "neo-hookean") return std::make_unique<NeoHookean>(numPoints, c);
  throw std::invalid_argument("unknown material '" + name + "'; choose 'elastic' or 'neo-hookean'");
}

} // namespace femxdem::fem
