#pragma once
// "hertz-kuwabara-kono": a Hertz spring with the viscoelastic damping of Kuwabara & Kono (1987)
// and Brilliantov et al. (1996),
//   F_n = (4/3) E* sqrt(R*) (delta^{3/2} + (3/2) A delta^{1/2} d(delta)/dt)
//       = F_Hertz(delta) + A k_n(delta) d(delta)/dt,   k_n = dF_Hertz/d(delta),
// Mindlin's tangential spring and Coulomb friction, rolling resistance when rolling_friction > 0.
// Unlike Tsuji's dashpot ("hertz-mindlin" with a restitution), the restitution then falls with the
// impact speed, 1 - e ~ v^{1/5} for weak dissipation, as measured for real grains. The material
// constant A [sqrt(d/g)] is set from contact.restitution, the restitution of two mean grains
// meeting head-on at contact.reference_velocity, by integrating that collision.
#include <cmath>
#include <variant>

#include "libsed/contact/hertz_mindlin.hpp"
#include "libsed/contact/model.hpp"
#include "libsed/error.hpp"

namespace sed::contact {

/// Damping part gamma_n = A k_n(delta) (the Kuwabara-Kono dissipative force A k_n d(delta)/dt).
struct ViscoelasticDamping {
  double dissipation_time = 0.0;  ///< A [sqrt(d/g)], >= 0
  double coefficient(double stiffness, double /*m_eff*/) const { return dissipation_time * stiffness; }
};

struct HertzKuwabaraKonoModel {
  static constexpr const char* name = "hertz-kuwabara-kono";
  using Laws = std::variant<Law<HertzSpring, ViscoelasticDamping, MindlinTangential, NoRolling>,
                            Law<HertzSpring, ViscoelasticDamping, MindlinTangential, ElasticPlasticRolling>>;

  /// A head-on collision of pair p at speed v with dissipation time A: m* delta'' = -F_n, from
  /// delta = 0 until the grains part (RK4, 4000 steps per undamped contact time).
  struct Collision {
    double restitution, duration;
  };
  static Collision collide(const ContactOptions& o, const Pair& p, double v, double A) {
    const HertzSpring h = HertzMindlinModel::spring(o);
    const double t_hertz = 2.0 * hertz_time_constant() * h.max_overlap(p.m_eff, p.r_eff, v) / v;
    const double dt = t_hertz / 4000.0;
    auto accel = [&](double delta, double rate) {
      const double d = delta > 0.0 ? delta : 0.0;
      return -(h.force(d, p.r_eff) + A * h.stiffness(d, p.r_eff) * rate) / p.m_eff;
    };
    double delta = 0.0, rate = v, t = 0.0;
    while (t < 20.0 * t_hertz) {
      const double k1x = rate, k1v = accel(delta, rate);
      const double k2x = rate + 0.5 * dt * k1v, k2v = accel(delta + 0.5 * dt * k1x, k2x);
      const double k3x = rate + 0.5 * dt * k2v, k3v = accel(delta + 0.5 * dt * k2x, k3x);
      const double k4x = rate + dt * k3v, k4v = accel(delta + dt * k3x, k4x);
      const double next = delta + dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
      const double next_rate = rate + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      if (next <= 0.0 && t > 0.0) {  // parted: interpolate the crossing
        const double f = delta / (delta - next);
        return {-(rate + f * (next_rate - rate)) / v, t + f * dt};
      }
      delta = next, rate = next_rate, t += dt;
    }
    return {0.0, t};  // no rebound within 20 Hertz times: treated as sticking
  }

  /// A such that two mean grains meeting at reference_velocity rebound with `restitution`
  /// (bisection; e falls monotonically with A).
  static double dissipation_time(const ContactOptions& o) {
    if (!o.uses_restitution())
      throw ParameterError("contact.restitution is not set: the hertz-kuwabara-kono law needs it (the restitution of"
                           " two mean grains meeting head-on at contact.reference_velocity = " +
                           std::to_string(o.reference_velocity) + " sqrt(g d)), allowed (0, 1]");
    const Pair p = Pair::of(1.0, 1.0);
    const double v = o.reference_velocity;
    const double t_hertz = contact_time_undamped(o, p, v);
    double lo = 0.0, hi = t_hertz;
    while (collide(o, p, v, hi).restitution > o.restitution) hi *= 2.0;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      (collide(o, p, v, mid).restitution > o.restitution ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

  static Laws make(const ContactOptions& o) {
    Law<HertzSpring, ViscoelasticDamping, MindlinTangential, NoRolling> law;
    law.normal = HertzMindlinModel::spring(o);
    law.damping.dissipation_time = dissipation_time(o);
    law.tangential.g_eff = mindlin_effective_shear_modulus(o);
    return with_rolling<HertzSpring, ViscoelasticDamping, MindlinTangential, Laws>(o, law);
  }

  static double contact_time_undamped(const ContactOptions& o, const Pair& p, double v) {
    return 2.0 * hertz_time_constant() * max_overlap(o, p, v) / v;
  }
  /// The damped collision at reference_velocity.
  static double contact_time(const ContactOptions& o, const Pair& p) {
    return collide(o, p, o.reference_velocity, dissipation_time(o)).duration;
  }
  /// The undamped Hertz overlap (an upper bound).
  static double max_overlap(const ContactOptions& o, const Pair& p, double v) {
    return HertzMindlinModel::max_overlap(o, p, v);
  }
  static ImpactStiffness impact_stiffness(const ContactOptions& o, const Pair& p) {
    ImpactStiffness k = HertzMindlinModel::impact_stiffness(o, p);
    k.damping_ratio = 0.5 * dissipation_time(o) * std::sqrt(k.normal / p.m_eff);  // A k / (2 sqrt(k m*))
    return k;
  }
  static StiffnessKnob stiffness_knob(const ContactOptions& o) { return HertzMindlinModel::stiffness_knob(o); }
};

}  // namespace sed::contact
