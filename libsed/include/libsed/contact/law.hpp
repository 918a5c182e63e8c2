#pragma once
// A contact law composed of parts (parts.hpp): normal spring, normal dashpot, tangential spring
// with Coulomb cap, optional rolling resistance. The hot loop is templated on the composed type,
// so no virtual call happens per contact.
//
// Conventions for one contact between grain i and partner j (another grain or a wall):
//   n      unit normal from the centre of i towards j (towards the wall for a wall contact),
//   delta  overlap r_i + r_j - |r_j - r_i| (r_i - distance to the plane for a wall), > 0 in contact,
//   vc     velocity of i's contact point relative to j's: v_i - v_j + (r_i w_i + r_j w_j) x n,
//          so d(delta)/dt = vc . n,
//   wrel   w_i - w_j.
// Outputs: force on i (the force on j is its opposite), n x F_t (torque on i is r_i n x F_t and on
// j is r_j n x F_t), and the rolling torque on i (on j its opposite).
// The normal force is F_n = F_el(delta) + gamma_n d(delta)/dt, not clipped at zero (like LAMMPS
// pair gran/hooke): this matches the analytic spring-dashpot solution; the Coulomb cap uses max(F_n, 0).
#include <algorithm>
#include <cmath>

#include "libsed/contact/parts.hpp"
#include "libsed/contact/vec3.hpp"

namespace sed::contact {

struct ContactOutput {
  V3 force_i{0, 0, 0};
  V3 n_cross_ft{0, 0, 0};
  V3 rolling_torque_i{0, 0, 0};
};

template <class Normal, class Damping, class Tangential, class Rolling>
struct Law {
  Normal normal;
  Damping damping;
  Tangential tangential;
  Rolling rolling;
  double friction = 0.5;                  ///< Coulomb mu [-]
  double tangential_damping_ratio = 0.0;  ///< gamma_t / gamma_n [-]

  static constexpr bool has_rolling = Rolling::enabled;

  /// Evaluates one contact; in_contact == false returns zero loads and resets the history.
  /// Branch-free, so loops over pairs vectorise.
  inline void evaluate(bool in_contact, double delta_raw, V3 n, V3 vc, V3 wrel, double r_eff, double m_eff,
                       double dt, V3& xi_t, V3& xi_r, ContactOutput& out) const {
    const double delta = std::max(delta_raw, 0.0);
    const double k_n = normal.stiffness(delta, r_eff);
    const double gamma_n = damping.coefficient(k_n, m_eff);
    const double vn = dot(vc, n);
    const double fn = normal.force(delta, r_eff) + gamma_n * vn;
    const V3 vt = vc - vn * n;

    // Tangential spring: rotate the history into the current tangent plane, keeping its length.
    const double k_t = std::max(tangential.stiffness(delta, r_eff), 1e-300);
    const double gamma_t = tangential_damping_ratio * gamma_n;
    V3 xi = rotate_into_plane(xi_t, n);
    xi = xi + dt * vt;
    V3 ft = (-k_t) * xi - gamma_t * vt;
    const double ft2 = dot(ft, ft);
    const double ft_max = friction * std::max(fn, 0.0);
    const bool slip = ft2 > ft_max * ft_max;
    const double scale = slip ? ft_max / std::sqrt(ft2) : 1.0;
    ft = scale * ft;
    const V3 xi_slip = (-1.0 / k_t) * (ft + gamma_t * vt);
    xi = slip ? xi_slip : xi;

    const V3 f = (-fn) * n + ft;
    out.force_i = in_contact ? f : V3{0, 0, 0};
    const V3 nxf = cross(n, ft);
    out.n_cross_ft = in_contact ? nxf : V3{0, 0, 0};
    xi_t = in_contact ? xi : V3{0, 0, 0};

    if constexpr (Rolling::enabled) {
      const V3 vr = r_eff * cross(wrel, n);
      const double k_r = std::max(rolling.stiffness(k_n), 1e-300);
      V3 xr = rotate_into_plane(xi_r, n);
      xr = xr + dt * vr;
      V3 fr = (-k_r) * xr - rolling.damping * vr;
      const double fr2 = dot(fr, fr);
      const double fr_max = rolling.mu * std::max(fn, 0.0);
      const bool rslip = fr2 > fr_max * fr_max;
      const double rscale = rslip ? fr_max / std::sqrt(fr2) : 1.0;
      fr = rscale * fr;
      const V3 xr_slip = (-1.0 / k_r) * (fr + rolling.damping * vr);
      xr = rslip ? xr_slip : xr;
      const V3 tr = r_eff * cross(n, fr);
      out.rolling_torque_i = in_contact ? tr : V3{0, 0, 0};
      xi_r = in_contact ? xr : V3{0, 0, 0};
    } else {
      (void)wrel;
      (void)xi_r;
    }
  }

  /// Elastic energy stored in the normal spring [m g d] (tangential springs are not counted).
  double normal_energy(double delta, double r_eff) const {
    return delta > 0 ? normal.energy(delta, r_eff) : 0.0;
  }

  static inline V3 rotate_into_plane(V3 xi, V3 n) {
    const double len2 = dot(xi, xi);
    const V3 p = xi - dot(xi, n) * n;
    const double p2 = dot(p, p);
    const double s = p2 > 0.0 ? std::sqrt(len2 / std::max(p2, 1e-300)) : 0.0;
    return s * p;
  }
};

}  // namespace sed::contact
