// Mixing-length closures on the steady column (SUNDIALS CVODE), clear fluid over a smooth wall,
// in wall units (rho = nu = u* = 1): the law of the wall and the numbers of PHYSICS.md.
#include <cmath>
#include <string>

#include "../catch_compat.hpp"
#include "libsed/error.hpp"
#include "libsed/fluid/steady_column.hpp"

using namespace sed::fluid;

namespace {

ColumnOptions wall_units(const std::string& closure) {
  ColumnOptions o;
  o.closure.closure = closure;
  o.z_start = 1e-3;
  return o;
}

double u_plus(const ColumnOptions& o, double z_plus) {
  return solve_steady_column(o, [](double) { return 1.0; }, {z_plus}).u[0];
}

double intercept(const ColumnOptions& o) { return u_plus(o, 3000.0) - std::log(3000.0) / o.closure.kappa; }

double log_slope(const ColumnOptions& o) {
  const auto p = solve_steady_column(o, [](double) { return 1.0; }, {300.0, 3000.0});
  return (p.u[1] - p.u[0]) / std::log(10.0);
}

}  // namespace

TEST_CASE("laminar: u grows linearly with slope u*^2 / nu", "[fluid][closure]") {
  ColumnOptions o = wall_units("laminar");
  o.nu = 0.37;
  o.rho = 2.0;
  const double tau = 0.5;  // u*^2 = tau / rho = 0.25
  const auto p = solve_steady_column(o, [&](double) { return tau; }, {0.5, 3.0, 40.0});
  for (std::size_t k = 0; k < p.z.size(); ++k) {
    CHECK(p.u[k] == Approx(0.25 / 0.37 * p.z[k]).epsilon(1e-6));
    CHECK(p.l[k] == 0.0);
  }
}

TEST_CASE("van Driest: viscous sublayer, log law with 1/kappa and B in [5.0, 5.5]", "[fluid][closure]") {
  const auto o = wall_units("van-driest");
  // u+ = z+ to 1% up to z+ = 3 (measured 0.34% there; the damped mixing length already takes
  // 1.0% at z+ = 4 and 2.2% at z+ = 5, which is van Driest's profile, not an error).
  for (double zp : {0.5, 1.0, 2.0, 3.0}) CHECK(u_plus(o, zp) == Approx(zp).epsilon(0.01));
  for (double zp : {4.0, 4.9}) CHECK(u_plus(o, zp) == Approx(zp).epsilon(0.025));
  CHECK(log_slope(o) == Approx(1.0 / 0.4).epsilon(0.02));
  const double B = intercept(o);
  CHECK(B > 5.0);
  CHECK(B < 5.5);
}

TEST_CASE("duran (the paper's Eq. 11): the numbers of PHYSICS.md", "[fluid][closure]") {
  const auto o = wall_units("duran");
  CHECK(o.closure.effective_r_c() == 7.0);
  CHECK(u_plus(o, 5.0) == Approx(4.95).margin(0.01));
  CHECK(u_plus(o, 30.0) == Approx(12.98).margin(0.02));
  CHECK(u_plus(o, 100.0) == Approx(16.48).margin(0.02));
  CHECK(intercept(o) == Approx(5.15).margin(0.02));
  CHECK(log_slope(o) == Approx(1.0 / 0.4).epsilon(0.02));
  // The power-law start is the solution itself: where it is applied does not matter.
  auto late = o;
  late.z_start = 1e-1;
  CHECK(u_plus(late, 100.0) == Approx(u_plus(o, 100.0)).epsilon(1e-5));
}

TEST_CASE("duran: other exponents need their own R_c", "[fluid][closure]") {
  auto o = wall_units("duran");
  o.closure.r_c = 7.0;
  o.closure.gamma = 0.25;
  CHECK(intercept(o) == Approx(3.7).margin(0.1));
  o.closure.gamma = 0.75;
  CHECK(intercept(o) == Approx(9.3).margin(0.1));
  CHECK(calibrate_r_c(0.25) == Approx(15.3).epsilon(0.01));
  CHECK(calibrate_r_c(0.5) == Approx(7.14).epsilon(0.01));
  CHECK(calibrate_r_c(0.75) == Approx(2.57).epsilon(0.01));
  // Changing gamma without R_c takes the calibrated value, and the law of the wall holds.
  o.closure.r_c = NAN;
  CHECK(o.closure.effective_r_c() == Approx(2.57).epsilon(0.01));
  CHECK(intercept(o) == Approx(5.2).margin(0.01));
}

TEST_CASE("column input errors and SUNDIALS failures are sentences", "[fluid][validation]") {
  auto o = wall_units("duran");
  o.closure.closure = "smagorinsky";
  CHECK_THROWS_WITH(solve_steady_column(o, [](double) { return 1.0; }, {1.0}),
                    Catch::Matchers::Contains("closure.closure = 'smagorinsky' is unknown") &&
                        Catch::Matchers::Contains("'van-driest'"));
  o = wall_units("duran");
  o.rtol = 0.5;
  CHECK_THROWS_AS(solve_steady_column(o, [](double) { return 1.0; }, {1.0}), sed::ParameterError);
  o = wall_units("duran");
  o.closure.gamma = 0.0;
  CHECK_THROWS_WITH(solve_steady_column(o, [](double) { return 1.0; }, {1.0}),
                    Catch::Matchers::Contains("closure.gamma = 0"));
  o = wall_units("duran");
  CHECK_THROWS_WITH(solve_steady_column(o, [](double z) { return z < 10 ? 1.0 : NAN; }, {1.0, 20.0}),
                    Catch::Matchers::Contains("shear stress at z") && Catch::Matchers::Contains("must be finite"));
  o.max_steps = 10;
  CHECK_THROWS_WITH(solve_steady_column(o, [](double) { return 1.0; }, {3000.0}),
                    Catch::Matchers::Contains("more internal steps than max_steps"));
  o = wall_units("duran");
  CHECK_THROWS_AS(solve_steady_column(o, [](double) { return 1.0; }, {5.0, 2.0}), sed::ParameterError);
}
