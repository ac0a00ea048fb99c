#pragma once
// Analytic plane-strain materials for validating the FEM. Both are stateless (commit and
// restore have nothing to keep) and offer two tangents: "exact" (d sigma/dF of the law)
// and "initial" (the exact tangent at F = I, held fixed: a stand-in for the DEM's fixed
// initial elastic tangent, it makes Newton converge linearly).
#include "fem/Material.hpp"

#include <memory>

namespace femxdem::fem {

struct ElasticConstants {
  double E = 0.0;
  double nu = 0.0;
  double lambda() const { return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)); }
  double mu() const { return E / (2.0 * (1.0 + nu)); }
  // Throws unless E > 0 and -1 < nu < 0.5.
  void check() const;
};

// Small-strain Hooke law in plane strain: eps = sym(F) - I (linearised strain of F),
// sigma = lambda tr(eps) I + 2 mu eps. Not objective (by design: it is the small-strain
// reference); d sigma_ik/dF_mN = lambda d_ik d_mN + mu (d_im d_kN + d_iN d_km).
class LinearElastic final : public BatchedMaterial {
public:
  LinearElastic(std::size_t numPoints, ElasticConstants c);
  std::size_t numPoints() const override { return n_; }
  std::vector<std::string> tangentNames() const override { return {"exact", "initial"}; }
  void evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                std::vector<double>* dCauchydF, int tangent) override;
  void commit() override {}
  void restore() override {}
  std::string name() const override { return "elastic"; }
  // One point, for tests and closed forms.
  static void stress(const ElasticConstants& c, const double F[4], double sigma[4], double* dsdF);

private:
  std::size_t n_;
  ElasticConstants c_;
};

// Compressible neo-Hookean, plane strain (F33 = 1), strain energy per reference volume
//   W = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2,  I1 = tr(F^T F) + 1,  J = det F,
// Cauchy sigma = (mu/J)(b - I) + (lambda/J) ln J I with b = F F^T (in-plane block).
// Reduces to Hooke with the same (lambda, mu) at small strain.
class NeoHookean final : public BatchedMaterial {
public:
  NeoHookean(std::size_t numPoints, ElasticConstants c);
  std::size_t numPoints() const override { return n_; }
  std::vector<std::string> tangentNames() const override { return {"exact", "initial"}; }
  void evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                std::vector<double>* dCauchydF, int tangent) override;
  void commit() override {}
  void restore() override {}
  std::string name() const override { return "neo-hookean"; }
  // One point; throws MaterialFailure when J <= 0.
  static void stress(const ElasticConstants& c, const double F[4], double sigma[4], double* dsdF);

private:
  std::size_t n_;
  ElasticConstants c_;
};

// "elastic" or "neo-hookean"; throws naming the accepted names otherwise.
std::unique_ptr<BatchedMaterial> makeAnalyticMaterial(const std::string& name,
                                                      std::size_t numPoints, ElasticConstants c);

} // namespace femxdem::fem
