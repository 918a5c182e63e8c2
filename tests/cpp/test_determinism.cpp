// Same scene + same seed + same thread count = bit-identical results (and in fact any thread count);
// rotation switched off is exactly rotation locked.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "catch_compat.hpp"
#include "libsed/bed.hpp"
#include "libsed/simulation.hpp"

namespace {

sed::Grains sheared(int threads, std::uint64_t seed) {
  sed::BedOptions b;
  b.domain.length_x = 30;
  b.domain.height_z = 50;
  b.thickness = 5;
  b.seed = seed;
  b.max_time = 5;  // not necessarily settled: we only compare trajectories
  b.threads = threads;
  const auto bed = sed::prepare_bed(b);
  sed::SimulationOptions o;
  o.domain = bed.domain;
  o.threads = threads;
  sed::Simulation sim(o, bed.grains);
  sim.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.5, 0.3));
  sim.step(2000);
  return sim.grains();
}

// A bed 20 d long and 4 d thick, settled for at most 3 sqrt(d/g).
sed::Bed short_bed() {
  sed::BedOptions b;
  b.domain.length_x = 20;
  b.domain.height_z = 50;
  b.thickness = 4;
  b.max_time = 3;
  return sed::prepare_bed(b);
}

bool identical(const sed::Array<double>& a, const sed::Array<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

bool identical(const sed::Grains& a, const sed::Grains& b) {
  return identical(a.x, b.x) && identical(a.y, b.y) && identical(a.z, b.z) && identical(a.vx, b.vx) &&
         identical(a.vz, b.vz) && identical(a.wy, b.wy) && identical(a.fx, b.fx) && identical(a.tz, b.tz);
}

}  // namespace

TEST_CASE("two runs with the same seed give identical bytes", "[determinism]") {
  const auto a = sheared(1, 3), b = sheared(1, 3);
  CHECK(identical(a, b));
  const auto c = sheared(1, 4);
  CHECK_FALSE(identical(a, c));
}

TEST_CASE("one and two threads give identical bytes", "[determinism][threads]") {
  CHECK(identical(sheared(1, 3), sheared(2, 3)));
}

TEST_CASE("stepping in chunks gives the same bytes as stepping at once", "[determinism]") {
  const auto bed = short_bed();
  sed::SimulationOptions o;
  o.domain = bed.domain;
  auto run = [&](std::initializer_list<std::size_t> chunks) {
    sed::Simulation sim(o, bed.grains);
    sim.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.5, 0.4));
    for (auto c : chunks) sim.step(c);
    return sim.grains();
  };
  const auto once = run({600});
  CHECK(identical(once, run({1, 299, 300})));
  CHECK(identical(once, run({200, 200, 200})));
}

namespace {

// A sheared bed with every mobile grain's rotation either switched off (rotation = false: the
// rotation-free pair kernel, scatter and kick) or locked (rotation on, 1/I = 0: w stays exactly 0
// through the general loops). The two are the same physics, so the same bytes (up to the sign of
// zeros: -0.0 and +0.0 compare equal here).
sed::Grains sheared_without_spin(bool rotation_switch, int threads, bool sleep) {
  sed::BedOptions b;
  b.domain.length_x = 30;
  b.domain.height_z = 50;
  b.thickness = 5;
  b.seed = 5;
  b.max_time = 5;
  b.threads = threads;
  const auto bed = sed::prepare_bed(b);
  sed::SimulationOptions o;
  o.domain = bed.domain;
  o.threads = threads;
  o.contact.rolling_friction = 0.1;  // the rolling spring too: it sees no relative rotation either way
  o.sleep.enabled = sleep;
  sed::Grains g = bed.grains;
  for (auto* w : {&g.wx, &g.wy, &g.wz}) std::fill(w->begin(), w->end(), 0.0);
  if (rotation_switch)
    o.rotation = false;
  else
    std::fill(g.inv_inertia.begin(), g.inv_inertia.end(), 0.0);
  sed::Simulation sim(o, g);
  sim.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.5, 0.3));
  sim.step(2000);
  return sim.grains();
}

bool equal_values(const sed::Array<double>& a, const sed::Array<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
}

}  // namespace

TEST_CASE("rotation switched off runs exactly as rotation locked by infinite inertia", "[determinism][rotation]") {
  for (const bool sleep : {false, true})
    for (const int threads : {1, 2}) {
      CAPTURE(sleep, threads);
      const auto off = sheared_without_spin(true, threads, sleep), locked = sheared_without_spin(false, threads, sleep);
      CHECK(equal_values(off.x, locked.x));
      CHECK(equal_values(off.z, locked.z));
      CHECK(equal_values(off.vx, locked.vx));
      CHECK(equal_values(off.vz, locked.vz));
      double moved = 0.0, spin = 0.0;
      for (std::size_t i = 0; i < off.size(); ++i) {
        moved = std::max(moved, std::fabs(off.vx[i]));
        spin = std::max({spin, std::fabs(off.wx[i]), std::fabs(off.wy[i]), std::fabs(off.wz[i])});
      }
      CHECK(moved > 0.1);   // the top of the bed is sheared: contacts with tangential loads
      CHECK(spin == 0.0);   // and no grain spins
    }
}

TEST_CASE("restoring a spinning state with rotation switched off stops every spin", "[determinism][rotation]") {
  const auto bed = short_bed();
  sed::SimulationOptions o;
  o.domain = bed.domain;
  sed::Simulation spinning(o, bed.grains);
  spinning.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.5, 0.3));
  spinning.step(500);
  double before = 0.0;
  for (double w : spinning.grains().wy) before = std::max(before, std::fabs(w));
  REQUIRE(before > 0.01);
  o.rotation = false;
  sed::Simulation off(o, bed.grains);
  off.restore(spinning.grains(), spinning.time(), spinning.steps(), spinning.contact_history());
  off.step(10);
  for (const auto* w : {&off.grains().wx, &off.grains().wy, &off.grains().wz})
    for (double v : *w) REQUIRE(v == 0.0);
}
