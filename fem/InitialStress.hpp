#pragma once
// An analytic law that starts from a given stress (a geostatic state): sigma = sigma_i +
// sigma_law(F), sigma_i fixed per point. The law's tangent is the tangent (sigma_i does not
// change with F). At small strain this is the usual initial-stress formulation of
// geomechanics codes; at large strain it leaves out the rotation of sigma_i with the
// material, which a law of the stress rate would carry (the REVs carry their stress
// themselves and need none of this).
#include "fem/Material.hpp"

#include <memory>
#include <string>
#include <vector>

namespace femxdem::fem {

class InitialStressMaterial final : public BatchedMaterial {
public:
  // sigma0: 4 per point, Cauchy, tension positive (as evaluate() returns stresses).
  InitialStressMaterial(std::unique_ptr<BatchedMaterial> law, std::vector<double> sigma0,
                        std::string description);
  std::size_t numPoints() const override { return law_->numPoints(); }
  std::vector<std::string> tangentNames() const override { return law_->tangentNames(); }
  void evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                std::vector<double>* dCauchydF, int tangent) override;
  void trialTangent(const std::vector<double>& F, std::vector<double>& dCauchydF,
                    int tangent) override {
    law_->trialTangent(F, dCauchydF, tangent);
  }
  void commit() override { law_->commit(); }
  void restore() override { law_->restore(); }
  std::string name() const override { return law_->name() + ", " + description_; }
  std::vector<PointField> pointFields() const override { return law_->pointFields(); }

private:
  std::unique_ptr<BatchedMaterial> law_;
  std::vector<double> sigma0_;
  std::string description_;
};

} // namespace femxdem::fem
