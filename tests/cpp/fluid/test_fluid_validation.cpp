// Fluid parameters are validated with messages naming the parameter.
#include <cmath>
#include <memory>
#include <string>

#include "../catch_compat.hpp"
#include "../helpers.hpp"
#include "libsed/error.hpp"
#include "libsed/fluid/coupled_fluid.hpp"

using sed::fluid::CoupledFluid;
using sed::fluid::FluidOptions;

namespace {
void expect(const FluidOptions& f, const std::string& fragment) {
  try {
    CoupledFluid c(f, 10.0);
    FAIL("no error for " << fragment);
  } catch (const sed::ParameterError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find(fragment) != std::string::npos);
  }
}
}  // namespace

TEST_CASE("fluid options: bad values name the parameter", "[fluid][validation]") {
  FluidOptions f;
  f.shields = 0.0;
  expect(f, "fluid.shields = 0 is invalid: must be > 0");
  f = FluidOptions{};
  f.density_ratio = 1.0;
  expect(f, "fluid.density_ratio = 1 is invalid: must be > 1");
  f = FluidOptions{};
  f.galileo_number = -3;
  expect(f, "fluid.galileo_number = -3");
  f = FluidOptions{};
  f.closure.gamma = 0.0;
  expect(f, "closure.gamma = 0");
  f = FluidOptions{};
  f.closure.closure = "k-omega";
  expect(f, "closure.closure = 'k-omega' is unknown; valid choices: 'duran'");
  f = FluidOptions{};
  f.drag.law = "magic";
  expect(f, "drag.law = 'magic' is unknown");
  f = FluidOptions{};
  f.column = "implicit";
  expect(f, "fluid.column = 'implicit' is unknown; valid choices: 'steady', 'transient'");
  f = FluidOptions{};
  f.rtol = 1.0;
  expect(f, "fluid.rtol = 1 is invalid");
}

TEST_CASE("a fluid grid that does not cover the grains is refused", "[fluid][validation]") {
  auto o = sedtest::free_space(10.0);
  sed::Grains g;
  g.add(5, 5, 8, 1.0);
  sed::Simulation sim(o, g);
  FluidOptions f;
  f.height = 5.0;
  try {
    sim.add_force_term(std::make_shared<CoupledFluid>(f, 100.0));
    FAIL("no error");
  } catch (const sed::ParameterError& e) {
    CHECK(std::string(e.what()).find("outside the fluid grid [0, 5] d: raise fluid.height") != std::string::npos);
  }
}

TEST_CASE("fluid control numbers from SI", "[fluid][units]") {
  // Quartz sand d = 0.5 mm in water: s = 2.65, R = (d/nu) sqrt((s-1) g d), Theta of u* = 2 cm/s.
  sed::UnitSystem u;
  u.diameter_m = 5e-4;
  u.grain_density = 2650;
  u.fluid_density = 1000;
  u.kinematic_viscosity = 1e-6;
  const auto f = sed::fluid::from_si(u, 0.02);
  CHECK(f.density_ratio == Approx(2.65));
  CHECK(f.galileo_number == Approx(5e-4 / 1e-6 * std::sqrt(1.65 * 9.81 * 5e-4)));
  CHECK(f.shields == Approx(1000 * 0.02 * 0.02 / (1650 * 9.81 * 5e-4)));
  // The reduced shear velocity is u* / sqrt(g d).
  CHECK(f.ustar() == Approx(0.02 / std::sqrt(9.81 * 5e-4)));
  u.fluid_density = 3000;
  CHECK_THROWS_AS(sed::fluid::from_si(u, 0.02), sed::ParameterError);
}
