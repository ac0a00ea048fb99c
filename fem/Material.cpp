#include "fem/Material.hpp"

namespace femxdem::fem {

BatchedMaterial::~BatchedMaterial() = default;

void BatchedMaterial::trialTangent(const std::vector<double>& F, std::vector<double>& dCauchydF,
                                   int tangent) {
  restore();
  std::vector<double> cauchy;
  evaluate(F, cauchy, &dCauchydF, tangent);
}

int tangentIndex(const BatchedMaterial& material, const std::string& tangentName) {
  const auto names = material.tangentNames();
  std::string offered;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == tangentName) return static_cast<int>(i);
    offered += (i ? ", " : "") + names[i];
  }
  throw std::invalid_argument("material '" + material.name() + "' has no tangent '" + tangentName +
                              "'; choose one of: " + offered);
}

} // namespace femxdem::fem
