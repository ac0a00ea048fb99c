#pragma once
// Tangent operators of the REV (paper §1-2, eq. 3-5; docs/design.md, "Tangents of the REV").
//
// Every tangent here is the 4x4 matrix
//   T[4 a + b] = d sigma_a / d h_b,   a, b in row-major (xx, xy, yx, yy),
// sigma the REV's Love-Weber Cauchy stress (eq. 2, compression positive) and h the
// displacement-gradient increment imposed on the REV (F = F_committed + h, so d/dh = d/dF).
// The FEM (fem/Material.hpp) wants d sigma / d F with sigma tension positive, in the same
// component order: C = -T (materialTangent()). No other conversion is needed: the REV's F
// is the Gauss point's F (the REV's reference cell H0 is the prepared cell, F = I there),
// and fem/Kinematics turns d sigma / d F into the total-Lagrangian operator.
//
//  (a) numerical consistent tangent, eq. (5): from the same committed state, the base REV
//      is advanced with h and 4 copies with h + eps e_b (8 with central differences,
//      h +- eps e_b), all in one batch and one series of launches;
//  (b) elastic tangent of the initial REV: (c) evaluated once on the prepared REVs, kept;
//  (c) elastic tangent of the current REV with its contact set frozen: springs k_n, k_t
//      on every touching contact (sliding ones too), non-affine displacements and
//      rotations relaxed by a batched CG (batch/FrozenTangentKernel.hpp).
#include "batch/RevBatch.hpp"

#include <array>
#include <string>
#include <vector>

namespace femxdem::batch {

using Tangent = std::array<double, 16>;

enum class Differences { Forward, Central };

// Where Gauss point g's REVs sit in a batch: the base REV at base(g), then the perturbed
// copies: component b (0..3) perturbed by +eps at perturbed(g, b, +1) and, with central
// differences, by -eps at perturbed(g, b, -1). A batch of numRevs() slots holds them all.
struct TangentLayout {
  int points = 1;
  Differences differences = Differences::Forward;

  int copies() const { return differences == Differences::Forward ? 4 : 8; }
  int stride() const { return 1 + copies(); }
  int numRevs() const { return points * stride(); }
  int base(int g) const { return g * stride(); }
  int perturbed(int g, int component, int sign = +1) const {
    return base(g) + 1 + component + (sign < 0 ? 4 : 0);
  }
};

// The perturbation, per Gauss point: eps = epsilon if epsilon > 0, else
//   eps = max(epsRelative * max_b |h_b|, epsFloor).
// Why 1e-5 and 1% (docs/tangents.md, "eps sensitivity", 400-disc REV, kappa = 1000): the
// stress of a REV stopped by the equilibrium criterion (unbalanced force 1e-4) carries an
// error of ~2e-5 sigma0 (the noise floor: forward errors grow as 2e-5 sigma0 / (eps |T|)
// below eps ~ 3e-6, |T| ~ 1.6e3 sigma0); the nonlinearity of the increment (contacts that
// open or start sliding at eps of order f_n / (k_n a) ~ 1e-3) takes over above ~1e-4.
// 1e-5 sits in the flat bottom (error ~ 2e-3 on the first step of the biaxial path), and
// epsRelative keeps eps a small fraction of a large increment, so that the copies go
// through the same contact events as the base REV.
struct NumericalTangentOptions {
  Differences differences = Differences::Forward;
  double epsilon = 0;
  double epsRelative = 0.01;
  double epsFloor = 1e-5;
  std::vector<double> epsilonPerPoint; // if not empty: eps of each point (studies of eps)
  std::int64_t maxStepsPerRev = 20000000;
  // The base slots already hold the trial states of h (a stress-only evaluation ran them
  // from the committed state): the copies start from the committed base states
  // (RevBatch::replicateCommitted), only they are advanced, and the base slots are left as
  // they are. Same tangent, bit for bit on the host, for 4 (forward) of the 5 REV advances.
  bool baseHoldsTrial = false;
  // REVs that lost their contact network are accepted as they stand (RevBatch::advance with
  // this rule); a point whose base REV is so accepted has a zero tangent, as a material
  // without a network has. The default: none accepted.
  UnjammedRule unjammed;
};

struct NumericalTangentResult {
  std::vector<std::array<double, 4>> stress; // base REV after the increment, per point
  std::vector<Tangent> tangent;              // per point
  std::vector<double> epsilon;               // used, per point
  AdvanceReport report;                      // the whole batch (base + copies; copies alone
                                             // with baseHoldsTrial)
};

double perturbation(const NumericalTangentOptions& o, const std::array<double, 4>& h);

// Numerical tangent of every Gauss point of `layout`. The base slots must hold the start
// states (e.g. right after restore()); the perturbed slots are overwritten by copies of
// them. Afterwards the base slots hold the trial states of the increments h[g] (what a
// stress evaluation would give) and the copies the perturbed ones. Throws RevBatchError if
// batch.size() != layout.numRevs() or if a REV does not reach equilibrium.
template <class ExecSpace>
NumericalTangentResult numericalTangent(RevBatch<ExecSpace>& batch, const TangentLayout& layout,
                                        const std::vector<std::array<double, 4>>& h,
                                        const NumericalTangentOptions& options = {});

struct FrozenTangentOptions {
  double tolerance = 1e-10; // CG: |r| <= tolerance |b|
  int maxIterations = 0;    // 0: 10 x the number of unknowns
};

struct FrozenTangentResult {
  std::vector<Tangent> tangent; // d sigma / d h (Cauchy, compression positive)
  std::vector<Tangent> dPdF;    // d P / d F (first Piola-Kirchhoff): major-symmetric
  std::vector<int> iterations, particles, contacts; // CG iterations; the non-rattlers
  std::vector<double> residual;                     // relative CG residual reached
};

// Frozen-contact elastic tangent of the REVs `revs` of the batch in their current state,
// one team per REV. Throws RevBatchError if a CG does not converge.
template <class ExecSpace>
FrozenTangentResult frozenTangent(const RevBatch<ExecSpace>& batch, const std::vector<int>& revs,
                                  const FrozenTangentOptions& options = {});

// The initial elastic tangent (b): frozenTangent of the prepared base REVs, computed once
// and kept for the whole computation.
template <class ExecSpace> class InitialTangent {
public:
  InitialTangent() = default;
  InitialTangent(const RevBatch<ExecSpace>& batch, const TangentLayout& layout,
                 const FrozenTangentOptions& options = {});
  const Tangent& operator()(int g) const { return tangent_.at(g); }
  const std::vector<Tangent>& all() const { return tangent_; }

private:
  std::vector<Tangent> tangent_;
};

// d sigma / d F from d P / d F at (sigma, F): sigma = P F^T / J (all compression positive).
Tangent cauchyFromPiolaTangent(const Tangent& dPdF, const std::array<double, 4>& sigma,
                               const std::array<double, 4>& F);
// What fem/Material.hpp wants (Cauchy tension positive, C[4 a + b] = d sigma_a / d F_b): -T.
Tangent materialTangent(const Tangent& T);

// Small helpers for checks and reports.
double frobenius(const Tangent& T);
double relativeDifference(const Tangent& A, const Tangent& reference); // |A - ref| / |ref|
// Smallest eigenvalue of the symmetric part of -T (tension positive) restricted to
// symmetric strains (xx, (xy+yx)/sqrt2, yy): <= 0 means a Newton matrix built from it can
// be indefinite (docs/tangents.md, lambda_min).
double minEigenSymmetricStrain(const Tangent& T);
std::string formatTangent(const Tangent& T, double scale, const char* indent = "  ");

} // namespace femxdem::batch
