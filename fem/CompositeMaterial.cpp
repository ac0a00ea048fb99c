#include "fem/CompositeMaterial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace femxdem::fem {

CompositeMaterial::CompositeMaterial(std::vector<MaterialPart> parts, std::size_t numPoints)
    : parts_(std::move(parts)), n_(numPoints) {
  if (parts_.empty()) throw std::invalid_argument("a composite material needs a part");
  std::vector<int> owner(n_, -1);
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    const auto& p = parts_[k];
    if (!p.material || p.material->numPoints() != p.points.size())
      throw std::invalid_argument("the material of region '" + p.region + "' has " +
                                  std::to_string(p.material ? p.material->numPoints() : 0) +
                                  " points, the region " + std::to_string(p.points.size()));
    for (int g : p.points) {
      if (g < 0 || static_cast<std::size_t>(g) >= n_)
        throw std::invalid_argument("region '" + p.region + "': Gauss point " + std::to_string(g) +
                                    " is not in the mesh");
      if (owner[static_cast<std::size_t>(g)] >= 0)
        throw std::invalid_argument(
            "Gauss point " + std::to_string(g) + " is in regions '" +
            parts_[static_cast<std::size_t>(owner[static_cast<std::size_t>(g)])].region +
            "' and '" + p.region + "': give each element one material");
      owner[static_cast<std::size_t>(g)] = static_cast<int>(k);
    }
  }
  const auto none = std::find(owner.begin(), owner.end(), -1);
  if (none != owner.end())
    throw std::invalid_argument("Gauss point " + std::to_string(none - owner.begin()) +
                                " has no material: give a default material for the elements "
                                "in no region");
  names_ = parts_.front().material->tangentNames();
}

int CompositeMaterial::partTangent(std::size_t part, int tangent) const {
  const auto names = parts_[part].material->tangentNames();
  const auto it = std::find(names.begin(), names.end(), names_[static_cast<std::size_t>(tangent)]);
  return it == names.end() ? 0 : static_cast<int>(it - names.begin());
}

std::vector<double> CompositeMaterial::gather(const std::vector<double>& all, std::size_t part,
                                              int width) const {
  const auto& pts = parts_[part].points;
  std::vector<double> some(pts.size() * static_cast<std::size_t>(width));
  for (std::size_t i = 0; i < pts.size(); ++i)
    std::copy_n(&all[static_cast<std::size_t>(pts[i]) * width], width, &some[i * width]);
  return some;
}

void CompositeMaterial::scatter(const std::vector<double>& some, std::size_t part, int width,
                                std::vector<double>& all) const {
  const auto& pts = parts_[part].points;
  for (std::size_t i = 0; i < pts.size(); ++i)
    std::copy_n(&some[i * width], width, &all[static_cast<std::size_t>(pts[i]) * width]);
}

void CompositeMaterial::evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                                 std::vector<double>* dCauchydF, int tangent) {
  cauchy.resize(4 * n_);
  if (dCauchydF) dCauchydF->resize(16 * n_);
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    std::vector<double> s, t;
    parts_[k].material->evaluate(gather(F, k, 4), s, dCauchydF ? &t : nullptr,
                                 partTangent(k, tangent));
    scatter(s, k, 4, cauchy);
    if (dCauchydF) scatter(t, k, 16, *dCauchydF);
  }
}

void CompositeMaterial::trialTangent(const std::vector<double>& F, std::vector<double>& dCauchydF,
                                     int tangent) {
  dCauchydF.resize(16 * n_);
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    std::vector<double> t;
    parts_[k].material->trialTangent(gather(F, k, 4), t, partTangent(k, tangent));
    scatter(t, k, 16, dCauchydF);
  }
}

void CompositeMaterial::commit() {
  for (auto& p : parts_)
    p.material->commit();
}

void CompositeMaterial::restore() {
  for (auto& p : parts_)
    p.material->restore();
}

std::string CompositeMaterial::name() const {
  std::string n;
  for (const auto& p : parts_)
    n += (n.empty() ? "" : "; ") + p.region + ": " + p.material->name();
  return n;
}

std::vector<PointField> CompositeMaterial::pointFields() const {
  std::vector<PointField> out;
  for (std::size_t k = 0; k < parts_.size(); ++k)
    for (auto& f : parts_[k].material->pointFields()) {
      auto it = std::find_if(out.begin(), out.end(),
                             [&](const PointField& o) { return o.name == f.name; });
      if (it == out.end()) {
        out.push_back({f.name, std::vector<double>(n_, std::numeric_limits<double>::quiet_NaN())});
        it = out.end() - 1;
      }
      scatter(f.values, k, 1, it->values);
    }
  return out;
}

} // namespace femxdem::fem
