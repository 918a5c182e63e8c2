#include <algorithm>
#include <cmath>
#include <tuple>

#include "libsed/contact/registry.hpp"
#include "libsed/error.hpp"

namespace sed::contact {

namespace {

// Calls f(Model{}) for the model named options.law; false when none has that name.
template <class F>
bool with_model(const std::string& name, F&& f) {
  return std::apply([&](auto... model) { return ((name == decltype(model)::name ? (f(model), true) : false) || ...); },
                    ContactModels::models{});
}

template <class F>
auto dispatch(const ContactOptions& o, F&& f) {
  using Result = decltype(f(std::get<0>(ContactModels::models{})));
  Result result{};
  if (!with_model(o.law, [&](auto model) { result = f(model); })) throw unknown_name_error("contact.law", o.law, names());
  return result;
}

}  // namespace

std::vector<std::string> names() {
  std::vector<std::string> n;
  std::apply([&](auto... model) { (n.push_back(decltype(model)::name), ...); }, ContactModels::models{});
  std::sort(n.begin(), n.end());
  for (std::size_t k = 1; k < n.size(); ++k)
    if (n[k] == n[k - 1]) throw ParameterError("contact registry: two models are named \"" + n[k] + "\"");
  return n;
}

void ContactOptions::validate() const {
  if (!with_model(law, [](auto) {})) throw unknown_name_error("contact.law", law, names());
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
  return dispatch(options, [&](auto model) {
    return std::visit([](auto law) { return ContactModel(std::in_place_type<decltype(law)>, law); },
                      decltype(model)::make(options));
  });
}

double binary_contact_time(const ContactOptions& o, double d_i, double d_j, bool fixed_partner) {
  o.validate();
  check_positive("d_i", d_i, "d");
  check_positive("d_j", d_j, "d");
  const Pair p = Pair::of(d_i, d_j, fixed_partner);
  return dispatch(o, [&](auto model) { return decltype(model)::contact_time(o, p); });
}

double impact_overlap(const ContactOptions& o, double d, double v) {
  o.validate();
  check_positive("d", d, "d");
  check_non_negative("v", v, "sqrt(g d)");
  const Pair p = Pair::of(d, d);
  return dispatch(o, [&](auto model) { return decltype(model)::max_overlap(o, p, v); });
}

StiffnessKnob stiffness_knob(const ContactOptions& o) {
  o.validate();
  return dispatch(o, [&](auto model) { return decltype(model)::stiffness_knob(o); });
}

double stability_time_step(const ContactOptions& o, double d_min) {
  o.validate();
  check_positive("d_min", d_min, "d");
  const Pair p = Pair::of(d_min, d_min);
  const ImpactStiffness k = dispatch(o, [&](auto model) { return decltype(model)::impact_stiffness(o, p); });
  // Translation plus rotation of both grains about the contact: 1/m + r^2/I = 3.5/m per grain.
  const double w_n2 = k.normal / p.m_eff;
  const double w_t2 = 3.5 * k.tangential * p.inv_m_sum;
  const double w_r2 = 2.25 * o.rolling_friction * o.rolling_friction * k.normal * p.r_eff * p.r_eff * 2.5 * 4.0 /
                      (d_min * d_min) * p.inv_m_sum;
  // A dashpot lowers velocity Verlet's bound 2/omega by sqrt(1 + zeta^2) - zeta (zeta: damping ratio).
  const double w_n = std::sqrt(w_n2);
  const double zeta = k.damping_ratio;
  const double normal_bound = 2.0 / w_n * (std::sqrt(1.0 + zeta * zeta) - zeta);
  return std::min(normal_bound, 2.0 / std::sqrt(std::max(w_t2, w_r2)));
}

}  // namespace sed::contact
