#pragma once
// One contact of the frozen-contact elastic tangent (paper §1; docs/design.md, "Tangents of the
// REV"): the contact is a pair of linear springs, k_n along the normal n and k_t along t = e_z x n,
// whatever its state in the DEM (a sliding contact is a spring here too, the Coulomb cap is
// ignored; a cohesive contact does not open). The normal n and the lever arms are frozen at the
// current configuration: this is the material (spring) stiffness only; the geometric
// stiffness of the contact forces turning with the branch vector, O(f_n / (k_n d)) ~ the
// overlap over the diameter, is left out.
//
// Kinematics are those of the DEM step (batch/DemAdvanceKernel.hpp): the relative
// displacement of j's contact point with respect to i's is
//   D = u_j - u_i + dF L,     L = H0 ds (reference branch vector, ds the minimum image),
//   D_n = D.n,   D_t = D.t - r_i th_i - r_j th_j,
// with the lever arms r_i, r_j (disc radii, as in the DEM kernel's relative velocity).
// Energy E = k_n D_n^2 / 2 + k_t D_t^2 / 2; force increments (compression positive)
//   dfn = -k_n D_n,  dft = k_t D_t;
// generalised forces on j: (dfn n - dft t, r_j dft), on i: (-(dfn n - dft t), r_i dft).
#include <Kokkos_Core.hpp>

namespace femxdem::kernels {

template <class Real> struct SpringForces {
  Real fjx = 0, fjy = 0; // force on j (on i: the opposite)
  Real tqi = 0, tqj = 0; // torques on i and j
  Real dfn = 0, dft = 0; // normal and tangential force increments
};

template <class Real> struct FrozenContactSprings {
  Real kn, kt;

  // dx, dy: D without the rotations (u_j - u_i + affine part); thi, thj: rotations.
  KOKKOS_INLINE_FUNCTION SpringForces<Real> operator()(Real nx, Real ny, Real ri, Real rj, Real dx,
                                                       Real dy, Real thi, Real thj) const {
    const Real tx = -ny, ty = nx;
    const Real dn = dx * nx + dy * ny;
    const Real dt = dx * tx + dy * ty - ri * thi - rj * thj;
    SpringForces<Real> out;
    out.dfn = -kn * dn;
    out.dft = kt * dt;
    out.fjx = out.dfn * nx - out.dft * tx;
    out.fjy = out.dfn * ny - out.dft * ty;
    out.tqi = ri * out.dft;
    out.tqj = rj * out.dft;
    return out;
  }

  // Diagonal of the contact's stiffness on (u_x, u_y, th) of i (ri) or of j (rj): the
  // Jacobi preconditioner of the CG.
  KOKKOS_INLINE_FUNCTION void diagonal(Real nx, Real ny, Real r, Real& kxx, Real& kyy,
                                       Real& kthth) const {
    kxx = kn * nx * nx + kt * ny * ny;
    kyy = kn * ny * ny + kt * nx * nx;
    kthth = kt * r * r;
  }
};

} // namespace femxdem::kernels
