#include "fem/InitialStress.hpp"

#include <stdexcept>

namespace femxdem::fem {

InitialStressMaterial::InitialStressMaterial(std::unique_ptr<BatchedMaterial> law,
                                             std::vector<double> sigma0, std::string description)
    : law_(std::move(law)), sigma0_(std::move(sigma0)), description_(std::move(description)) {
  if (!law_ || sigma0_.size() != 4 * law_->numPoints())
    throw std::invalid_argument("InitialStressMaterial: 4 stress components per point of the law");
}

void InitialStressMaterial::evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                                     std::vector<double>* dCauchydF, int tangent) {
  law_->evaluate(F, cauchy, dCauchydF, tangent);
  for (std::size_t k = 0; k < sigma0_.size(); ++k)
    cauchy[k] += sigma0_[k];
}

} // namespace femxdem::fem
