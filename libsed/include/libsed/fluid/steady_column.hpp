#pragma once
// The steady fluid column (paper's Sec. 2.2): given the fluid shear stress tau_f(z), integrate
//   du/dz = shear_rate(tau_f / rho_f, l, nu)   and, for "duran", dl/dz = closure(u, l)
// upward with SUNDIALS CVODE (BDF, dense Newton), from z_start to the requested heights.
//
// Start (the asymptotic solution, documented here): where the stress is carried by viscosity,
// u = (tau/rho) (z - z_wall) / nu. For "duran", l = 0 is a fixed point of dl/dz, so the start is
// the power law that Eq. 11 admits on that linear profile (PHYSICS.md):
//   l = a zeta^p,  p = (1 + gamma)/(1 - gamma),  a = (kappa / (p R_c^gamma))^(1/(1 - gamma)),
// in wall units zeta = (z - z_wall) u*/nu, l+ = l u*/nu (for gamma = 1/2: l+ = kappa^2 zeta^3/(9 R_c)).
// The length equation is integrated for ln l, which keeps the tiny start values resolved.
// SUNDIALS failures reach the caller as sed::SolverError with a sentence; no C++ exception ever
// crosses a SUNDIALS callback.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "libsed/fluid/closures.hpp"

namespace sed::fluid {

class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ColumnOptions {
  ClosureOptions closure;
  double rho = 1.0;          ///< rho_f [m/d^3 in reduced units]
  double nu = 1.0;           ///< kinematic viscosity
  double z_wall = 0.0;       ///< where u = 0 and l = 0 (the wall, or the bed's virtual origin)
  double z_start = 1e-3;     ///< first height above z_wall where the asymptotic start is applied
  double rtol = 1e-8;        ///< CVODE relative tolerance, allowed [1e-14, 1e-2]
  double atol = 1e-12;       ///< CVODE absolute tolerance, allowed (0, 1]
  long max_steps = 100000;   ///< CVODE internal steps per output, allowed >= 10
  void validate() const;
};

struct ColumnProfile {
  std::vector<double> z, u, l, dudz;
};

/// Solves the column for a shear-stress profile tau(z) (finite, nonzero at the start), returning u, l, du/dz at heights z
/// (increasing, all above z_wall + z_start).
ColumnProfile solve_steady_column(const ColumnOptions& options, const std::function<double(double)>& tau,
                                  const std::vector<double>& z);

}  // namespace sed::fluid

namespace sed::fluid {

/// The grains' drag on the fluid, linearised in u per height: F_x(z) = K(z) (u(z) - u_p(z)), with
/// K the drag conductance per unit volume [m g / (d^3 sqrt(g d))] and u_p the conductance-weighted
/// grain velocity [sqrt(g d)] (both from the coupling window).
struct LinearisedDrag {
  std::function<double(double)> conductance;     ///< K(z) >= 0
  std::function<double(double)> grain_velocity;  ///< u_p(z)
};

/// The steady column with the grains' drag treated implicitly (no relaxation factor needed):
///   du/dz = shear_rate(tau/rho, l, nu),  dtau/dz = K (u - u_p),  [dl/dz = duran closure],
/// u = 0 at z_wall (the bottom of the box, deep under the bed), tau(z_top) = rho u*^2. The
/// unknown stress at the start is found by bisection on its logarithm (tau(z_top) grows
/// monotonically with it); the start itself is the asymptotic solution described above.
/// Returns u, l, du/dz and, in `tau`, the fluid shear stress at the heights z.
struct CoupledColumnProfile : ColumnProfile {
  std::vector<double> tau;
  double tau_start = 0.0;
};
CoupledColumnProfile solve_coupled_column(const ColumnOptions& options, const LinearisedDrag& drag,
                                          double rho_ustar2, double z_top, const std::vector<double>& z);

}  // namespace sed::fluid
