// Coulomb friction and rolling resistance on an incline (tilted gravity over the flat floor),
// against the analytic rigid-body motion; energy never increases in oblique frictional impacts.
#include <cmath>
#include <vector>

#include "../catch_compat.hpp"
#include "../helpers.hpp"

using sed::Grains;
using sed::Simulation;

namespace {

struct Motion {
  double acceleration;  // least-squares fit of x(t) = x0 + v0 t + a t^2 / 2 over the window
  double max_excursion;  // largest |x - x_start| over the window
};

// One grain of diameter 1 resting on the floor, gravity tilted by alpha (down-slope = +x).
Motion incline(double tan_alpha, sed::contact::ContactOptions c, bool lock_rotation, double t_settle = 2.0,
               double window = 4.0, bool rotation = true) {
  auto o = sedtest::free_space();
  o.contact = c;
  o.rotation = rotation;
  const double alpha = std::atan(tan_alpha);
  o.gravity_x = std::sin(alpha);
  o.gravity_z = -std::cos(alpha);
  Grains g;
  const double m = 1.0, kn = c.normal_stiffness;
  g.add(5.0, 10.0, 0.5 - m * std::cos(alpha) / kn, 1.0);  // at its static overlap
  if (lock_rotation) g.inv_inertia[0] = 0.0;
  Simulation sim(o, g);
  sim.run_until(t_settle);
  std::vector<double> t, x;
  const double x_start = sim.grains().x[0];
  double excursion = 0;
  while (sim.time() < t_settle + window) {
    sim.step();
    t.push_back(sim.time() - t_settle);
    x.push_back(sim.grains().x[0]);
    excursion = std::max(excursion, std::fabs(x.back() - x_start));
  }
  // Least squares for x = c0 + c1 t + c2 t^2 (normal equations, 3x3).
  double S[5] = {0, 0, 0, 0, 0}, B[3] = {0, 0, 0};
  for (std::size_t k = 0; k < t.size(); ++k) {
    double p = 1;
    for (int e = 0; e < 5; ++e) S[e] += p, p *= t[k];
    B[0] += x[k], B[1] += x[k] * t[k], B[2] += x[k] * t[k] * t[k];
  }
  double A[3][4] = {{S[0], S[1], S[2], B[0]}, {S[1], S[2], S[3], B[1]}, {S[2], S[3], S[4], B[2]}};
  for (int col = 0; col < 3; ++col)
    for (int r = col + 1; r < 3; ++r) {
      const double f = A[r][col] / A[col][col];
      for (int k = col; k < 4; ++k) A[r][k] -= f * A[col][k];
    }
  double sol[3];
  for (int r = 2; r >= 0; --r) {
    double s = A[r][3];
    for (int k = r + 1; k < 3; ++k) s -= A[r][k] * sol[k];
    sol[r] = s / A[r][r];
  }
  return {2.0 * sol[2], excursion};
}

sed::contact::ContactOptions frictional() {
  sed::contact::ContactOptions c;
  c.friction = 0.5;
  c.tangential_damping_ratio = 0.5;  // damps the start-up oscillation of the tangential spring
  return c;
}

}  // namespace

TEST_CASE("Coulomb: a non-rotating grain sticks below tan(alpha) = mu and slides above", "[contact][friction]") {
  const auto c = frictional();
  SECTION("sticks at tan(alpha) = 0.45") {
    const auto m = incline(0.45, c, true);
    CHECK(m.max_excursion < 1e-3);
    CHECK(std::fabs(m.acceleration) < 1e-5);
  }
  SECTION("slides at tan(alpha) = 0.6 with a = g (sin - mu cos)") {
    const double a = std::atan(0.6);
    const auto m = incline(0.6, c, true);
    CHECK(m.acceleration == Approx(std::sin(a) - 0.5 * std::cos(a)).epsilon(1e-3));
  }
}

TEST_CASE("rotation switched off: the grain slides as a locked one, a = g (sin - mu cos), never spins", "[contact][friction]") {
  const auto c = frictional();
  const double a = std::atan(0.6);
  const auto m = incline(0.6, c, false, 2.0, 4.0, false);  // a free sphere would roll at 5/7 g sin
  CHECK(m.acceleration == Approx(std::sin(a) - 0.5 * std::cos(a)).epsilon(1e-3));
  const auto rest = incline(0.45, c, false, 2.0, 4.0, false);
  CHECK(rest.max_excursion < 1e-3);  // and sticks below tan = mu, where a free sphere would roll away
}

TEST_CASE("Coulomb: a free sphere rolls without slip below tan(alpha) = 7 mu / 2, slides above", "[contact][friction]") {
  const auto c = frictional();
  SECTION("rolls: a = 5/7 g sin(alpha)") {
    const auto m = incline(0.6, c, false);
    CHECK(m.acceleration == Approx(5.0 / 7.0 * std::sin(std::atan(0.6))).epsilon(2e-3));
  }
  SECTION("slides and spins: a = g (sin - mu cos)") {
    const double a = std::atan(2.0);
    const auto m = incline(2.0, c, false);
    CHECK(m.acceleration == Approx(std::sin(a) - 0.5 * std::cos(a)).epsilon(1e-3));
  }
}

TEST_CASE("rolling resistance: rests below tan(alpha) = mu_r, rolls with a = g (sin - mu_r cos) / 1.4", "[contact][rolling]") {
  auto c = frictional();
  c.rolling_friction = 0.1;
  c.rolling_damping = 0.5;
  SECTION("linear") {}
  SECTION("hertz-mindlin") { c.law = "hertz-mindlin"; }
  // The grain starts at the static overlap of the linear law; Hertz settles first.
  const auto rest = incline(0.07, c, false, 3.0);
  CHECK(std::fabs(rest.acceleration) < 1e-4);
  CHECK(rest.max_excursion < 5e-3);
  const double a = std::atan(0.2);
  const auto roll = incline(0.2, c, false, 3.0);
  CHECK(roll.acceleration == Approx((std::sin(a) - 0.1 * std::cos(a)) / 1.4).epsilon(5e-3));
}

TEST_CASE("oblique frictional impacts never increase the kinetic energy", "[contact][friction][energy]") {
  auto o = sedtest::free_space();
  o.contact.restitution = 1.0;  // no normal dissipation: only friction can change the energy
  o.contact.friction = 0.3;
  // Fine step: the integrator's own error at the contact onset (~1e-3 at t_c/20 for an elastic
  // impact) must not mask what friction does.
  o.time_step_fraction = 1.0 / 400;
  for (int k = 0; k < 24; ++k) {
    const double b = -0.92 + 1.84 * k / 23.0;  // impact parameter; contact distance 0.95
    const double spin = (k % 3 - 1) * 5.0;
    Grains g;
    g.add(10.0, 10.0, 10.0, 1.0, true);
    g.add(8.5, 10.0, 10.0 + b, 0.9);
    g.vx[1] = 1.0;  // moving along +x: oblique incidence
    g.wy[1] = spin;
    Simulation sim(o, g);
    const double e0 = sim.kinetic_energy();
    double e_max = e0;
    for (int s = 0; s < 20000; ++s) {
      sim.step();
      e_max = std::max(e_max, sim.kinetic_energy() + sim.potential_energy());
    }
    INFO("impact parameter " << b << " spin " << spin);
    CHECK(sim.kinetic_energy() <= e0 * (1 + 1e-5));
    CHECK(e_max <= e0 * (1 + 1e-4));  // during contact, within the integrator's O(dt^2) wiggle
    // Spinning grains, and grazing impacts (tan(theta) > 7 mu (1 + e) / 2, i.e. |b| > 0.86 here),
    // slide during the contact and must lose energy.
    if (spin != 0 || std::fabs(b) > 0.88) CHECK(sim.kinetic_energy() < e0 * (1 - 1e-4));
  }
}
