#pragma once
// "hertz-mindlin": a Hertz normal spring (Johnson 1985) with E* = E / (2 (1 - nu^2)), a dashpot
// (gamma_n, or from a restitution coefficient as in Tsuji et al. 1992: gamma_n = 2 sqrt(5/6)
// beta(e) sqrt(k_n(delta) m*), so e is nearly independent of the impact speed), Mindlin's no-slip
// tangential spring with G* = G / (2 (2 - nu)), G = E / (2 (1 + nu)), capped by Coulomb friction,
// and rolling resistance when rolling_friction > 0. The time step is set at the impact speed
// reference_velocity.
#include <cmath>

#include "libsed/contact/model.hpp"

namespace sed::contact {

/// E* of two grains of one material, E / (2 (1 - nu^2)) [m g/d^2].
inline double hertz_effective_modulus(const ContactOptions& o) {
  return o.young_modulus / (2.0 * (1.0 - o.poisson_ratio * o.poisson_ratio));
}
/// G* of two grains of one material, G / (2 (2 - nu)) with G = E / (2 (1 + nu)) [m g/d^2].
inline double mindlin_effective_shear_modulus(const ContactOptions& o) {
  return o.young_modulus / (2.0 * (1.0 + o.poisson_ratio)) / (2.0 * (2.0 - o.poisson_ratio));
}

struct HertzMindlinModel {
  static constexpr const char* name = "hertz-mindlin";
  using Laws = DashpotLaws<HertzSpring, MindlinTangential>;

  static HertzSpring spring(const ContactOptions& o) {
    HertzSpring h;
    h.e_eff = hertz_effective_modulus(o);
    return h;
  }

  static Laws make(const ContactOptions& o) {
    MindlinTangential tangential;
    tangential.g_eff = mindlin_effective_shear_modulus(o);
    return compose_dashpot(o, spring(o), tangential, std::sqrt(5.0 / 6.0));
  }

  /// The undamped Hertz impact at reference_velocity: 2.943 delta_max / v.
  static double contact_time(const ContactOptions& o, const Pair& p) {
    const double dmax = spring(o).max_overlap(p.m_eff, p.r_eff, o.reference_velocity);
    return 2.0 * hertz_time_constant() * dmax / o.reference_velocity;
  }

  /// (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
  static double max_overlap(const ContactOptions& o, const Pair& p, double v) {
    return spring(o).max_overlap(p.m_eff, p.r_eff, v);
  }

  static ImpactStiffness impact_stiffness(const ContactOptions& o, const Pair& p) {
    const HertzSpring h = spring(o);
    const double dmax = h.max_overlap(p.m_eff, p.r_eff, o.reference_velocity);
    const double k_n = h.stiffness(dmax, p.r_eff);
    MindlinTangential t;
    t.g_eff = mindlin_effective_shear_modulus(o);
    const double zeta = o.uses_restitution() ? RestitutionDamping::beta(o.restitution) * std::sqrt(5.0 / 6.0)
                                             : o.normal_damping / (2.0 * std::sqrt(k_n * p.m_eff));
    return {k_n, t.stiffness(dmax, p.r_eff), zeta};
  }

  static StiffnessKnob stiffness_knob(const ContactOptions& o) {
    return {"contact.young_modulus", o.young_modulus, 2.5};
  }
};

}  // namespace sed::contact
