// Bad input gets a clear error naming the parameter, its value and the allowed range.
#include <cmath>
#include <limits>
#include <string>

#include "catch_compat.hpp"
#include "helpers.hpp"
#include "libsed/bed.hpp"

namespace {

sed::Grains two_grains() {
  sed::Grains g;
  g.add(5, 5, 5, 1.0);
  g.add(7, 5, 5, 1.0);
  return g;
}

// The error must be a ParameterError whose message contains every fragment.
template <class F>
void expect_error(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    FAIL("no error was raised");
  } catch (const sed::ParameterError& e) {
    const std::string msg = e.what();
    INFO(msg);
    for (const auto& frag : fragments) CHECK(msg.find(frag) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("contact parameters are validated", "[validation]") {
  auto run = [](auto mutate) {
    auto o = sedtest::free_space(10);
    mutate(o);
    sed::Simulation sim(o, two_grains());
  };
  expect_error([&] { run([](auto& o) { o.contact.normal_stiffness = 0; }); }, {"contact.normal_stiffness", "= 0", "> 0"});
  expect_error([&] { run([](auto& o) { o.contact.normal_stiffness = -5; }); }, {"contact.normal_stiffness", "-5"});
  expect_error([&] { run([](auto& o) { o.contact.friction = -0.1; }); }, {"contact.friction", "-0.1", ">= 0"});
  expect_error([&] { run([](auto& o) { o.contact.restitution = 0; }); }, {"contact.restitution", "(0, 1]"});
  expect_error([&] { run([](auto& o) { o.contact.restitution = 1.5; }); }, {"contact.restitution", "1.5", "(0, 1]"});
  expect_error([&] { run([](auto& o) { o.contact.law = "hooke"; }); }, {"contact.law", "'hooke'", "'linear'", "'hertz-mindlin'"});
  expect_error([&] { run([](auto& o) { o.contact.normal_damping = 1000; }); }, {"contact.normal_damping", "overdamps"});
  expect_error([&] { run([](auto& o) { o.contact.poisson_ratio = 0.7; }); }, {"contact.poisson_ratio", "0.7"});
  expect_error([&] { run([](auto& o) { o.contact.friction = NAN; }); }, {"contact.friction", "finite"});
}

TEST_CASE("time step, box and grains are validated", "[validation]") {
  auto o = sedtest::free_space(10);
  expect_error([&] {
    auto p = o;
    p.time_step = 0.1;
    sed::Simulation sim(p, two_grains());
  }, {"time_step", "0.1", "stability bound", "must be <="});
  expect_error([&] {
    auto p = o;
    p.domain.length_x = 0.5;
    sed::Simulation sim(p, two_grains());
  }, {"domain.length_x", "0.5", "largest grain"});
  expect_error([&] {
    auto g = two_grains();
    g.x[1] = NAN;
    sed::Simulation sim(o, g);
  }, {"grain 1 x", "finite"});
  expect_error([&] {
    auto g = two_grains();
    g.vz[0] = INFINITY;
    sed::Simulation sim(o, g);
  }, {"grain 0 vz", "finite"});
  expect_error([&] {
    sed::Grains g;
    g.add(1, 1, 1, -1.0);
  }, {"grain diameter", "-1", "> 0"});
  expect_error([&] {
    auto p = o;
    p.threads = 0;
    sed::Simulation sim(p, two_grains());
  }, {"threads", "[1, 256]"});
  expect_error([&] {
    auto p = o;
    p.domain.top = "closed";
    sed::Simulation sim(p, two_grains());
  }, {"domain.top", "'open'", "'lid'"});
}

TEST_CASE("bed options are validated", "[validation][bed]") {
  sed::BedOptions b;
  b.domain.length_x = 10;
  b.domain.height_z = 5;
  b.grains = 100;
  expect_error([&] { sed::prepare_bed(b); }, {"bed.grains = 100", "do not fit"});
  b.grains = 0;
  b.thickness = -1;
  expect_error([&] { sed::prepare_bed(b); }, {"bed.thickness", "-1"});
  b.thickness = 2;
  b.grain_size.distribution = "gaussian";
  expect_error([&] { sed::prepare_bed(b); }, {"grain_size.distribution", "'uniform'", "'lognormal'"});
  b.grain_size.distribution = "uniform";
  b.grain_size.uniform_half_width = 1.0;
  expect_error([&] { sed::prepare_bed(b); }, {"grain_size.uniform_half_width", "[0, 1)"});
}

TEST_CASE("an unstable run stops with a diagnosis", "[validation][instability]") {
  auto o = sedtest::free_space(10);
  o.contact.normal_stiffness = 50;  // far too soft for the impact below
  sed::Grains g;
  g.add(4, 5, 5, 1.0);
  g.add(5.05, 5, 5, 1.0);
  g.vx[0] = 20;
  sed::Simulation sim(o, g);
  try {
    sim.step(2000);
    FAIL("no instability detected");
  } catch (const sed::InstabilityError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("grains 0 and 1") != std::string::npos);
    CHECK(msg.find("overlap") != std::string::npos);
    CHECK(msg.find("stable time step") != std::string::npos);
  }
  for (double v : sim.grains().x) CHECK(std::isfinite(v));
}

TEST_CASE("overlapping grains in the initial state are refused", "[validation]") {
  auto o = sedtest::free_space(10);
  sed::Grains g;
  g.add(5, 5, 5, 1.0);
  g.add(5.3, 5, 5, 1.0);
  expect_error([&] { sed::Simulation sim(o, g); }, {"initial configuration", "grains 0 and 1", "overlap by 0.7"});
}
