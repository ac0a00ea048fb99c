#include "fem/Kinematics.hpp"

#include <cmath>

namespace femxdem::fem {

void cauchyToFirstPiola(const double F[4], const double s[4], const double* dsdF, double P[4],
                        double* dPdF) {
  const double J = F[0] * F[3] - F[1] * F[2];
  const double Fi[4] = {F[3] / J, -F[1] / J, -F[2] / J, F[0] / J}; // Finv row-major
  // P_iJ = J sigma_ik Finv_Jk
  for (int i = 0; i < 2; ++i)
    for (int Jc = 0; Jc < 2; ++Jc)
      P[2 * i + Jc] = J * (s[2 * i] * Fi[2 * Jc] + s[2 * i + 1] * Fi[2 * Jc + 1]);
  if (!dPdF) return;
  for (int i = 0; i < 2; ++i)
    for (int Jc = 0; Jc < 2; ++Jc)
      for (int m = 0; m < 2; ++m)
        for (int N = 0; N < 2; ++N) {
          double v = 0.0;
          for (int k = 0; k < 2; ++k) {
            const double dsig = dsdF[4 * (2 * i + k) + 2 * m + N];
            v += Fi[2 * N + m] * s[2 * i + k] * Fi[2 * Jc + k] + dsig * Fi[2 * Jc + k] -
                 s[2 * i + k] * Fi[2 * Jc + m] * Fi[2 * N + k];
          }
          dPdF[4 * (2 * i + Jc) + 2 * m + N] = J * v;
        }
}

void Q8::shape(double xi, double eta, double N[8], double dNdxi[8], double dNdeta[8]) {
  for (int a = 0; a < 4; ++a) { // corners: 1/4 (1+xi xa)(1+eta ea)(xi xa + eta ea - 1)
    const double xa = kXi[a], ea = kEta[a];
    const double p = 1.0 + xi * xa, q = 1.0 + eta * ea, r = xi * xa + eta * ea - 1.0;
    N[a] = 0.25 * p * q * r;
    dNdxi[a] = 0.25 * xa * q * (r + p);
    dNdeta[a] = 0.25 * ea * p * (r + q);
  }
  for (int a = 4; a < 8; ++a) {
    const double xa = kXi[a], ea = kEta[a];
    if (xa == 0.0) { // 1/2 (1 - xi^2)(1 + eta ea)
      N[a] = 0.5 * (1.0 - xi * xi) * (1.0 + eta * ea);
      dNdxi[a] = -xi * (1.0 + eta * ea);
      dNdeta[a] = 0.5 * ea * (1.0 - xi * xi);
    } else { // 1/2 (1 + xi xa)(1 - eta^2)
      N[a] = 0.5 * (1.0 + xi * xa) * (1.0 - eta * eta);
      dNdxi[a] = 0.5 * xa * (1.0 - eta * eta);
      dNdeta[a] = -eta * (1.0 + xi * xa);
    }
  }
}

void Line3::shape(double s, double N[3], double dNds[3]) {
  N[0] = 0.5 * s * (s - 1.0);
  N[1] = 0.5 * s * (s + 1.0);
  N[2] = 1.0 - s * s;
  dNds[0] = s - 0.5;
  dNds[1] = s + 0.5;
  dNds[2] = -2.0 * s;
}

double Gauss2x2::xi(int g) {
  const double a = 1.0 / std::sqrt(3.0);
  return (g % 2 == 0) ? -a : a;
}
double Gauss2x2::eta(int g) {
  const double a = 1.0 / std::sqrt(3.0);
  return (g / 2 == 0) ? -a : a;
}

void principal(const double s[4], double& v1, double& v2, double& angle1) {
  const double sxx = s[0], syy = s[3], sxy = 0.5 * (s[1] + s[2]);
  const double c = 0.5 * (sxx + syy);
  const double r = std::hypot(0.5 * (sxx - syy), sxy);
  v1 = c + r;
  v2 = c - r;
  angle1 = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
}

} // namespace femxdem::fem
