// Units: SI <-> reduced conversion; RNG and grain-size distributions.
#include <cmath>

#include "catch_compat.hpp"
#include "libsed/distribution.hpp"
#include "libsed/units.hpp"

TEST_CASE("SI to reduced units", "[units]") {
  sed::UnitSystem u;
  u.diameter_m = 2e-4;
  u.grain_density = 2650;
  u.fluid_density = 1.2;
  u.kinematic_viscosity = 1.5e-5;
  const double s = u.density_ratio(), R = u.galileo_number();
  // PHYSICS.md: in reduced units nu = sqrt(s - 1) / R.
  CHECK(u.reduced_viscosity() == Approx(std::sqrt(s - 1) / R).epsilon(1e-12));
  CHECK(u.time() == Approx(std::sqrt(2e-4 / 9.81)));
  CHECK(u.velocity() * u.time() == Approx(u.length()));
  CHECK(u.force() == Approx(u.mass() * 9.81));
  // Shields number: u* = sqrt(Theta (s - 1)) in units of sqrt(g d) (PHYSICS.md).
  const double theta = 0.02, ustar = std::sqrt(theta * (s - 1)) * u.velocity();
  CHECK(u.shields_number(ustar) == Approx(theta).epsilon(1e-12));
}

TEST_CASE("the RNG is reproducible and uniform", "[rng]") {
  sed::Rng a(123), b(123), c(124);
  double mean = 0, var = 0;
  bool same = true, differs = false;
  for (int i = 0; i < 100000; ++i) {
    const double x = a.uniform();
    same = same && x == b.uniform();
    differs = differs || x != c.uniform();
    mean += x;
    var += (x - 0.5) * (x - 0.5);
  }
  CHECK(same);
  CHECK(differs);
  CHECK(mean / 1e5 == Approx(0.5).margin(0.005));
  CHECK(var / 1e5 == Approx(1.0 / 12).margin(0.002));
}

TEST_CASE("grain-size distributions have the documented mean and bounds", "[distribution]") {
  sed::Rng rng(9);
  for (const char* name : {"monodisperse", "uniform", "lognormal"}) {
    sed::GrainSizeOptions o;
    o.distribution = name;
    const auto d = o.draw(rng, 50000);
    double mean = 0, mean3 = 0, lo = 1e9, hi = 0;
    for (double v : d) mean += v, mean3 += v * v * v, lo = std::min(lo, v), hi = std::max(hi, v);
    mean /= d.size();
    mean3 /= d.size();
    INFO(name);
    CHECK(mean == Approx(1.0).margin(0.01));
    CHECK(lo >= o.min_diameter());
    CHECK(hi <= o.max_diameter());
    CHECK(M_PI / 6 * mean3 == Approx(o.mean_volume()).epsilon(0.02));
  }
}
