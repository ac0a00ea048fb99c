#pragma once
// The batched material contract between the FEM and whatever computes stresses (analytic
// laws here, the DEM REV batch later). The FEM hands every Gauss point's deformation
// gradient at once and gets every stress and tangent back at once.
//
// Component order everywhere: a 2x2 tensor is 4 doubles, row-major (xx, xy, yx, yy).
// Point p's F is F[4*p .. 4*p+3]. The tangent of point p is 16 doubles at
// dCauchydF[16*p ..], with C[4*a + b] = d sigma_a / d F_b. Stress is the in-plane Cauchy
// stress, tension positive, plane strain (F33 = 1). fem/Kinematics.hpp converts it to what
// the total-Lagrangian element needs.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::fem {

// Thrown by evaluate() when a point cannot follow the requested F (e.g. a REV that does
// not equilibrate, or J <= 0). The solver treats it as a diverged iteration and cuts the
// step; the message should name the point.
class MaterialFailure : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A quantity of a material's own state at every point, for the outputs (fem/Output.hpp).
struct PointField {
  std::string name;
  std::vector<double> values; // one per point
};

class BatchedMaterial {
public:
  virtual ~BatchedMaterial();
  virtual std::size_t numPoints() const = 0;
  // The tangents this material offers; evaluate()'s `tangent` indexes this list.
  virtual std::vector<std::string> tangentNames() const { return {"exact"}; }
  // Trial evaluation from the last committed state (may be called once per Newton
  // iteration). F has 4*numPoints() values; cauchy is resized to 4*numPoints(); when
  // dCauchydF is not null it is resized to 16*numPoints() and filled with tangent
  // number `tangent`.
  virtual void evaluate(const std::vector<double>& F, std::vector<double>& cauchy,
                        std::vector<double>* dCauchydF, int tangent) = 0;
  // The tangent of the last trial state, after an evaluate() of that F without one: the
  // solver evaluates the stress alone where the step may have converged (the evaluation
  // that confirms convergence needs no tangent) and asks for the tangent only if it has
  // not. F is the F of that evaluate(). Fills dCauchydF (16*numPoints()) with exactly what
  // evaluate(F, ., &dCauchydF, tangent) would have given. This default evaluates F again;
  // a material whose trial state holds what the tangent needs does less (DemMaterial).
  virtual void trialTangent(const std::vector<double>& F, std::vector<double>& dCauchydF,
                            int tangent);
  // The last evaluated trial state becomes the committed state (converged step).
  virtual void commit() = 0;
  // Forget trial states; the next evaluate() starts again from the committed state.
  virtual void restore() = 0;
  // Description for output files.
  virtual std::string name() const = 0;
  // The material's own quantities at every point in its current state (after commit(), the
  // converged one), for the outputs: the REVs' coordination and cohesive fraction; none by
  // default. A distributed material gathers them: every rank calls it and gets them all.
  virtual std::vector<PointField> pointFields() const { return {}; }
};

// Index of `tangentName` in material.tangentNames(); throws listing the offered names.
int tangentIndex(const BatchedMaterial& material, const std::string& tangentName);

} // namespace femxdem::fem
