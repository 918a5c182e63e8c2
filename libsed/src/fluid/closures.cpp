#include "libsed/fluid/closures.hpp"

#include <algorithm>
#include <cmath>

#include "libsed/error.hpp"
#include "libsed/fluid/steady_column.hpp"

namespace sed::fluid {

std::vector<std::string> closure_names() {
  std::vector<std::string> n{"duran"};
  for (const auto& entry : algebraic_closures) n.push_back(entry.name);
  std::sort(n.begin(), n.end());
  return n;
}

void throw_bad_user_mixing_length(double zeta, double l) {
  throw ParameterError("closure.user_mixing_length(z = " + detail::format_value(zeta) + ") = " +
                       detail::format_value(l) + " is invalid: must be finite and >= 0");
}

void ClosureOptions::validate() const {
  const auto n = closure_names();
  if (std::find(n.begin(), n.end(), closure) == n.end()) throw unknown_name_error("closure.closure", closure, n);
  check_range("closure.kappa", kappa, 0.0, 1.0, false, true);
  check_range("closure.gamma", gamma, 0.0, 1.0, false, false);
  if (!std::isnan(r_c)) check_positive("closure.r_c", r_c);
  check_positive("closure.van_driest_a_plus", van_driest_a_plus);
  if (closure == "user" && !user_mixing_length)
    throw ParameterError("closure.closure = 'user' needs closure.user_mixing_length, a function l(z, u*, nu)");
}

double ClosureOptions::effective_r_c() const {
  if (!std::isnan(r_c)) return r_c;
  if (gamma == 0.5) return 7.0;
  return calibrate_r_c(gamma, kappa, 5.2);
}

double calibrate_r_c(double gamma, double kappa, double intercept) {
  check_range("gamma", gamma, 0.0, 1.0, false, false);
  check_range("kappa", kappa, 0.0, 1.0, false, true);
  check_finite("intercept", intercept);
  // Wall units: rho = nu = u* = 1, uniform stress. B grows with R_c (a thicker viscous layer).
  auto intercept_for = [&](double rc) {
    ColumnOptions o;
    o.closure.closure = "duran";
    o.closure.gamma = gamma;
    o.closure.kappa = kappa;
    o.closure.r_c = rc;
    o.z_start = 1e-2;
    const auto p = solve_steady_column(o, [](double) { return 1.0; }, {3000.0});
    return p.u[0] - std::log(3000.0) / kappa;
  };
  double lo = 0.05, hi = 200.0;
  if (!(intercept_for(lo) < intercept && intercept < intercept_for(hi)))
    throw ParameterError("intercept = " + detail::format_value(intercept) +
                         " cannot be reached by the duran closure with gamma = " + detail::format_value(gamma));
  for (int it = 0; it < 60 && hi / lo > 1.0 + 1e-10; ++it) {
    const double mid = std::sqrt(lo * hi);
    (intercept_for(mid) < intercept ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

}  // namespace sed::fluid
