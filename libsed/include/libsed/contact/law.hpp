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

  /// Evaluates one contact; touching == 0 returns zero loads and resets the history (touching is
  /// 1 or 0). Written on scalars, branch-free, so that loops over pairs vectorise.
  /// Inputs: overlap delta_raw, unit normal n, contact-point relative velocity vc, relative angular
  /// velocity wr, R*, m*, dt (history advance). In/out: tangential (xt) and rolling (xr) springs.
  /// Outputs: force on i (f), n x F_t (nf), rolling torque on i (rt).
  [[gnu::always_inline]] inline void evaluate(double touching, double delta_raw, double nx, double ny, double nz, double vcx, double vcy,
                       double vcz, double wrx, double wry, double wrz, double r_eff, double m_eff, double dt,
                       double& xtx, double& xty, double& xtz, double& xrx, double& xry, double& xrz, double& fx,
                       double& fy, double& fz, double& nfx, double& nfy, double& nfz, double& rtx, double& rty,
                       double& rtz) const {
    const double delta = delta_raw > 0.0 ? delta_raw : 0.0;
    const double k_n = normal.stiffness(delta, r_eff);
    const double gamma_n = damping.coefficient(k_n, m_eff);
    const double vn = vcx * nx + vcy * ny + vcz * nz;
    const double fn = normal.force(delta, r_eff) + gamma_n * vn;
    const double fn_pos = fn > 0.0 ? fn : 0.0;
    const double vtx = vcx - vn * nx, vty = vcy - vn * ny, vtz = vcz - vn * nz;

    // Tangential spring: rotate the history into the current tangent plane, add the tangential
    // displacement of this step, cap by Coulomb.
    const double kt_raw = tangential.stiffness(delta, r_eff);
    const double k_t = kt_raw > 1e-300 ? kt_raw : 1e-300;
    const double gamma_t = tangential_damping_ratio * gamma_n;
    double ax = xtx, ay = xty, az = xtz, ftx, fty, ftz;
    capped_spring(ax, ay, az, nx, ny, nz, vtx, vty, vtz, k_t, gamma_t, friction * fn_pos, dt, ftx, fty, ftz);

    const double m = touching;
    fx = m * (ftx - fn * nx);
    fy = m * (fty - fn * ny);
    fz = m * (ftz - fn * nz);
    nfx = m * (ny * ftz - nz * fty);
    nfy = m * (nz * ftx - nx * ftz);
    nfz = m * (nx * fty - ny * ftx);
    xtx = m * ax;
    xty = m * ay;
    xtz = m * az;

    if constexpr (Rolling::enabled) {
      // Rolling displacement rate R* (w_i - w_j) x n, spring capped at mu_r F_n.
      const double vrx = r_eff * (wry * nz - wrz * ny), vry = r_eff * (wrz * nx - wrx * nz),
                   vrz = r_eff * (wrx * ny - wry * nx);
      const double kr_raw = rolling.stiffness(k_n);
      const double k_r = kr_raw > 1e-300 ? kr_raw : 1e-300;
      double bx = xrx, by = xry, bz = xrz, frx, fry, frz;
      capped_spring(bx, by, bz, nx, ny, nz, vrx, vry, vrz, k_r, rolling.damping, rolling.mu * fn_pos, dt, frx, fry,
                    frz);
      rtx = m * r_eff * (ny * frz - nz * fry);
      rty = m * r_eff * (nz * frx - nx * frz);
      rtz = m * r_eff * (nx * fry - ny * frx);
      xrx = m * bx;
      xry = m * by;
      xrz = m * bz;
    } else {
      (void)wrx, (void)wry, (void)wrz;
      rtx = rty = rtz = 0.0;
    }
  }

  /// The same on vectors (walls, tests).
  inline void evaluate(bool in_contact, double delta_raw, V3 n, V3 vc, V3 wrel, double r_eff, double m_eff,
                       double dt, V3& xi_t, V3& xi_r, ContactOutput& out) const {
    evaluate(in_contact ? 1.0 : 0.0, delta_raw, n.x, n.y, n.z, vc.x, vc.y, vc.z, wrel.x, wrel.y, wrel.z, r_eff, m_eff,
             dt, xi_t.x, xi_t.y, xi_t.z, xi_r.x, xi_r.y, xi_r.z, out.force_i.x, out.force_i.y, out.force_i.z,
             out.n_cross_ft.x, out.n_cross_ft.y, out.n_cross_ft.z, out.rolling_torque_i.x, out.rolling_torque_i.y,
             out.rolling_torque_i.z);
  }

  /// Elastic energy stored in the normal spring [m g d] (tangential springs are not counted).
  double normal_energy(double delta, double r_eff) const {
    return delta > 0 ? normal.energy(delta, r_eff) : 0.0;
  }

  /// A spring k on an accumulated displacement a (kept in the plane normal to n) plus a dashpot g
  /// on the rate v, its force f capped in magnitude at `cap` (Coulomb for sliding, mu_r F_n for
  /// rolling): a advances by dt v; on slip, a is reset to the displacement the capped force implies.
  static inline void capped_spring(double& ax, double& ay, double& az, double nx, double ny, double nz, double vx,
                                   double vy, double vz, double k, double g, double cap, double dt, double& fx,
                                   double& fy, double& fz) {
    rotate_into_plane(ax, ay, az, nx, ny, nz);
    ax += dt * vx;
    ay += dt * vy;
    az += dt * vz;
    fx = -k * ax - g * vx;
    fy = -k * ay - g * vy;
    fz = -k * az - g * vz;
    const double f2 = fx * fx + fy * fy + fz * fz;
    const bool slip = f2 > cap * cap;
    const double scale = slip ? cap / std::sqrt(f2) : 1.0;
    fx *= scale;
    fy *= scale;
    fz *= scale;
    const double inv_k = 1.0 / k;
    ax = slip ? -(fx + g * vx) * inv_k : ax;
    ay = slip ? -(fy + g * vy) * inv_k : ay;
    az = slip ? -(fz + g * vz) * inv_k : az;
  }

  /// Projects (x, y, z) onto the plane normal to n (as LAMMPS' gran/hooke/history). The spring
  /// keeps its length to O(theta^2) per step, theta the rotation of n during the step, so a
  /// rescale (a square root and a division per contact) would buy nothing at stable steps.
  static inline void rotate_into_plane(double& x, double& y, double& z, double nx, double ny, double nz) {
    const double dn = x * nx + y * ny + z * nz;
    x -= dn * nx;
    y -= dn * ny;
    z -= dn * nz;
  }
};

}  // namespace sed::contact
