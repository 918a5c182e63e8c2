// The open channel (fluid.top = "free-surface"): a flow driven by its own weight down a slope, with
// no stress at the water surface. Against the laminar (Poiseuille half-channel) solution, the log
// law up to the surface that the damped mixing length gives, the momentum balance with a bed of
// grains, and a flume scene built from a slope and a water depth.
#include <cmath>
#include <memory>

#include "../catch_compat.hpp"
#include "../helpers.hpp"
#include "libsed/bed.hpp"
#include "libsed/fluid/coupled_fluid.hpp"
#include "libsed/fluid/transient_column.hpp"
#include "libsed/scene.hpp"
#include "libsed/simulation.hpp"

using namespace sed;
using namespace sed::fluid;

TEST_CASE("laminar open channel: tau = B (H - z) and the half-Poiseuille profile", "[fluid][open-channel]") {
  TransientColumnOptions t;
  t.closure.closure = "laminar";
  t.nu = 2.0;
  t.rho = 1.5;
  t.dz = 0.05;
  t.cells = 400;  // H = 20
  t.body_force = 0.3;
  t.top_stress = 0.0;
  t.rho_ustar2 = t.body_force * t.cells * t.dz;  // the bed stress, as the scale
  TransientColumn c(t);
  c.solve_steady(1e-13);
  const double H = t.cells * t.dz, a = t.body_force / (t.rho * t.nu);
  const auto tau = c.face_stress();
  const auto faces = c.face_velocity();
  for (std::size_t j = 0; j <= t.cells; ++j) {
    const double z = j * t.dz;
    REQUIRE(tau[j] == Approx(t.body_force * (H - z)).margin(1e-10));  // the discrete momentum balance
    // second order: u = a (H z - z^2/2) within O(dz^2) (the wall face is a half cell)
    REQUIRE(faces[j] == Approx(a * (H * z - 0.5 * z * z)).epsilon(2e-3).margin(a * t.dz * t.dz));
  }
  CHECK(tau.back() == 0.0);
  CHECK(faces.back() == Approx(0.5 * a * H * H).epsilon(1e-3));  // the surface velocity
}

TEST_CASE("turbulent open channel: the damped mixing length keeps the log law up to the surface", "[fluid][open-channel]") {
  // Wall units: nu = 1, u* = 1 at the wall, depth h+ = 2000: tau = 1 - z/h.
  for (bool damped : {true, false}) {
    TransientColumnOptions t;
    t.closure.closure = "duran";
    t.dz = 0.25;
    t.cells = 8000;
    t.body_force = 1.0 / (t.cells * t.dz);
    t.top_stress = 0.0;
    t.free_surface_damping = damped;
    TransientColumn c(t);
    c.solve_steady(1e-12, 400);
    const auto u = c.face_velocity();
    auto intercept = [&](double zp) { return u[static_cast<std::size_t>(zp / t.dz)] - std::log(zp) / 0.4; };
    const double B = intercept(100.0);
    INFO("damped " << damped << ": B(100) = " << B << ", B(1000) = " << intercept(1000.0) << ", B(1800) = "
                   << intercept(1800.0));
    CHECK(B == Approx(4.97).margin(0.1));  // the clear-water value u+(100) = 16.48 of an unbounded column
    if (damped) {
      // the log law holds up to the surface, its intercept near the unbounded column's 5.15
      CHECK(intercept(1000.0) == Approx(5.15).margin(0.1));
      CHECK(std::fabs(intercept(1800.0) - intercept(1000.0)) < 0.05);
    } else {
      // without damping du/dz = u* sqrt(1 - z/h) / (kappa z) below the log law: a deficit
      CHECK(intercept(1800.0) - intercept(1000.0) < -0.5);
    }
    const auto tau = c.face_stress();
    CHECK(tau.back() == 0.0);
    CHECK(tau.front() == Approx(1.0).epsilon(1e-9));
  }
}

TEST_CASE("open channel over a fixed rough bed: the bed takes the water's weight along the slope", "[fluid][open-channel]") {
  Bed bed;
  const Grains fixed_bed = sedtest::fixed_rough_bed(bed, 5.0, 3);
  FluidOptions f;  // s = 2, R = 10
  f.top = "free-surface";
  f.slope = 0.01;
  f.height = bed.surface_height + 30.0;
  f.update_interval = 1;
  SimulationOptions o;
  o.domain = bed.domain;
  o.density_ratio = f.density_ratio;
  Simulation sim(o, fixed_bed);
  auto fluid = std::make_shared<CoupledFluid>(f, bed.domain.area());
  sim.add_force_term(fluid);
  sim.step(15);
  const auto& tau = fluid->fluid_stress();
  const auto& phi = fluid->phi();
  const double B = f.rho_f() * f.slope, dz = f.dz;
  // tau_f(z) = B int_z^H (1 - phi) - int_z^H F_x, face by face, F_x = K (u - u_p) of each layer
  double weight = 0.0, drag = 0.0;
  const auto& K = fluid->conductance();
  const auto& u = fluid->column().u();
  for (std::size_t q = phi.size(); q-- > 0;) {
    weight += B * std::max(1.0 - phi[q], 0.1) * dz;
    drag += K[q] * u[q] * dz;
    REQUIRE(tau[q] == Approx(weight - drag).margin(1e-9 * B * f.height));
  }
  CHECK(tau.back() == 0.0);
  // the grains take the water's weight: at the bottom wall less than 1 % of it is left
  CHECK(std::fabs(tau.front()) < 1e-2 * weight);
  // above the bed, tau is the weight of the water above: B (H - z), H the top face
  const double H = fluid->z().back();
  const std::size_t mid = static_cast<std::size_t>((bed.surface_height + 15.0) / dz);
  CHECK(tau[mid] == Approx(B * (H - mid * dz)).epsilon(1e-9));
}

TEST_CASE("a flume scene from slope and depth: its Shields number, tilted gravity, transport", "[fluid][open-channel][scene]") {
  auto scene = scene_preset("paper-water", 0.3, "small");
  scene.fluid.top = "free-surface";
  scene.fluid.slope = 0.02;
  scene.fluid.water_depth = 15.0;  // Theta = S h / (s - 1) = 0.3
  scene.simulation.threads = 2;
  scene.bed.threads = 2;
  auto run = build_run(scene);
  const auto& f = run.fluid->options();
  CHECK(f.shields == Approx(0.3));
  CHECK(f.height == Approx(run.bed.surface_height + 15.0));
  const auto& so = run.simulation->options();
  CHECK(so.gravity_x == 0.02);
  CHECK(so.gravity_z == Approx(-std::sqrt(1.0 - 0.02 * 0.02)));
  run.simulation->run_until(20.0);
  const Grains& g = run.simulation->grains();
  double q = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.fixed[i]) q += M_PI / 6 * std::pow(g.diameter[i], 3) * g.vx[i];
  const double Q = q / (run.bed.domain.area() * run.bed.volume_fraction);
  INFO("Q = " << Q);
  CHECK(Q > 0.05);  // above threshold (0.12 for s = 2): the flume transports
  CHECK(run.fluid->fluid_stress().back() == 0.0);
  scene.fluid.slope = 0.0;
  CHECK_THROWS_WITH(scene.validate(), Catch::Matchers::Contains("fluid.slope = 0"));
  scene.fluid.slope = 0.02;
  scene.fluid.water_depth = 500.0;
  CHECK_THROWS_WITH(scene.validate(), Catch::Matchers::Contains("fluid.water_depth = 500"));
  scene.fluid.top = "lid";
  CHECK_THROWS_WITH(scene.validate(), Catch::Matchers::Contains("'free-surface'"));
}
