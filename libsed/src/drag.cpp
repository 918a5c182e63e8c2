#include "libsed/drag/drag.hpp"

#include <functional>
#include <map>
#include <stdexcept>
#include <utility>

#include "libsed/error.hpp"

namespace sed::drag {

namespace {
using Builder = std::function<DragModel(const DragOptions&)>;

// The table of the registry: DragModel's alternatives by their names, built once.
template <class Law>
void add_law(std::map<std::string, Builder>& t) {
  if (!t.emplace(Law::name, [](const DragOptions& o) { return DragModel{Law::from(o)}; }).second)
    throw std::logic_error(std::string("drag registry: two laws are named '") + Law::name + "'");
}

template <std::size_t... I>
std::map<std::string, Builder> build_table(std::index_sequence<I...>) {
  std::map<std::string, Builder> t;
  (add_law<std::variant_alternative_t<I, DragModel>>(t), ...);
  return t;
}

const std::map<std::string, Builder>& table() {
  static const std::map<std::string, Builder> t = build_table(std::make_index_sequence<std::variant_size_v<DragModel>>{});
  return t;
}
}  // namespace

std::vector<std::string> names() {
  std::vector<std::string> n;
  for (const auto& [k, v] : table()) n.push_back(k);
  return n;
}

void DragOptions::validate() const {
  if (!table().count(law)) throw unknown_name_error("drag.law", law, names());
  check_positive("drag.c_inf", c_inf);
  check_positive("drag.r_c", r_c);
  check_range("drag.hindrance_exponent", hindrance_exponent, 0.0, 10.0, true, true);
  if (law == "user" && !user_re_times_cd)
    throw ParameterError("drag.law = 'user' needs drag.user_re_times_cd, a function G(Re) = Re C_d(Re)");
}

void UserDefined::throw_bad_value(double re, double value) {
  throw ParameterError("drag.user_re_times_cd(Re = " + detail::format_value(re) + ") = " + detail::format_value(value) +
                       " is invalid: must be finite and >= 0");
}

DragModel make(const DragOptions& options) {
  options.validate();
  return table().at(options.law)(options);
}

double re_times_cd(const DragModel& model, double re) {
  check_non_negative("Re", re);
  return std::visit([&](const auto& law) { return law.g(re); }, model);
}

double drag_coefficient(const DragModel& model, double re) {
  check_positive("Re", re);
  return re_times_cd(model, re) / re;
}

double DragForce::conductance(double d, double speed, double phi) const {
  const double k = std::visit([&](const auto& law) { return conductance(law, rho_f, nu, d, speed); }, model);
  return hindrance_exponent > 0.0 ? k * std::pow(1.0 - phi, -hindrance_exponent) : k;
}

double terminal_velocity(const DragForce& drag, double d, double density_ratio) {
  check_positive("d", d, "d");
  check_range("density_ratio", density_ratio, 1.0, INFINITY, false, false);
  const double weight = d * d * d * (1.0 - 1.0 / density_ratio);
  double lo = 0.0, hi = 1.0;
  while (drag.conductance(d, hi) * hi < weight) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (drag.conductance(d, mid) * mid < weight ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace sed::drag
