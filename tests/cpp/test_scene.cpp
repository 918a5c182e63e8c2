// The paper's scenes as presets, in two sizes, and their validation.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "catch_compat.hpp"
#include "libsed/error.hpp"
#include "libsed/scene.hpp"

using Catch::Matchers::Contains;

TEST_CASE("scene presets: the paper's control numbers, box and bed", "[scene]") {
  CHECK(sed::scene_preset_names() == std::vector<std::string>{"paper-air", "paper-viscous", "paper-water"});
  CHECK(sed::scene_size_names() == std::vector<std::string>{"paper", "small"});
  const auto water = sed::scene_preset("paper-water", 0.3, "paper");
  CHECK(water.fluid.density_ratio == 2.0);
  CHECK(water.fluid.galileo_number == 10.0);
  CHECK(water.fluid.shields == 0.3);
  CHECK(water.bed.domain.length_x == 1000.0);
  CHECK(water.bed.domain.width_y == 1.0);
  // about 15000 grains, as in the paper
  CHECK(water.bed.grain_count() > 13000);
  CHECK(water.bed.grain_count() < 17000);
  CHECK(water.bed.contact.normal_stiffness == 5000.0);
  CHECK(water.bed.contact.normal_damping == 4.7);
  const auto air = sed::scene_preset("paper-air", 0.01, "paper");
  CHECK(air.fluid.density_ratio == 2000.0);
  CHECK(air.fluid.height >= 500.0);
  CHECK(air.fluid.column == "steady");
  CHECK(air.launch_speed > 0.0);
  CHECK(air.bed.contact.restitution == 0.86);
  const auto viscous = sed::scene_preset("paper-viscous", 0.5, "small");
  CHECK(viscous.fluid.galileo_number == 0.1);
  CHECK(viscous.bed.grain_count() < 1000);
  CHECK(viscous.size == "small");
  CHECK(viscous.preset == "paper-viscous");
}

TEST_CASE("scene presets: bad names, sizes and Shields numbers are refused", "[scene][validation]") {
  CHECK_THROWS_WITH(sed::scene_preset("paper-mud", 0.3), Contains("'paper-mud'") && Contains("'paper-water'"));
  CHECK_THROWS_WITH(sed::scene_preset("paper-water", 0.3, "huge"), Contains("size = 'huge'") && Contains("'small'"));
  CHECK_THROWS_WITH(sed::scene_preset("paper-water", 0.0), Contains("shields = 0"));
  CHECK_THROWS_WITH(sed::scene_preset("paper-water", -1.0), Contains("shields = -1"));
  auto s = sed::scene_preset("paper-water", 0.3);
  s.fluid.height = 3.0;
  s.bed.domain.height_z = 60.0;
  CHECK_THROWS_WITH(s.validate(), Contains("fluid.height = 3"));
  s = sed::scene_preset("paper-water", 0.3);
  s.fluid.height = 500.0;
  CHECK_THROWS_WITH(s.validate(), Contains("exceeds the box height"));
  s = sed::scene_preset("paper-water", 0.3);
  s.launch_speed = -1.0;
  CHECK_THROWS_WITH(s.validate(), Contains("launch_speed = -1"));
}

TEST_CASE("scene presets: numerical settings paper, accurate and fast", "[scene]") {
  CHECK(sed::scene_settings_names() == std::vector<std::string>{"paper", "accurate", "fast"});
  const auto paper = sed::scene_preset("paper-water", 0.3, "paper");
  CHECK(paper.settings == "paper");
  CHECK(paper.simulation.time_step_fraction == 0.05);
  CHECK(paper.fluid.update_interval == 50);
  const auto accurate = sed::scene_preset("paper-water", 0.3, "paper", "accurate");
  CHECK(accurate.settings == "accurate");
  CHECK(accurate.bed.contact.normal_stiffness == 4.0 * paper.bed.contact.normal_stiffness);
  CHECK(accurate.bed.contact.normal_damping == 2.0 * paper.bed.contact.normal_damping);
  CHECK(accurate.simulation.time_step_fraction == 0.025);
  CHECK(accurate.fluid.update_interval == 10);
  CHECK(accurate.bed.domain.length_x == paper.bed.domain.length_x);
  CHECK(accurate.bed.thickness == paper.bed.thickness);
  const auto air = sed::scene_preset("paper-air", 0.01, "small", "accurate");
  CHECK(air.bed.contact.normal_stiffness == 4.0 * 6e4);
  CHECK(air.bed.contact.restitution == 0.86);  // the law keeps it at any stiffness
  const auto fast = sed::scene_preset("paper-water", 0.3, "paper", "fast");
  CHECK(fast.settings == "fast");
  CHECK(fast.fluid.update_interval == sed::FAST_UPDATE_INTERVAL);
  CHECK(fast.bed.contact.normal_stiffness == sed::FAST_STIFFNESS_FACTOR * paper.bed.contact.normal_stiffness);
  CHECK(fast.bed.contact.normal_damping == Approx(paper.bed.contact.normal_damping * std::sqrt(sed::FAST_STIFFNESS_FACTOR)));
  CHECK(fast.simulation.time_step_fraction == sed::FAST_TIME_STEP_FRACTION);
  CHECK(fast.bed.domain.length_x == sed::FAST_PAPER_LENGTH_X);  // measured at the paper's size
  CHECK(fast.bed.thickness == sed::FAST_PAPER_BED_THICKNESS);
  CHECK(fast.simulation.sleep.enabled == sed::FAST_SLEEP);
  CHECK_FALSE(paper.simulation.sleep.enabled);
  const auto small = sed::scene_preset("paper-water", 0.3, "small");
  CHECK(sed::scene_preset("paper-water", 0.3, "small", "fast").bed.domain.length_x == small.bed.domain.length_x);
  CHECK_THROWS_WITH(sed::scene_preset("paper-air", 0.01, "small", "fast"),
                    Contains("settings = 'fast' is not measured for paper-air") && Contains("'accurate'"));
  CHECK_THROWS_WITH(sed::scene_preset("paper-water", 0.3, "small", "quick"),
                    Contains("settings = 'quick'") && Contains("'paper'") && Contains("'fast'"));
  auto s = sed::scene_preset("paper-water", 0.3);
  s.settings = "rough";
  CHECK_THROWS_WITH(s.validate(), Contains("settings = 'rough'"));
  s.settings = "";  // a scene built by hand
  CHECK_NOTHROW(s.validate());
}

TEST_CASE("a built scene seeds saltation and couples the fluid", "[scene]") {
  auto scene = sed::scene_preset("paper-air", 0.05, "small");
  scene.bed.domain.length_x = 20.0;  // only the build is tested here
  scene.bed.thickness = 2.0;
  const auto run = sed::build_run(scene);
  REQUIRE(run.fluid);
  CHECK(run.simulation->options().density_ratio == 2000.0);
  CHECK(run.simulation->options().contact.normal_stiffness == 6e4);
  CHECK(sed::scene_preset("paper-air", 0.01).bed.contact.normal_stiffness == 6e4);
  CHECK(sed::scene_preset("paper-air", 0.12).bed.contact.normal_stiffness == Approx(2e4 * 0.12 / 0.03));
  const auto& g = run.simulation->grains();
  std::size_t launched = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.vx[i] == scene.launch_speed) {
      ++launched;
      CHECK(g.vz[i] == 0.5 * scene.launch_speed);
    }
  CHECK(launched >= 1);
}

TEST_CASE("launch_fraction launches every round(1/f)-th grain of the top layer, spread along x", "[scene]") {
  auto scene = sed::scene_preset("paper-air", 0.05, "small");
  scene.bed.domain.length_x = 100.0;
  scene.bed.thickness = 2.0;
  CHECK(scene.launch_fraction == 1.0 / 16.0);
  const auto bed = sed::prepare_bed(scene.bed);
  std::vector<double> top_x;
  for (std::size_t i = 0; i < bed.grains.size(); ++i)
    if (!bed.grains.fixed[i] && bed.grains.z[i] > bed.surface_height - 1.0) top_x.push_back(bed.grains.x[i]);
  for (double fraction : {1.0, 0.25, 1.0 / 16.0}) {
    scene.launch_fraction = fraction;
    const auto run = sed::build_run(scene, bed);
    const auto& g = run.simulation->grains();
    std::vector<double> x;
    for (std::size_t i = 0; i < g.size(); ++i)
      if (g.vx[i] == scene.launch_speed && g.vz[i] == 0.5 * scene.launch_speed) x.push_back(g.x[i]);
    const std::size_t every = static_cast<std::size_t>(std::round(1.0 / fraction));
    INFO("fraction " << fraction << ": top layer " << top_x.size() << ", launched " << x.size());
    CHECK(x.size() == (top_x.size() + every - 1) / every);
    // spread along the box: the launched grains are the 1st, (1 + every)-th, ... of the top layer by x
    std::sort(x.begin(), x.end());
    std::sort(top_x.begin(), top_x.end());
    for (std::size_t k = 0; k < x.size(); ++k) CHECK(x[k] == top_x[k * every]);
  }
  scene.launch_fraction = 0.0;
  CHECK_THROWS_WITH(scene.validate(), Contains("launch_fraction = 0"));
}

TEST_CASE("impact estimate: the undamped head-on overlap at 3 and 10 u*; too soft for the fastest warns", "[scene][validation]") {
  // Creyssels' air (s = 2041, R = 35.5) at Shields 0.07 with the preset's k_n = 6e4: the run that
  // was stopped at t = 67 by a pile-up of 25.7 % of its smaller grain
  auto scene = sed::scene_preset("paper-air", 0.07, "small");
  scene.fluid.density_ratio = 2041.0;
  scene.fluid.galileo_number = 35.5;
  scene.bed.domain.length_x = 20.0;  // a short bed, quick to prepare: the estimate needs u* and the contacts
  scene.bed.thickness = 2.0;
  REQUIRE(scene.bed.contact.normal_stiffness == 6e4);
  const sed::ImpactEstimate e = sed::estimate_impacts(scene);
  const double ustar = std::sqrt(0.07 * 2040.0);
  CHECK(e.ustar == Approx(ustar).epsilon(1e-12));
  CHECK(e.typical_speed == Approx(3.0 * ustar).epsilon(1e-12));
  CHECK(e.fastest_speed == Approx(10.0 * ustar).epsilon(1e-12));
  // two mean grains (m* = m / 2) on a linear spring: v sqrt(m* / k_n)
  CHECK(e.typical_overlap == Approx(3.0 * ustar * std::sqrt(0.5 / 6e4)).epsilon(1e-12));
  CHECK(e.fastest_overlap == Approx(10.0 * ustar * std::sqrt(0.5 / 6e4)).epsilon(1e-12));
  CHECK(e.stop == 0.25);
  CHECK(e.typical_overlap < e.stop);  // built: the typical impacts fit
  CHECK(e.fastest_overlap > e.stop);  // but not the fastest of a long run
  CHECK(e.stiffness_field == "contact.normal_stiffness");
  // the advised stiffness puts the fastest impacts where asked (overlap as k_n^-1/2)
  const double advised = e.stiffness_for_fastest(2.0 / 3.0 * e.stop);
  auto stiffer = scene;
  stiffer.bed.contact.normal_stiffness = advised;
  CHECK(sed::estimate_impacts(stiffer).fastest_overlap == Approx(2.0 / 3.0 * e.stop).epsilon(1e-12));

  const sed::SceneRun soft = sed::build_run(scene);
  CHECK_THAT(soft.soft_contact_warning, Contains("contact.normal_stiffness = 60000 may be too soft for a long run") &&
                                            Contains("10 u*") && Contains("a run stops at 25 %"));
  CHECK(soft.simulation != nullptr);
  const sed::SceneRun stiff = sed::build_run(stiffer);
  CHECK(stiff.soft_contact_warning.empty());
  // Hertz: the overlap goes as E^(-2/5); the advised Young's modulus puts the fastest where asked
  auto hertz = scene;
  hertz.bed.contact.law = "hertz-mindlin";
  hertz.bed.contact.young_modulus = 1e6;
  const sed::ImpactEstimate h = sed::estimate_impacts(hertz);
  CHECK(h.stiffness_field == "contact.young_modulus");
  CHECK(h.overlap_exponent == 2.5);
  auto hertz_stiffer = hertz;
  hertz_stiffer.bed.contact.young_modulus = h.stiffness_for_fastest(0.1);
  CHECK(sed::estimate_impacts(hertz_stiffer).fastest_overlap == Approx(0.1).epsilon(1e-9));
  // and a Hertz overlap grows as v^(4/5): typical (3 u*) against fastest (10 u*)
  CHECK(sed::estimate_impacts(hertz_stiffer).typical_overlap == Approx(0.1 * std::pow(0.3, 0.8)).epsilon(1e-9));
  // without a fluid nothing is estimated: no warning, and no stiffness to advise
  auto dry = scene;
  dry.with_fluid = false;
  const sed::ImpactEstimate none = sed::estimate_impacts(dry);
  CHECK(none.fastest_overlap == 0.0);
  CHECK(none.ustar == 0.0);
  CHECK(sed::build_run(dry).soft_contact_warning.empty());
  CHECK_THROWS_WITH(none.stiffness_for_fastest(0.1), Contains("no fluid"));
  CHECK_THROWS_WITH(e.stiffness_for_fastest(0.0), Contains("target"));
}

TEST_CASE("impact estimate: an open channel's u* follows from its slope and water depth", "[scene]") {
  auto scene = sed::scene_preset("paper-water", 0.1, "small");
  scene.fluid.top = "free-surface";
  scene.fluid.slope = 0.004;
  scene.fluid.water_depth = 40.0;
  scene.fluid.density_ratio = 2.65;
  // u* = sqrt(g h S) = sqrt(40 x 0.004) = 0.4 sqrt(g d), whatever the scene's own Shields number says
  CHECK(sed::estimate_impacts(scene).ustar == Approx(0.4).epsilon(1e-12));
  scene.fluid.shields = 0.9;
  CHECK(sed::estimate_impacts(scene).ustar == Approx(0.4).epsilon(1e-12));
}
