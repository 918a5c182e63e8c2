// Grains -> fluid coupling: exact volume spreading, conservation of volume and force, and the
// momentum balance tau_f + tau_p = rho_f u*^2.
#include <cmath>

#include "catch_compat.hpp"
#include "libsed/coupling.hpp"
#include "libsed/rng.hpp"

namespace {

sed::Grains random_column(std::size_t n, std::uint64_t seed) {
  sed::Rng rng(seed);
  sed::Grains g;
  for (std::size_t i = 0; i < n; ++i) g.add(rng.uniform(0, 20), rng.uniform(0, 1), rng.uniform(1, 30), rng.uniform(0.6, 1.4));
  return g;
}

}  // namespace

TEST_CASE("coupling conserves grain volume and drag force, and balances momentum", "[coupling]") {
  const auto g = random_column(300, 4);
  sed::Array<double> fx(g.size());
  sed::Rng rng(5);
  double total_volume = 0, total_force = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    fx[i] = rng.uniform(-0.2, 1.0);
    total_force += fx[i];
    total_volume += M_PI / 6 * std::pow(g.diameter[i], 3);
  }
  sed::CouplingGrid grid;
  grid.z_bottom = 0.0;
  grid.dz = 0.13;  // layers much thinner than a grain: each grain spans several
  grid.layers = 260;
  const double area = 20.0;
  sed::GrainFluidCoupling c(grid, area);
  c.sample(g, fx);
  const auto phi = c.phi(), F = c.force_x();
  double v = 0, f = 0;
  for (std::size_t k = 0; k < phi.size(); ++k) {
    v += phi[k] * area * grid.dz;
    f += F[k] * (1.0 - phi[k]) * area * grid.dz;
  }
  CHECK(v == Approx(total_volume).epsilon(1e-12));
  CHECK(f == Approx(total_force).epsilon(1e-12));
  const double rho_ustar2 = 0.37;
  const auto tau_p = c.grain_stress(), tau_f = c.fluid_stress(rho_ustar2);
  for (std::size_t k = 0; k < tau_p.size(); ++k) CHECK(tau_f[k] + tau_p[k] == Approx(rho_ustar2).epsilon(1e-14));
  CHECK(tau_p.back() == 0.0);
  double column = 0;
  for (double Fk : F) column += Fk * grid.dz;
  CHECK(tau_p.front() == Approx(column).epsilon(1e-12));
}

TEST_CASE("a grain is spread over the layers it spans by exact sphere-slab volumes", "[coupling]") {
  sed::Grains g;
  g.add(0.5, 0.5, 1.0, 1.0);  // spans [0.5, 1.5]
  sed::Array<double> fx{2.0};
  sed::CouplingGrid grid;
  grid.dz = 0.5;
  grid.layers = 4;
  sed::GrainFluidCoupling c(grid, 1.0);
  c.sample(g, fx);
  const auto phi = c.phi();
  // Two hemispheres of volume pi/12 each, in layers [0.5, 1) and [1, 1.5).
  CHECK(phi[0] == 0.0);
  CHECK(phi[1] * 0.5 == Approx(M_PI / 12).epsilon(1e-14));
  CHECK(phi[2] * 0.5 == Approx(M_PI / 12).epsilon(1e-14));
  CHECK(phi[3] == 0.0);
}

TEST_CASE("coupling averages over its window and refuses grains outside the grid", "[coupling][validation]") {
  sed::Grains g;
  g.add(0.5, 0.5, 2.0, 1.0);
  sed::CouplingGrid grid;
  grid.dz = 1.0;
  grid.layers = 5;
  sed::GrainFluidCoupling c(grid, 1.0);
  c.sample(g, sed::Array<double>{1.0});
  c.sample(g, sed::Array<double>{3.0});
  CHECK(c.samples() == 2);
  CHECK(c.grain_stress().front() * (1.0 - c.phi()[1]) == Approx(2.0).epsilon(1e-12));  // mean drag 2
  g.z[0] = 4.8;
  CHECK_THROWS_WITH(c.sample(g, sed::Array<double>{1.0}),
                    Catch::Matchers::Contains("outside the fluid grid") && Catch::Matchers::Contains("grain 0"));
  sed::CouplingGrid bad;
  bad.dz = -1;
  CHECK_THROWS_WITH(sed::GrainFluidCoupling(bad, 1.0), Catch::Matchers::Contains("coupling.dz = -1"));
}
