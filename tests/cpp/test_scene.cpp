// The paper's scenes as presets, in two sizes, and their validation.
#include <string>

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

TEST_CASE("a built scene seeds saltation and couples the fluid", "[scene]") {
  auto scene = sed::scene_preset("paper-air", 0.05, "small");
  scene.bed.domain.length_x = 20.0;  // only the build is tested here
  scene.bed.thickness = 2.0;
  const auto run = sed::build_run(scene);
  REQUIRE(run.fluid);
  CHECK(run.simulation->options().density_ratio == 2000.0);
  CHECK(run.simulation->options().contact.normal_stiffness == 2e4);
  const auto& g = run.simulation->grains();
  std::size_t launched = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.vx[i] == scene.launch_speed) {
      ++launched;
      CHECK(g.vz[i] == 0.5 * scene.launch_speed);
    }
  CHECK(launched >= 5);  // the top layer of a 20 d box
}
