// The steady column with the grains' drag linearised and implicit, against analytic solutions.
#include <cmath>

#include "../catch_compat.hpp"
#include "libsed/fluid/steady_column.hpp"

using namespace sed::fluid;

TEST_CASE("coupled column without grains is the clear-fluid column", "[fluid][coupled]") {
  ColumnOptions o;
  o.closure.closure = "duran";
  o.z_start = 1e-3;
  LinearisedDrag none{[](double) { return 0.0; }, [](double) { return 0.0; }};
  const std::vector<double> z{5.0, 30.0, 100.0, 1000.0};
  const auto c = solve_coupled_column(o, none, 1.0, 1000.0, z);
  const auto s = solve_steady_column(o, [](double) { return 1.0; }, z);
  for (std::size_t k = 0; k < z.size(); ++k) {
    CHECK(c.u[k] == Approx(s.u[k]).epsilon(1e-5));
    CHECK(c.tau[k] == Approx(1.0).epsilon(1e-6));
  }
}

TEST_CASE("laminar flow over a porous layer: the Brinkman solution", "[fluid][coupled]") {
  // rho nu u'' = K u for z < h (u(0) = 0), uniform stress rho u*^2 above:
  // u = u*^2 delta sinh(z/delta) / (nu cosh(h/delta)) below h, delta = sqrt(rho nu / K).
  ColumnOptions o;
  o.closure.closure = "laminar";
  o.rho = 0.8;
  o.nu = 0.3;
  o.z_start = 1e-6;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  const double K = 2.0, h = 3.0, rho_ustar2 = 0.5, ustar2 = rho_ustar2 / o.rho;
  const double delta = std::sqrt(o.rho * o.nu / K);
  LinearisedDrag porous{[&](double z) { return z < h ? K : 0.0; }, [](double) { return 0.0; }};
  const std::vector<double> z{0.5, 1.5, 2.5, 4.0, 10.0};
  const auto c = solve_coupled_column(o, porous, rho_ustar2, 10.0, z);
  auto exact = [&](double zz) {
    if (zz < h) return ustar2 * delta * std::sinh(zz / delta) / (o.nu * std::cosh(h / delta));
    return ustar2 * delta * std::tanh(h / delta) / o.nu + ustar2 * (zz - h) / o.nu;
  };
  for (std::size_t k = 0; k < z.size(); ++k) {
    INFO("z = " << z[k]);
    CHECK(c.u[k] == Approx(exact(z[k])).epsilon(1e-5));
  }
  // Momentum balance: the stress lost in the layer is the drag it absorbed.
  CHECK(c.tau_start == Approx(rho_ustar2 / std::cosh(h / delta)).epsilon(1e-5));
}
