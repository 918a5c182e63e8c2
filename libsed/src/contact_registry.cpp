#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "libsed/contact/registry.hpp"
#include "libsed/error.hpp"

namespace sed::contact {

namespace {

double e_eff(const ContactOptions& o) { return o.young_modulus / (2.0 * (1.0 - o.poisson_ratio * o.poisson_ratio)); }
double g_eff(const ContactOptions& o) {
  const double g = o.young_modulus / (2.0 * (1.0 + o.poisson_ratio));
  return g / (2.0 * (2.0 - o.poisson_ratio));
}

template <class Normal, class Tangential, class Rolling>
ContactModel compose(const ContactOptions& o, Normal normal, double restitution_factor_scale, Tangential tangential,
                     Rolling rolling) {
  auto finish = [&](auto law) -> ContactModel {
    law.normal = normal;
    law.tangential = tangential;
    law.rolling = rolling;
    law.friction = o.friction;
    law.tangential_damping_ratio = o.tangential_damping_ratio;
    return law;
  };
  if (o.uses_restitution()) {
    Law<Normal, RestitutionDamping, Tangential, Rolling> law;
    law.damping.factor = restitution_factor_scale * 2.0 * RestitutionDamping::beta(o.restitution);
    return finish(law);
  }
  Law<Normal, ConstantDamping, Tangential, Rolling> law;
  law.damping.gamma = o.normal_damping;
  return finish(law);
}

template <class Normal, class Tangential>
ContactModel with_rolling(const ContactOptions& o, Normal normal, double scale, Tangential tangential) {
  if (o.rolling_friction > 0.0) {
    ElasticPlasticRolling r;
    r.mu = o.rolling_friction;
    r.damping = o.rolling_damping;
    return compose(o, normal, scale, tangential, r);
  }
  return compose(o, normal, scale, tangential, NoRolling{});
}

ContactModel make_linear(const ContactOptions& o) {
  LinearSpring n;
  n.k = o.normal_stiffness;
  LinearTangential t;
  t.k = o.tangential_stiffness_ratio * o.normal_stiffness;
  return with_rolling(o, n, 1.0, t);
}

ContactModel make_hertz_mindlin(const ContactOptions& o) {
  HertzSpring n;
  n.e_eff = e_eff(o);
  MindlinTangential t;
  t.g_eff = g_eff(o);
  return with_rolling(o, n, std::sqrt(5.0 / 6.0), t);
}

// The registry: one line per law.
const std::map<std::string, std::function<ContactModel(const ContactOptions&)>>& table() {
  static const std::map<std::string, std::function<ContactModel(const ContactOptions&)>> t = {
      {"linear", make_linear},
      {"hertz-mindlin", make_hertz_mindlin},
  };
  return t;
}

struct PairMass {
  double m_eff, r_eff, inv_m_sum;
};
PairMass pair_mass(double d_i, double d_j, bool fixed_partner) {
  const double mi = d_i * d_i * d_i, mj = d_j * d_j * d_j;
  const double ri = 0.5 * d_i, rj = 0.5 * d_j;
  PairMass p;
  p.m_eff = fixed_partner ? mi : mi * mj / (mi + mj);
  p.inv_m_sum = fixed_partner ? 1.0 / mi : 1.0 / mi + 1.0 / mj;
  p.r_eff = ri * rj / (ri + rj);
  return p;
}

// Hertz: integral_0^1 dx / sqrt(1 - x^{5/2}) = (2/5) B(2/5, 1/2).
double hertz_time_constant() { return 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9); }

}  // namespace

std::vector<std::string> names() {
  std::vector<std::string> n;
  for (const auto& [k, v] : table()) n.push_back(k);
  return n;
}

void ContactOptions::validate() const {
  if (!table().count(law)) throw unknown_name_error("contact.law", law, names());
  check_positive("contact.normal_stiffness", normal_stiffness, "m g/d");
  check_positive("contact.young_modulus", young_modulus, "m g/d^2");
  check_range("contact.poisson_ratio", poisson_ratio, -1.0, 0.5, false, false);
  check_positive("contact.reference_velocity", reference_velocity, "sqrt(g d)");
  check_non_negative("contact.normal_damping", normal_damping, "m sqrt(g/d)");
  if (uses_restitution()) check_range("contact.restitution", restitution, 0.0, 1.0, false, true);
  check_range("contact.tangential_stiffness_ratio", tangential_stiffness_ratio, 0.0, 10.0, false, true);
  check_non_negative("contact.friction", friction);
  check_non_negative("contact.tangential_damping_ratio", tangential_damping_ratio);
  check_non_negative("contact.rolling_friction", rolling_friction);
  check_non_negative("contact.rolling_damping", rolling_damping, "m sqrt(g/d)");
}

ContactModel make(const ContactOptions& options) {
  options.validate();
  return table().at(options.law)(options);
}

double binary_contact_time(const ContactOptions& o, double d_i, double d_j, bool fixed_partner) {
  o.validate();
  check_positive("d_i", d_i, "d");
  check_positive("d_j", d_j, "d");
  const PairMass p = pair_mass(d_i, d_j, fixed_partner);
  if (o.law == "linear") {
    const double w0 = std::sqrt(o.normal_stiffness / p.m_eff);
    const double eta = o.uses_restitution() ? RestitutionDamping::beta(o.restitution) * w0
                                            : o.normal_damping / (2.0 * p.m_eff);
    if (eta >= w0) {
      std::ostringstream m;
      m << "contact.normal_damping = " << o.normal_damping << " overdamps a contact between grains of diameter "
        << d_i << " and " << d_j << ": must be < 2 sqrt(k_n m*) = " << 2.0 * std::sqrt(o.normal_stiffness * p.m_eff)
        << " (m sqrt(g/d))";
      throw ParameterError(m.str());
    }
    return pi / std::sqrt(w0 * w0 - eta * eta);
  }
  HertzSpring h;
  h.e_eff = e_eff(o);
  const double dmax = h.max_overlap(p.m_eff, p.r_eff, o.reference_velocity);
  return 2.0 * hertz_time_constant() * dmax / o.reference_velocity;
}

double impact_overlap(const ContactOptions& o, double d, double v) {
  o.validate();
  check_positive("d", d, "d");
  check_non_negative("v", v, "sqrt(g d)");
  const PairMass p = pair_mass(d, d, false);
  if (o.law == "linear") return v * std::sqrt(p.m_eff / o.normal_stiffness);
  HertzSpring h;
  h.e_eff = e_eff(o);
  return h.max_overlap(p.m_eff, p.r_eff, v);
}

double stability_time_step(const ContactOptions& o, double d_min) {
  o.validate();
  check_positive("d_min", d_min, "d");
  const PairMass p = pair_mass(d_min, d_min, false);
  double k_n, k_t;
  if (o.law == "linear") {
    k_n = o.normal_stiffness;
    k_t = o.tangential_stiffness_ratio * o.normal_stiffness;
  } else {
    HertzSpring h;
    h.e_eff = e_eff(o);
    const double dmax = h.max_overlap(p.m_eff, p.r_eff, o.reference_velocity);
    k_n = h.stiffness(dmax, p.r_eff);
    MindlinTangential t;
    t.g_eff = g_eff(o);
    k_t = t.stiffness(dmax, p.r_eff);
  }
  // Translation plus rotation of both grains about the contact: 1/m + r^2/I = 3.5/m per grain.
  const double w_n2 = k_n / p.m_eff;
  const double w_t2 = 3.5 * k_t * p.inv_m_sum;
  const double w_r2 = 2.25 * o.rolling_friction * o.rolling_friction * k_n * p.r_eff * p.r_eff * 2.5 * 4.0 /
                      (d_min * d_min) * p.inv_m_sum;
  // A dashpot lowers velocity Verlet's bound 2/omega by sqrt(1 + zeta^2) - zeta (zeta: damping ratio).
  const double w_n = std::sqrt(w_n2);
  const double zeta = o.uses_restitution() ? RestitutionDamping::beta(o.restitution) *
                                                 (o.law == "linear" ? 1.0 : std::sqrt(5.0 / 6.0))
                                           : o.normal_damping / (2.0 * std::sqrt(k_n * p.m_eff));
  const double normal_bound = 2.0 / w_n * (std::sqrt(1.0 + zeta * zeta) - zeta);
  return std::min(normal_bound, 2.0 / std::sqrt(std::max(w_t2, w_r2)));
}

}  // namespace sed::contact
