// Head-on binary collisions against the analytic spring-dashpot solution and Hertz theory.
#include <algorithm>
#include <cmath>
#include <string>

#include "../catch_compat.hpp"
#include "../helpers.hpp"
#include "libsed/contact/registry.hpp"
#include "libsed/scene.hpp"

using sed::Grains;
using sed::Simulation;

namespace {

struct Collision {
  double contact_time;
  double restitution;
  double max_overlap;   // [d], the largest seen at the end of a step
  double peak_overlap;  // [d], Simulation::peak_overlap() after the collision
};

// Two grains approach along x at relative speed v (or one grain hits a fixed one).
Collision collide(sed::SimulationOptions o, double d1, double d2, double v, bool fixed_partner) {
  Grains g;
  const double gap = 0.02;
  const double x1 = 10.0 - 0.5 * (d1 + d2) / 2 - gap, x2 = 10.0 + 0.5 * (d1 + d2) / 2;
  g.add(x1, 10.0, 10.0, d1);
  g.add(x2, 10.0, 10.0, d2, fixed_partner);
  g.vx[0] = fixed_partner ? v : 0.5 * v;
  if (!fixed_partner) g.vx[1] = -0.5 * v;
  Simulation sim(o, g);
  auto overlap = [&] {
    const auto& s = sim.grains();
    return 0.5 * (s.diameter[0] + s.diameter[1]) - std::fabs(s.x[1] - s.x[0]);
  };
  double t_prev = sim.time(), f_prev = overlap(), t_start = -1, t_end = -1, f_max = 0;
  while (t_end < 0 && sim.time() < 10.0) {
    sim.step();
    const double f = overlap();
    f_max = std::max(f_max, f);
    if (t_start < 0 && f_prev <= 0 && f > 0) t_start = sedtest::crossing(t_prev, f_prev, sim.time(), f);
    if (t_start >= 0 && f_prev > 0 && f <= 0) t_end = sedtest::crossing(t_prev, f_prev, sim.time(), f);
    t_prev = sim.time();
    f_prev = f;
  }
  REQUIRE(t_end > 0);
  sim.step(5);
  const auto& s = sim.grains();
  const double v_after = s.vx[1] - s.vx[0];
  return {t_end - t_start, v_after / v, f_max, sim.peak_overlap()};
}

struct LinearTheory {
  double tc, e;
};
LinearTheory linear_theory(double k, double gamma, double m_eff) {
  const double w0 = std::sqrt(k / m_eff), eta = gamma / (2 * m_eff);
  const double tc = M_PI / std::sqrt(w0 * w0 - eta * eta);
  return {tc, std::exp(-eta * tc)};
}

}  // namespace

TEST_CASE("linear spring-dashpot: restitution and contact time of two free grains", "[contact][linear]") {
  auto o = sedtest::free_space();
  const auto th = linear_theory(5000.0, 4.7, 0.5);
  CHECK(th.e == Approx(0.8626).epsilon(1e-3));  // the value attributed to Duran et al. 2012
  SECTION("fine step t_c/500: 1e-3") {
    o.time_step_fraction = 1.0 / 500;
    const auto c = collide(o, 1.0, 1.0, 1.0, false);
    CHECK(c.contact_time == Approx(th.tc).epsilon(1e-3));
    CHECK(c.restitution == Approx(th.e).epsilon(1e-3));
  }
  SECTION("default step t_c/20: 2%") {
    const auto c = collide(o, 1.0, 1.0, 1.0, false);
    CHECK(c.contact_time == Approx(th.tc).epsilon(0.02));
    CHECK(c.restitution == Approx(th.e).epsilon(0.02));
  }
}

TEST_CASE("linear spring-dashpot: a grain against a fixed grain", "[contact][linear]") {
  auto o = sedtest::free_space();
  o.time_step_fraction = 1.0 / 500;
  const auto th = linear_theory(5000.0, 4.7, 1.0);
  CHECK(th.e == Approx(0.90).epsilon(2e-3));
  const auto c = collide(o, 1.0, 1.0, 1.0, true);
  CHECK(c.contact_time == Approx(th.tc).epsilon(1e-3));
  CHECK(c.restitution == Approx(th.e).epsilon(1e-3));
  CHECK(sed::contact::binary_contact_time(o.contact, 1.0, 1.0, true) == Approx(th.tc).epsilon(1e-12));
}

TEST_CASE("linear law with a restitution coefficient reproduces it for any pair", "[contact][linear]") {
  auto o = sedtest::free_space();
  o.contact.restitution = 0.6;
  // The dashpot sees half-step velocities, an error of order eta dt: strong damping needs a finer
  // step for 1e-3 (t_c/500 gives 1.3e-3 here).
  o.time_step_fraction = 1.0 / 1000;
  for (double d2 : {0.8, 1.0, 1.2}) {
    const auto c = collide(o, 1.0, d2, 2.0, false);
    CHECK(c.restitution == Approx(0.6).epsilon(1e-3));
  }
  const auto c = collide(o, 0.9, 1.1, 0.5, true);
  CHECK(c.restitution == Approx(0.6).epsilon(1e-3));
}

TEST_CASE("hertz-mindlin: contact time against Hertz theory", "[contact][hertz]") {
  auto o = sedtest::free_space();
  o.contact.law = "hertz-mindlin";
  o.contact.normal_damping = 0.0;
  o.contact.young_modulus = 1e5;
  o.contact.poisson_ratio = 0.25;
  const double v = 2.0;
  o.contact.reference_velocity = v;
  o.time_step_fraction = 1.0 / 200;
  const double e_eff = 1e5 / (2 * (1 - 0.25 * 0.25));
  for (double d2 : {1.0, 0.8}) {
    const double m1 = 1.0, m2 = d2 * d2 * d2, m_eff = m1 * m2 / (m1 + m2);
    const double r_eff = 0.5 * 0.5 * d2 / (0.5 + 0.5 * d2);
    // Johnson (1985): delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^{2/5}, t_c = 2.9432 delta_max / v.
    const double dmax = std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
    const double tc = 2.9432 * dmax / v;
    const auto c = collide(o, 1.0, d2, v, false);
    CHECK(c.contact_time == Approx(tc).epsilon(0.01));
    CHECK(c.restitution == Approx(1.0).epsilon(1e-3));
  }
}

TEST_CASE("hertz-mindlin with a restitution coefficient: e independent of the impact speed", "[contact][hertz]") {
  // Tsuji et al. (1992): with gamma_n = 2 sqrt(5/6) beta sqrt(S_n m*), the damped Hertz oscillator
  // has one restitution at every impact speed (a constant dashpot would not).
  auto o = sedtest::free_space();
  o.contact.law = "hertz-mindlin";
  o.contact.restitution = 0.7;
  o.time_step_fraction = 1.0 / 400;
  for (double v : {0.5, 2.0, 8.0}) {
    o.contact.reference_velocity = v;  // the default step follows the impact speed
    const auto c = collide(o, 1.0, 1.0, v, false);
    INFO("impact speed " << v);
    CHECK(c.restitution == Approx(0.7).epsilon(1e-3));
  }
}

TEST_CASE("impact_overlap: the largest overlap of an undamped head-on impact, linear and Hertz", "[contact]") {
  for (const std::string law : {"linear", "hertz-mindlin"}) {
    auto o = sedtest::free_space();
    o.contact.law = law;
    o.contact.normal_damping = 0.0;
    o.contact.normal_stiffness = 1e4;
    o.contact.young_modulus = 1e5;
    o.contact.reference_velocity = 3.0;
    o.time_step_fraction = 1.0 / 200;
    const auto c = collide(o, 1.0, 1.0, 3.0, false);
    INFO(law);
    CHECK(c.max_overlap == Approx(sed::contact::impact_overlap(o.contact, 1.0, 3.0)).epsilon(2e-3));
  }
  CHECK(sed::contact::impact_overlap(sed::contact::ContactOptions{}, 1.0, 2.0) ==
        Approx(2.0 * std::sqrt(0.5 / 5000.0)));  // v sqrt(m*/k_n), the default k_n
}

TEST_CASE("peak_overlap: the largest overlap of an impact, against the damped oscillator and Hertz", "[contact]") {
  // x'' + 2 zeta w0 x' + w0^2 x = 0 from x = 0, x' = v: x_max = v / w0 exp(-zeta / sqrt(1 - zeta^2)
  // atan(sqrt(1 - zeta^2) / zeta)) (an undamped spring: v / w0 = v sqrt(m* / k)).
  auto o = sedtest::free_space();
  o.time_step_fraction = 1.0 / 1000;
  for (const double restitution : {1.0, 0.86, 0.5}) {
    o.contact.restitution = restitution;
    const double v = 3.0, m_eff = 0.5, k = o.contact.normal_stiffness;
    const double w0 = std::sqrt(k / m_eff);
    const double zeta = -std::log(restitution) / std::sqrt(M_PI * M_PI + std::log(restitution) * std::log(restitution));
    const double x_max = zeta == 0.0 ? v / w0
                                     : v / w0 * std::exp(-zeta / std::sqrt(1 - zeta * zeta) *
                                                         std::atan(std::sqrt(1 - zeta * zeta) / zeta));
    const auto c = collide(o, 1.0, 1.0, v, false);
    INFO("restitution " << restitution);
    CHECK(c.peak_overlap == Approx(x_max).epsilon(2e-3));
    CHECK(c.peak_overlap == Approx(c.max_overlap).epsilon(1e-12));  // the step-end positions it was taken at
  }
  SECTION("hertz-mindlin, Johnson's delta_max") {
    o.contact.law = "hertz-mindlin";
    o.contact.restitution = 1.0;
    o.contact.young_modulus = 1e5;
    o.contact.poisson_ratio = 0.25;
    const double v = 2.0, e_eff = 1e5 / (2 * (1 - 0.25 * 0.25)), m_eff = 0.5, r_eff = 0.25;
    o.contact.reference_velocity = v;
    const double dmax = std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
    CHECK(collide(o, 1.0, 1.0, v, false).peak_overlap == Approx(dmax).epsilon(2e-3));
  }
  SECTION("a grain dropped on the floor: the wall's overlap, and reset_peak_overlap()") {
    o.gravity_z = -1.0;
    o.time_step_fraction = 1.0 / 200;
    o.contact.restitution = 0.1;
    Grains g;
    g.add(10.0, 10.0, 0.5 + 2.0, 1.0);  // falls 2 d: hits at v = 2
    Simulation sim(o, g);
    {  // loads evaluated at construction are not a step: they do not count
      Grains pressed;
      pressed.add(10.0, 10.0, 0.495, 1.0);
      Simulation on_floor(o, pressed);
      CHECK(on_floor.peak_overlap() == 0.0);
      on_floor.step();
      CHECK(on_floor.peak_overlap() > 0.004);
    }
    double seen = 0.0;
    while (sim.time() < 2.5) {
      sim.step();
      seen = std::max(seen, 0.5 - sim.grains().z[0]);
    }
    REQUIRE(seen > 0.0);
    CHECK(sim.peak_overlap() == Approx(seen).epsilon(1e-12));
    sim.reset_peak_overlap();
    CHECK(sim.peak_overlap() == 0.0);
    sim.step(20000);  // 3.9 sqrt(d/g) later it rests on the floor, at the static overlap
    CHECK(sim.peak_overlap() < 0.5 * seen);
    CHECK(sim.peak_overlap() > 0.0);
  }
}

TEST_CASE("the accurate settings keep every pair's restitution and halve its contact time", "[contact][scene]") {
  // The stiffness 4 k_0 with the dashpot scaled by 2 (paper-water) or the restitution kept
  // (paper-air): each pair's damping ratio is the paper's, so e is unchanged and t_c ~ k^(-1/2).
  for (const std::string preset : {"paper-water", "paper-air"}) {
    const auto paper = sed::scene_preset(preset, preset == "paper-air" ? 0.01 : 0.3, "small");
    const auto accurate = sed::scene_preset(preset, preset == "paper-air" ? 0.01 : 0.3, "small", "accurate");
    for (const double d2 : {0.8, 1.0, 1.2}) {
      INFO(preset << ", diameters 1 and " << d2);
      auto o = sedtest::free_space();
      o.contact = paper.bed.contact;
      o.time_step_fraction = 1.0 / 500;  // the integrator's own error below 1e-3
      const auto a = collide(o, 1.0, d2, 1.0, false);
      o.contact = accurate.bed.contact;
      const auto b = collide(o, 1.0, d2, 1.0, false);
      CHECK(b.restitution == Approx(a.restitution).epsilon(2e-3));
      CHECK(b.contact_time == Approx(0.5 * a.contact_time).epsilon(2e-3));
    }
  }
}
