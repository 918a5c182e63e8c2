// Same scene + same seed + same thread count = bit-identical results (and in fact any thread count).
#include <cstring>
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
  sed::BedOptions b;
  b.domain.length_x = 20;
  b.domain.height_z = 50;
  b.thickness = 4;
  b.max_time = 3;
  const auto bed = sed::prepare_bed(b);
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
