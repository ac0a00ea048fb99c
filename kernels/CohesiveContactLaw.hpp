#pragma once
// The contact law of paper §3 (docs/design.md, "The REV and its contact law"), for one contact,
// with plain numbers in and out.
//
//   delta  = |branch| - (r_i + r_j): the apparent interpenetration, delta < 0 when the discs
//            overlap (paper Fig. 2b).
//   f_el   = -k_n delta >= 0 while in contact (compression positive);
//   f_n    = f_el + f_c, f_c < 0 constant, only on a contact flagged cohesive;
//   f_t   += k_t du_t (incremental), Coulomb |f_t| <= mu f_el: on the elastic part only,
//            so cohesion adds tensile strength but no friction.
// When a contact opens (delta > 0) both f_t and cohesion are lost for good: a later
// contact between the same pair starts with f_t = 0 and no cohesion, unless the caller is
// still preparing the sample (cohesion given to every contact, paper §4 / Fig. 5).
// bondBreaksOnSliding (off by default, never while preparing): a sliding contact loses its
// cohesion too, the reading of the paper's "separation" that spends bonds fastest
// (docs/validation.md measures it against the paper's peak).
#include <Kokkos_Core.hpp>

namespace femxdem::kernels {

template <class Real> struct ContactResult {
  Real fn = 0;           // total normal force f_el + f_c, compression positive
  Real ft = 0;           // tangential force (along t = e_z x n)
  bool touching = false; // delta <= 0
  bool cohesive = false; // flag after this step
  bool sliding = false;  // Coulomb cap active
};

template <class Real> struct CohesiveContactLaw {
  Real kn;                    // normal stiffness (force per length per overlap; 2D: a stress)
  Real kt;                    // tangential stiffness
  Real mu;                    // intergranular friction coefficient
  Real fc;                    // cohesive force, <= 0 (attractive)
  bool cohesionOnNewContacts; // preparation only: every touching contact becomes cohesive
  bool bondBreaksOnSliding = false;

  // delta: interpenetration now; dut: tangential relative displacement over the step;
  // ftPrev, cohesivePrev: the contact's history.
  KOKKOS_INLINE_FUNCTION ContactResult<Real> operator()(Real delta, Real dut, Real ftPrev,
                                                        bool cohesivePrev) const {
    ContactResult<Real> out;
    if (delta > Real(0)) return out; // open: no force, history and cohesion gone
    out.touching = true;
    out.cohesive = cohesivePrev || cohesionOnNewContacts;
    const Real fel = -kn * delta;
    const Real ftTrial = ftPrev + kt * dut;
    const Real cap = mu * fel;
    if (Kokkos::Experimental::fabs(ftTrial) > cap) {
      out.ft = ftTrial > Real(0) ? cap : -cap;
      out.sliding = true;
    } else {
      out.ft = ftTrial;
    }
    if (out.sliding && bondBreaksOnSliding && !cohesionOnNewContacts) out.cohesive = false;
    out.fn = fel + (out.cohesive ? fc : Real(0));
    return out;
  }
};

} // namespace femxdem::kernels
