// The transient column (method of lines on CVODE): its steady states against analytic solutions
// and against the steady solver.
#include <cmath>

#include "../catch_compat.hpp"
#include "libsed/fluid/steady_column.hpp"
#include "libsed/fluid/transient_column.hpp"

using namespace sed::fluid;

TEST_CASE("transient laminar column relaxes to u = u*^2 z / nu", "[fluid][transient]") {
  TransientColumnOptions o;
  o.closure.closure = "laminar";
  o.nu = 0.5;
  o.rho = 1.3;
  o.dz = 0.1;
  o.cells = 50;
  o.rho_ustar2 = 0.26;  // u*^2 = 0.2
  o.rtol = 1e-10;
  o.atol = 1e-14;
  TransientColumn c(o);
  c.advance(1000.0);  // 50 e-folding times 4 H^2 / (pi^2 nu) of the slowest mode
  for (std::size_t k = 0; k < o.cells; ++k) CHECK(c.u()[k] == Approx(0.2 * (k + 0.5) * o.dz / o.nu).epsilon(1e-6));
  const auto tau = c.face_stress();
  for (double t : tau) CHECK(t == Approx(0.26).epsilon(1e-6));
}

TEST_CASE("transient column over a porous layer relaxes to the Brinkman solution", "[fluid][transient]") {
  TransientColumnOptions o;
  o.closure.closure = "laminar";
  o.rho = 0.8;
  o.nu = 0.3;
  o.dz = 0.01;
  o.cells = 1000;  // height 10
  o.rho_ustar2 = 0.5;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  const double K = 2.0, h = 3.0, ustar2 = o.rho_ustar2 / o.rho, delta = std::sqrt(o.rho * o.nu / K);
  std::vector<double> phi(o.cells, 0.0), Kc(o.cells, 0.0), up(o.cells, 0.0);
  for (std::size_t k = 0; k < o.cells; ++k) Kc[k] = (k + 0.5) * o.dz < h ? K : 0.0;
  TransientColumn c(o);
  c.set_grains(phi, Kc, up);
  c.advance(2000.0);
  for (double z : {0.505, 1.505, 2.505, 4.005, 9.005}) {
    const std::size_t k = static_cast<std::size_t>(z / o.dz);
    const double exact = z < h ? ustar2 * delta * std::sinh(z / delta) / (o.nu * std::cosh(h / delta))
                               : ustar2 * delta * std::tanh(h / delta) / o.nu + ustar2 * (z - h) / o.nu;
    INFO("z = " << z);
    CHECK(c.u()[k] == Approx(exact).epsilon(2e-3));  // second order in dz / delta = 0.03
  }
}

TEST_CASE("the transient column's steady state is the steady solver's profile", "[fluid][transient]") {
  TransientColumnOptions t;
  t.closure.closure = "duran";
  t.dz = 0.1;     // wall units
  t.cells = 1500;  // z+ up to 150
  t.rtol = 1e-7;
  t.atol = 1e-10;
  TransientColumn c(t);
  c.advance(2e4);
  ColumnOptions s;
  s.closure.closure = "duran";
  std::vector<double> z;
  for (double zp : {5.05, 30.05, 100.05}) z.push_back(zp);
  const auto steady = solve_steady_column(s, [](double) { return 1.0; }, z);
  for (std::size_t q = 0; q < z.size(); ++q) {
    const std::size_t k = static_cast<std::size_t>(z[q] / t.dz);
    INFO("z+ = " << z[q]);
    CHECK(c.u()[k] == Approx(steady.u[q]).epsilon(5e-3));
  }
}
