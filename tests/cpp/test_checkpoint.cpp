// A run restored from a checkpoint continues bit-identically to the run that wrote it: grains,
// contact history, the fluid column and its open coupling window, mid-window.
#include <cmath>
#include <cstring>
#include <string>

#include "catch_compat.hpp"
#include "libsed/error.hpp"
#include "libsed/scene.hpp"

namespace {

template <class A>
bool same_bytes(const A& a, const A& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

bool same_grains(const sed::Grains& a, const sed::Grains& b) {
  return same_bytes(a.x, b.x) && same_bytes(a.y, b.y) && same_bytes(a.z, b.z) && same_bytes(a.vx, b.vx) &&
         same_bytes(a.vy, b.vy) && same_bytes(a.vz, b.vz) && same_bytes(a.wx, b.wx) && same_bytes(a.wy, b.wy) &&
         same_bytes(a.wz, b.wz) && same_bytes(a.fx, b.fx) && same_bytes(a.fz, b.fz) && same_bytes(a.ty, b.ty) &&
         same_bytes(a.drag_k, b.drag_k);
}

}  // namespace

TEST_CASE("a restored run continues bit-identically", "[checkpoint]") {
  for (const std::string column : {"transient", "steady"}) {
    auto scene = sed::scene_preset("paper-water", 0.5, "small");
    scene.bed.domain.length_x = 20.0;
    scene.bed.thickness = 4.0;
    scene.fluid.column = column;
    const auto bed = sed::prepare_bed(scene.bed);
    auto a = sed::build_run(scene, bed);
    a.simulation->run_until(1.0);
    // the checkpoint
    a.simulation->canonicalize();
    const sed::Grains saved = a.simulation->grains();
    const double time = a.simulation->time();
    const std::size_t steps = a.simulation->steps();
    const auto history = a.simulation->contact_history();
    const auto fluid = a.fluid->state();
    REQUIRE(fluid.samples > 0);  // mid-window
    REQUIRE(history.pair_i.size() > 10);
    a.simulation->run_until(2.0);
    // the restart
    auto b = sed::build_run(scene, bed);
    b.simulation->restore(saved, time, steps, history);
    b.fluid->restore(fluid);
    b.simulation->run_until(2.0);
    INFO("column " << column);
    CHECK(b.simulation->steps() == a.simulation->steps());
    CHECK(same_grains(a.simulation->grains(), b.simulation->grains()));
    CHECK(same_bytes(a.fluid->u(), b.fluid->u()));
    CHECK(a.fluid->updates() == b.fluid->updates());
    // and it moved: the comparison is not of two frozen beds
    double displacement = 0.0;
    for (std::size_t i = 0; i < saved.size(); ++i) displacement = std::max(displacement, std::fabs(b.simulation->grains().x[i] - saved.x[i]));
    CHECK(displacement > 0.05);
  }
}

TEST_CASE("a checkpoint that does not fit the scene is refused", "[checkpoint][validation]") {
  auto scene = sed::scene_preset("paper-water", 0.5, "small");
  scene.bed.domain.length_x = 10.0;
  scene.bed.thickness = 2.0;
  auto run = sed::build_run(scene);
  const sed::Grains& all = run.simulation->grains();
  sed::Grains fewer;
  for (std::size_t i = 0; i < 3; ++i) fewer.add(all.x[i], all.y[i], all.z[i], all.diameter[i], all.fixed[i] != 0);
  CHECK_THROWS_WITH(run.simulation->restore(fewer, 0.0, 0, run.simulation->contact_history()),
                    Catch::Matchers::Contains("3 grains, but the scene has"));
  auto h = run.simulation->contact_history();
  h.wall_rolling_x.pop_back();
  CHECK_THROWS_WITH(run.simulation->restore(run.simulation->grains(), 0.0, 0, h),
                    Catch::Matchers::Contains("wall history"));
  auto f = run.fluid->state();
  f.u.pop_back();
  CHECK_THROWS_WITH(run.fluid->restore(f), Catch::Matchers::Contains("fluid checkpoint: u has"));
}
