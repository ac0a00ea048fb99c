#pragma once
// Point-wise kinematics of the total-Lagrangian plane-strain element.
//
// Conversion of the material's output (Cauchy sigma(F), d sigma/dF) to the first
// Piola-Kirchhoff stress the element integrates over the reference configuration:
//   P_iJ = J sigma_ik Finv_Jk                          (P = J sigma F^-T, F33 = 1, J = det F)
//   dP_iJ/dF_mN = J [ Finv_Nm sigma_ik Finv_Jk           (from dJ/dF_mN = J Finv_Nm)
//                     + dsigma_ik/dF_mN Finv_Jk
//                     - sigma_ik Finv_Jm Finv_Nk ]      (from dFinv_Jk/dF_mN = -Finv_Jm Finv_Nk)
// A = dP/dF holds the material and the geometric (initial-stress) stiffness together; the
// element stiffness is K_aibm = int dN_a/dX_J A_iJmN dN_b/dX_N dA0. All tensors row-major
// (xx, xy, yx, yy); dP/dF stored as A[4*(2i+J) + 2m+N].
namespace femxdem::fem {

// dPdF may be null (P only). dCauchydF may be null only when dPdF is null.
void cauchyToFirstPiola(const double F[4], const double cauchy[4], const double* dCauchydF,
                        double P[4], double* dPdF);

// Q8 serendipity on [-1,1]^2, gmsh node order: corners (-1,-1) (1,-1) (1,1) (-1,1), then
// mid-sides of edges 0-1, 1-2, 2-3, 3-0.
struct Q8 {
  static constexpr int kNodes = 8;
  static constexpr double kXi[8] = {-1, 1, 1, -1, 0, 1, 0, -1};
  static constexpr double kEta[8] = {-1, -1, 1, 1, -1, 0, 1, 0};
  // Local node triples (corner, corner, mid) of the four edges, counter-clockwise.
  static constexpr int kEdges[4][3] = {{0, 1, 4}, {1, 2, 5}, {2, 3, 6}, {3, 0, 7}};
  static void shape(double xi, double eta, double N[8], double dNdxi[8], double dNdeta[8]);
};

// 3-node (quadratic) line on [-1,1]: nodes at -1, +1, 0 (gmsh line3 order).
struct Line3 {
  static void shape(double s, double N[3], double dNds[3]);
};

// 2x2 Gauss points of the element, point g = 2*j + i at (x_i, x_j), x = -+1/sqrt3, weight 1.
struct Gauss2x2 {
  static constexpr int kPoints = 4;
  static double xi(int g);
  static double eta(int g);
};

// Symmetric 2x2 tensor (row-major) -> principal values v1 >= v2 and the angle (radians,
// in (-pi/2, pi/2]) of the direction of v1 from the x axis.
void principal(const double s[4], double& v1, double& v2, double& angle1);

} // namespace femxdem::fem
