#pragma once
// String-keyed registry of contact laws: contact::make(options) and contact::names().
//   "linear"        the paper's spring-dashpot (Duran et al. 2012): LinearSpring + dashpot
//                   (coefficient or restitution) + LinearTangential + Coulomb.
//   "hertz-mindlin" HertzSpring + dashpot + MindlinTangential + Coulomb.
// Either takes the rolling-resistance part when rolling_friction > 0.
// Adding a law: its parts in parts.hpp (or a new header), one alias in ContactModel and one line
// in the table in contact_registry.cpp.
#include <cmath>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "libsed/contact/law.hpp"

namespace sed::contact {

struct ContactOptions {
  std::string law = "linear";  ///< a name from contact::names()
  // --- linear
  double normal_stiffness = 5000.0;  ///< k_n [m g/d] (Duran et al. 2012), allowed > 0; a scene refuses one too soft for its impacts
  // --- hertz-mindlin
  double young_modulus = 2e5;  ///< E [m g/d^2]; softened (real quartz sand is ~1e10 here), allowed > 0
  double poisson_ratio = 0.3;  ///< [-], allowed (-1, 0.5)
  /// Impact speed [sqrt(g d)] at which the Hertz contact time is evaluated for the default time step, allowed > 0.
  double reference_velocity = 10.0;
  // --- both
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
  void validate() const;
};

using LinearConst = Law<LinearSpring, ConstantDamping, LinearTangential, NoRolling>;
using LinearRest = Law<LinearSpring, RestitutionDamping, LinearTangential, NoRolling>;
using LinearConstRoll = Law<LinearSpring, ConstantDamping, LinearTangential, ElasticPlasticRolling>;
using LinearRestRoll = Law<LinearSpring, RestitutionDamping, LinearTangential, ElasticPlasticRolling>;
using HertzConst = Law<HertzSpring, ConstantDamping, MindlinTangential, NoRolling>;
using HertzRest = Law<HertzSpring, RestitutionDamping, MindlinTangential, NoRolling>;
using HertzConstRoll = Law<HertzSpring, ConstantDamping, MindlinTangential, ElasticPlasticRolling>;
using HertzRestRoll = Law<HertzSpring, RestitutionDamping, MindlinTangential, ElasticPlasticRolling>;

/// The chosen law; simulation code std::visit's it once per step, never per contact.
using ContactModel = std::variant<LinearConst, LinearRest, LinearConstRoll, LinearRestRoll, HertzConst,
                                  HertzRest, HertzConstRoll, HertzRestRoll>;

std::vector<std::string> names();
/// Validates the options and builds the law; an unknown name lists the valid ones.
ContactModel make(const ContactOptions& options);

/// Duration of a binary head-on contact of a free grain of diameter d_i (mass d_i^3) with a free
/// grain of diameter d_j, or with a fixed partner (infinite mass) of diameter d_j [sqrt(d/g)]:
/// linear: pi / sqrt(k/m* - (gamma/(2 m*))^2) (throws ParameterError if overdamped);
/// Hertz: 2.943 delta_max / v at the reference velocity (undamped).
double binary_contact_time(const ContactOptions& options, double d_i, double d_j, bool fixed_partner = false);
/// Largest stable velocity-Verlet step for the stiffest binary contact between two grains of
/// diameter d_min: 2/omega (sqrt(1 + zeta^2) - zeta) for the damped normal mode, 2/omega for the
/// tangential (with rotation) and rolling modes [sqrt(d/g)].
double stability_time_step(const ContactOptions& options, double d_min);
/// Largest overlap [d] of an undamped head-on impact of two free grains of diameter d at relative
/// speed v [sqrt(g d)]: v sqrt(m*/k_n) (linear), (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) (Hertz).
double impact_overlap(const ContactOptions& options, double d, double v);

}  // namespace sed::contact
