#pragma once
// Several materials on one mesh, each on its own Gauss points (a material per region: REVs
// in the soil, an elastic law in a footing or a wall). The FEM sees one batched material;
// each evaluation hands every part the F of its points and puts the stresses and tangents
// back in the points' places. Parts are evaluated in the order given, every one in every
// call (a part that is collective over MPI ranks is called on every rank alike).
#include "fem/Material.hpp"

#include <memory>
#include <string>
#include <vector>

namespace femxdem::fem {

struct MaterialPart {
  std::string region;                        // for names and messages
  std::unique_ptr<BatchedMaterial> material; // with material->numPoints() == points.size()
  std::vector<int> points;                   // the Gauss points it serves, ascending
};

class CompositeMaterial final : public BatchedMaterial {
public:
  // Every point of [0, numPoints) in exactly one part; throws std::invalid_argument naming
  // a point served twice or by none.
  CompositeMaterial(std::vector<MaterialPart> parts, std::size_t numPoints);
  std::size_t numPoints() const override { return n_; }
  // Those of the first part (put the REVs first: theirs are the ones to choose from). A
  // part that does not offer the chosen name uses its first tangent ("exact" for an
  // analytic law: the best it has).
  std::vector<std::string> tangentNames() const override { return names_; }
  void evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                std::vector<double>* dCauchydF, int tangent) override;
  void trialTangent(const std::vector<double>& F, std::vector<double>& dCauchydF,
                    int tangent) override;
  void commit() override;
  void restore() override;
  std::string name() const override;
  // Every part's fields over all points, NaN at the points of parts without that field.
  std::vector<PointField> pointFields() const override;

  const std::vector<MaterialPart>& parts() const { return parts_; }

private:
  int partTangent(std::size_t part, int tangent) const;
  std::vector<double> gather(const std::vector<double>& all, std::size_t part, int width) const;
  void scatter(const std::vector<double>& some, std::size_t part, int width,
               std::vector<double>& all) const;

  std::vector<MaterialPart> parts_;
  std::size_t n_;
  std::vector<std::string> names_;
};

} // namespace femxdem::fem
