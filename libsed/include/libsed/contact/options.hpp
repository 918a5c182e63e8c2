#pragma once
// The options of every contact law, in reduced units (mass m of a grain of diameter d, g, d).
// A law reads the fields it needs; all of them are validated whichever law is chosen.
#include <cmath>
#include <limits>
#include <string>

namespace sed::contact {

struct ContactOptions {
  std::string law = "linear";  ///< a name from contact::names()
  // --- linear
  double normal_stiffness = 5000.0;  ///< k_n [m g/d] (Duran et al. 2012), allowed > 0; a scene refuses one too soft for its impacts
  // --- Hertz laws
  double young_modulus = 2e5;  ///< E [m g/d^2]; softened (real quartz sand is ~1e10 here), allowed > 0
  double poisson_ratio = 0.3;  ///< [-], allowed (-1, 0.5)
  /// Impact speed [sqrt(g d)] at which the Hertz contact time is evaluated for the default time step, allowed > 0.
  double reference_velocity = 10.0;
  // --- all
  /// gamma_n [m sqrt(g/d)] (Duran et al. 2012: 4.7); used when restitution is not set; allowed >= 0.
  double normal_damping = 4.7;
  /// Normal restitution coefficient in (0, 1]; when set (not NaN) it replaces normal_damping.
  double restitution = std::numeric_limits<double>::quiet_NaN();
  double tangential_stiffness_ratio = 2.0 / 7.0;  ///< k_t / k_n for "linear" [-], allowed (0, 10]
  double friction = 0.5;                          ///< Coulomb mu [-], allowed >= 0
  double tangential_damping_ratio = 0.0;          ///< gamma_t / gamma_n [-], allowed >= 0
  double rolling_friction = 0.0;                  ///< mu_r [-], allowed >= 0; 0 disables the rolling part
  double rolling_damping = 0.0;                   ///< gamma_r [m sqrt(g/d)], allowed >= 0

  bool uses_restitution() const { return !std::isnan(restitution); }
  /// Checks every field and the law's name (an unknown one lists contact::names()).
  void validate() const;
};

}  // namespace sed::contact
