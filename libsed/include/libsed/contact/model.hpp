#pragma once
// What a contact model provides to the registry (registry.hpp), and the helpers that compose its
// laws from parts (parts.hpp, law.hpp). A model is one struct:
//
//   struct MyModel {
//     static constexpr const char* name = "my-law";        // its registry name
//     using Laws = std::variant<Law<...>, ...>;              // the part combinations it builds
//     static Laws make(const ContactOptions&);               // the law for these options
//     // For the time step, the scenes' softness check and the docs' numbers, per binary contact
//     // of two grains (or a grain and a fixed one) described by `Pair`:
//     static double contact_time(const ContactOptions&, const Pair&);              // [sqrt(d/g)]
//     static double max_overlap(const ContactOptions&, const Pair&, double v);     // [d], undamped head-on at v
//     static ImpactStiffness impact_stiffness(const ContactOptions&, const Pair&); // at the reference impact
//     static StiffnessKnob stiffness_knob(const ContactOptions&);                  // what makes it stiffer
//   };
//
// The simulation runs a loop templated on each of the Laws (std::visit once per step), so a new
// model is as fast as the built-in ones.
#include <cmath>
#include <variant>

#include "libsed/contact/law.hpp"
#include "libsed/contact/options.hpp"

namespace sed::contact {

/// A binary contact: grain diameters d_i, d_j [d], masses d^3 [m], effective mass m* (m_i against
/// a fixed partner) and radius R* = r_i r_j / (r_i + r_j).
struct Pair {
  double d_i = 1, d_j = 1;
  bool fixed_partner = false;
  double m_eff = 0.5, r_eff = 0.25, inv_m_sum = 2.0;  ///< m* [m], R* [d], 1/m_i + 1/m_j (1/m_i if fixed) [1/m]
  static Pair of(double d_i, double d_j, bool fixed_partner = false) {
    const double mi = d_i * d_i * d_i, mj = d_j * d_j * d_j;
    Pair p;
    p.d_i = d_i, p.d_j = d_j, p.fixed_partner = fixed_partner;
    p.m_eff = fixed_partner ? mi : mi * mj / (mi + mj);
    p.inv_m_sum = fixed_partner ? 1.0 / mi : 1.0 / mi + 1.0 / mj;
    const double ri = 0.5 * d_i, rj = 0.5 * d_j;
    p.r_eff = ri * rj / (ri + rj);
    return p;
  }
};

/// The stiffest state of a binary impact at the model's reference speed, for the stability bound:
/// normal and tangential stiffness [m g/d] and the normal damping ratio gamma_n / (2 sqrt(k_n m*)).
struct ImpactStiffness {
  double normal = 0, tangential = 0, damping_ratio = 0;
};

/// The option that makes a model's contacts stiffer, for the advice when a scene's impacts would
/// overlap too much: the overlap scales as value^(-1/overlap_exponent).
struct StiffnessKnob {
  const char* field = "";
  double value = 0;
  double overlap_exponent = 2.0;
};

/// The four laws of one normal spring and tangential spring: a dashpot set by a coefficient
/// (ConstantDamping) or a restitution coefficient (RestitutionDamping), with or without rolling
/// resistance.
template <class Normal, class Tangential>
using DashpotLaws = std::variant<Law<Normal, ConstantDamping, Tangential, NoRolling>,
                                 Law<Normal, RestitutionDamping, Tangential, NoRolling>,
                                 Law<Normal, ConstantDamping, Tangential, ElasticPlasticRolling>,
                                 Law<Normal, RestitutionDamping, Tangential, ElasticPlasticRolling>>;

/// Rolling resistance from the options: none when rolling_friction is 0.
template <class Normal, class Damping, class Tangential, class Laws>
Laws with_rolling(const ContactOptions& o, Law<Normal, Damping, Tangential, NoRolling> law) {
  law.friction = o.friction;
  law.tangential_damping_ratio = o.tangential_damping_ratio;
  if (o.rolling_friction > 0.0) {
    Law<Normal, Damping, Tangential, ElasticPlasticRolling> rolling;
    rolling.normal = law.normal;
    rolling.damping = law.damping;
    rolling.tangential = law.tangential;
    rolling.friction = law.friction;
    rolling.tangential_damping_ratio = law.tangential_damping_ratio;
    rolling.rolling.mu = o.rolling_friction;
    rolling.rolling.damping = o.rolling_damping;
    return rolling;
  }
  return law;
}

/// A DashpotLaws law from its springs: gamma_n = normal_damping, or, with a restitution
/// coefficient, gamma_n = restitution_scale 2 beta(e) sqrt(k_n m*) (RestitutionDamping).
template <class Normal, class Tangential>
DashpotLaws<Normal, Tangential> compose_dashpot(const ContactOptions& o, Normal normal, Tangential tangential,
                                                double restitution_scale) {
  using Laws = DashpotLaws<Normal, Tangential>;
  if (o.uses_restitution()) {
    Law<Normal, RestitutionDamping, Tangential, NoRolling> law;
    law.normal = normal;
    law.tangential = tangential;
    law.damping.factor = restitution_scale * 2.0 * RestitutionDamping::beta(o.restitution);
    return with_rolling<Normal, RestitutionDamping, Tangential, Laws>(o, law);
  }
  Law<Normal, ConstantDamping, Tangential, NoRolling> law;
  law.normal = normal;
  law.tangential = tangential;
  law.damping.gamma = o.normal_damping;
  return with_rolling<Normal, ConstantDamping, Tangential, Laws>(o, law);
}

/// Hertz: integral_0^1 dx / sqrt(1 - x^{5/2}) = (2/5) B(2/5, 1/2); an undamped Hertz impact at
/// speed v lasts 2 hertz_time_constant() delta_max / v.
inline double hertz_time_constant() { return 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9); }

}  // namespace sed::contact
