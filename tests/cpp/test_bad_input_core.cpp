// Bad input to the core gets a clear ParameterError naming the parameter, before anything
// expensive runs, never a NaN, a hang, a bad_alloc or a misleading message.
#include <cmath>
#include <limits>
#include <string>

#include "catch_compat.hpp"
#include "helpers.hpp"
#include "libsed/bed.hpp"
#include "libsed/distribution.hpp"
#include "libsed/error.hpp"
#include "libsed/fluid/coupled_fluid.hpp"
#include "libsed/rng.hpp"
#include "libsed/scene.hpp"

using Catch::Matchers::Contains;

namespace {

// A small water scene: only its validation (and, where noted, a quick build) is exercised.
sed::Scene small_scene() {
  auto s = sed::scene_preset("paper-water", 0.3, "small");
  s.bed.domain.length_x = 20.0;
  s.bed.thickness = 2.0;
  return s;
}

}  // namespace

TEST_CASE("a scene validates its simulation options, named as the scene spells them", "[validation][scene][bad-input]") {
  auto refused = [](auto mutate) {
    auto s = small_scene();
    mutate(s.simulation);
    return s;
  };
  CHECK_THROWS_AS(refused([](auto& o) { o.skin = NAN; }).validate(), sed::ParameterError);
  CHECK_THROWS_WITH(refused([](auto& o) { o.skin = NAN; }).validate(), Contains("simulation.skin = nan") && Contains("(0, 2]"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.skin = -1.0; }).validate(), Contains("simulation.skin = -1"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.time_step_fraction = NAN; }).validate(),
                    Contains("simulation.time_step_fraction = nan") && Contains("(0, 0.5]"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.time_step_fraction = -0.1; }).validate(),
                    Contains("simulation.time_step_fraction = -0.1"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.threads = 0; }).validate(), Contains("simulation.threads = 0") && Contains("[1, 256]"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.neighbour_rebuild = "some"; }).validate(),
                    Contains("simulation.neighbour_rebuild = 'some'") && Contains("'moved'"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.max_overlap_fraction = NAN; }).validate(),
                    Contains("simulation.max_overlap_fraction = nan") && Contains("(0, 1]"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.sleep.speed = -1.0; }).validate(), Contains("simulation.sleep.speed = -1"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.sleep.duration = NAN; }).validate(), Contains("simulation.sleep.duration = nan"));
  CHECK_THROWS_WITH(refused([](auto& o) { o.time_step = -1.0; }).validate(), Contains("simulation.time_step = -1"));
  // without a fluid the scene's own density ratio is used, and checked
  auto dry = refused([](auto& o) { o.density_ratio = 0.5; });
  dry.with_fluid = false;
  CHECK_THROWS_WITH(dry.validate(), Contains("simulation.density_ratio = 0.5"));
  // what a scene replaces (its box, contact law, and with a fluid its density ratio) is not checked
  auto owned = small_scene();
  owned.simulation.domain.length_x = -1.0;
  owned.simulation.contact.normal_stiffness = -1.0;
  owned.simulation.density_ratio = 0.5;
  CHECK_NOTHROW(owned.validate());
  CHECK_NOTHROW(small_scene().validate());
}

TEST_CASE("build_run names a bad max_overlap_fraction, not a soft contact", "[validation][scene][bad-input]") {
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), 0.0, -1.0}) {
    auto s = small_scene();
    s.simulation.max_overlap_fraction = bad;
    INFO("max_overlap_fraction = " << bad);
    // refused by the validation that starts build_run, before the bed is prepared
    CHECK_THROWS_WITH(sed::build_run(s), Contains("simulation.max_overlap_fraction") && !Contains("normal_stiffness"));
  }
}

TEST_CASE("a lognormal truncated to a negligible probability is refused; a draw never hangs", "[validation][bed][bad-input]") {
  sed::GrainSizeOptions g;
  g.distribution = "lognormal";
  g.lognormal_sigma = 0.01;
  g.lognormal_min = 2.0;
  g.lognormal_max = 3.0;
  CHECK_THROWS_WITH(g.validate(), Contains("grain_size.lognormal_min = 2") && Contains("grain_size.lognormal_max = 3") &&
                                      Contains("grain_size.lognormal_sigma = 0.01") && Contains("probability of only 0") &&
                                      Contains("at least 0.001"));
  sed::BedOptions b;
  b.grain_size = g;
  CHECK_THROWS_WITH(b.validate(), Contains("grain_size.lognormal_sigma"));
  // far tails: [1.9, 4] keeps 4.7e-4 of the default sigma's law (refused), [1.7, 4] 3.0e-3 (allowed)
  g.lognormal_sigma = 0.2;
  g.lognormal_min = 1.9;
  g.lognormal_max = 4.0;
  CHECK_THROWS_WITH(g.validate(), Contains("probability of only 0.000467"));
  g.lognormal_min = 1.7;
  CHECK_NOTHROW(g.validate());
  // the same bounds on an unused lognormal do not matter
  g.lognormal_min = 5.0;
  g.lognormal_max = 6.0;
  g.distribution = "uniform";
  CHECK_NOTHROW(g.validate());
  // drawn without validation, the diameter gives up with an error instead of spinning forever
  g.distribution = "lognormal";
  g.lognormal_sigma = 0.01;
  g.lognormal_min = 2.0;
  g.lognormal_max = 3.0;
  sed::Rng rng(1);
  CHECK_THROWS_WITH(g.draw(rng), Contains("no lognormal diameter") && Contains("1e+08 draws"));
}

TEST_CASE("a valid lognormal draws the same diameters as the unbounded rejection loop", "[bed][bad-input]") {
  sed::GrainSizeOptions g;
  g.distribution = "lognormal";
  g.lognormal_sigma = 0.5;
  g.lognormal_min = 0.8;
  g.lognormal_max = 1.5;
  REQUIRE_NOTHROW(g.validate());
  sed::Rng a(7), b(7);
  const double mu = -0.5 * g.lognormal_sigma * g.lognormal_sigma;
  for (int k = 0; k < 2000; ++k) {
    double d;
    do {
      d = std::exp(mu + g.lognormal_sigma * b.normal());
    } while (d < g.lognormal_min || d > g.lognormal_max);
    REQUIRE(g.draw(a) == d);
  }
}

TEST_CASE("run_until refuses a time too many steps ahead", "[validation][bad-input]") {
  sed::Grains grains;
  grains.add(5, 5, 5, 1.0);
  sed::Simulation sim(sedtest::free_space(10), grains);
  for (const double t : {1e19, 1e300}) {
    INFO("t = " << t);
    CHECK_THROWS_WITH(sim.run_until(t), Contains("is too far ahead") && Contains("at most 1e+15 steps"));
    CHECK(sim.steps() == 0);
  }
  CHECK_THROWS_WITH(sim.run_until(1e19), Contains("t = 1e+19"));
  CHECK_THROWS_WITH(sim.run_until(NAN), Contains("t = nan"));
  sim.run_until(10 * sim.time_step());
  CHECK(sim.steps() == 10);
}

TEST_CASE("a box or bed too large to build is refused by validation, naming the sizes", "[validation][bed][bad-input]") {
  sed::BedOptions b;
  b.domain.length_x = 1e12;
  CHECK_THROWS_WITH(b.validate(), Contains("domain.length_x = 1e+12") && Contains("domain.width_y = 1") &&
                                      Contains("bed.thickness = 11") && Contains("at most 1e+08"));
  b = sed::BedOptions{};
  b.domain.width_y = 1e300;
  CHECK_THROWS_WITH(b.validate(), Contains("domain.width_y = 1e+300") && Contains("asks for about 1.36e+304 grains"));
  b.domain.length_x = 1e300;  // the product overflows: still refused
  CHECK_THROWS_WITH(b.validate(), Contains("asks for about inf grains"));
  b = sed::BedOptions{};
  b.domain.width_y = 1e5;  // the rough bottom alone: 1112 x 111112 fixed grains
  b.thickness = 1e-6;
  CHECK_THROWS_WITH(b.validate(), Contains("in the rough bottom") && Contains("at most 1e+08"));
  b = sed::BedOptions{};
  b.grains = 200000000;
  CHECK_THROWS_WITH(b.validate(), Contains("bed.grains = 200000000") && Contains("at most 1e+08"));
  CHECK_NOTHROW(sed::BedOptions{}.validate());  // the paper's bed
  auto s = small_scene();
  s.bed.domain.length_x = 1e12;
  CHECK_THROWS_WITH(s.validate(), Contains("domain.length_x = 1e+12"));
}

TEST_CASE("a fluid grid of too many cells is refused, naming fluid.height and fluid.dz", "[validation][fluid][bad-input]") {
  for (const double dz : {1e-9, 1e-300}) {
    auto s = small_scene();
    s.fluid.dz = dz;
    INFO("dz = " << dz);
    CHECK_THROWS_WITH(s.validate(), Contains("fluid.height = 60") && Contains("fluid.dz = " + sed::detail::format_value(dz)) &&
                                        Contains("at most 1e+07") && !Contains("column.cells"));
  }
  sed::fluid::FluidOptions f;
  f.height = 1e6;
  f.dz = 0.1;  // exactly 1e7 cells: allowed
  CHECK_NOTHROW(f.validate());
  f.dz = 0.09;
  CHECK_THROWS_WITH(f.validate(), Contains("fluid.dz = 0.09"));
}

TEST_CASE("huge Galileo numbers and gravities are refused by validation", "[validation][fluid][bad-input]") {
  sed::fluid::FluidOptions f;
  f.galileo_number = 1e300;
  CHECK_THROWS_WITH(f.validate(), Contains("fluid.galileo_number = 1e+300") && Contains("(0, 100000]"));
  f.galileo_number = 1e5;
  CHECK_NOTHROW(f.validate());
  auto o = sedtest::free_space(10);
  sed::Grains grains;
  grains.add(5, 5, 5, 1.0);
  o.gravity_x = 1e300;
  CHECK_THROWS_WITH(sed::Simulation(o, grains), Contains("gravity_x = 1e+300") && Contains("[-10, 10]"));
  auto s = small_scene();
  s.simulation.gravity_z = -1e300;
  CHECK_THROWS_WITH(s.validate(), Contains("simulation.gravity_z = -1e+300"));
}

TEST_CASE("a bed from saved values needs finite heights and a volume fraction in (0, 1)", "[validation][bed][bad-input]") {
  sed::Bed bed;
  bed.grains.add(5, 0.5, 0.5, 1.0, true);
  bed.volume_fraction = 0.6;
  bed.surface_height = 3.0;
  bed.bottom_height = 1.0;
  CHECK_NOTHROW(bed.validate());
  auto with = [&](auto mutate) {
    auto b = bed;
    mutate(b);
    return b;
  };
  CHECK_THROWS_WITH(with([](auto& b) { b.volume_fraction = -3.0; }).validate(), Contains("volume_fraction = -3") && Contains("(0, 1)"));
  CHECK_THROWS_WITH(with([](auto& b) { b.volume_fraction = 1.0; }).validate(), Contains("volume_fraction = 1"));
  CHECK_THROWS_WITH(with([](auto& b) { b.volume_fraction = NAN; }).validate(), Contains("volume_fraction = nan"));
  CHECK_THROWS_WITH(with([](auto& b) { b.surface_height = NAN; }).validate(), Contains("surface_height = nan"));
  CHECK_THROWS_WITH(with([](auto& b) { b.bottom_height = INFINITY; }).validate(), Contains("bottom_height = inf"));
}
