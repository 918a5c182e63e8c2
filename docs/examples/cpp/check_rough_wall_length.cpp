// The new closure's tests: the registry lists it, and the clear-water column over the rough wall
// (uniform stress, u* = 1 sqrt(g d), grain Reynolds number u* d / nu = 1e4: fully rough) follows
// the analytic solution of its mixing length, u = (u* / kappa) ln(1 + z / z0), and so
// Nikuradse's rough-wall constant u / u* - ln(z / k_s) / kappa = 8.5 far above the grains.
// Exits non-zero on a failure.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "libsed/fluid/closures.hpp"
#include "libsed/fluid/steady_column.hpp"

namespace {
int failures = 0;
void check(bool ok, const char* what, double got, double expected) {
  std::printf("%-58s %12.6g  expected %12.6g  %s\n", what, got, expected, ok ? "ok" : "FAILED");
  failures += ok ? 0 : 1;
}
}  // namespace

int main() {
  using namespace sed::fluid;
  const auto names = closure_names();
  const bool listed = std::find(names.begin(), names.end(), "rough-wall") != names.end();
  check(listed, "closure_names() lists rough-wall", listed, 1);

  ColumnOptions o;  // rho = 1, u* = 1, nu = 1e-4: k_s+ = u* d / nu = 1e4
  o.closure.closure = "rough-wall";
  o.nu = 1e-4;
  o.z_start = 1e-7;
  const double kappa = o.closure.kappa, z0 = 1.0 / 30.0;
  const std::vector<double> heights{0.1, 1.0, 10.0, 100.0};
  const auto p = solve_steady_column(o, [](double) { return 1.0; }, heights);
  for (std::size_t k = 0; k < heights.size(); ++k) {
    const double expected = std::log(1.0 + heights[k] / z0) / kappa;
    char what[80];
    std::snprintf(what, sizeof what, "u at z = %g d against (u*/kappa) ln(1 + z/z0) (0.5 %%)", heights[k]);
    check(std::fabs(p.u[k] / expected - 1.0) < 0.005, what, p.u[k], expected);
  }
  const double constant = p.u[3] - std::log(100.0) / kappa;  // z = 100 d = 100 k_s
  check(std::fabs(constant - 8.5) < 0.1, "rough-wall constant at z = 100 k_s (Nikuradse: 8.5)", constant, 8.5);
  return failures == 0 ? 0 : 1;
}
