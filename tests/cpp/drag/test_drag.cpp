// Drag laws: their limits, and single-grain settling at the root of each law's own force balance.
#include <cmath>
#include <functional>
#include <memory>

#include "../catch_compat.hpp"
#include "../helpers.hpp"
#include "libsed/drag/drag_term.hpp"

using namespace sed::drag;

namespace {

// Independent transcriptions of the drag coefficients C_d(Re), for the tests only.
double cd_ferguson_church(double re) { return std::pow(std::sqrt(0.5) + std::sqrt(24.0 / re), 2); }
double cd_stokes(double re) { return 24.0 / re; }
double cd_schiller_naumann(double re) { return re < 1000 ? 24.0 / re * (1 + 0.15 * std::pow(re, 0.687)) : 0.44; }
double cd_dallavalle(double re) { return std::pow(0.63 + 4.8 / std::sqrt(re), 2); }

// Root of (pi/8) rho_f d^2 C_d(w d / nu) w^2 = m g (1 - 1/s) with m = d^3, rho_f = 6/(pi s).
double settling_root(const std::function<double(double)>& cd, double d, double s, double R) {
  const double nu = std::sqrt(s - 1) / R, rho_f = 6.0 / (M_PI * s);
  auto excess = [&](double w) { return M_PI / 8 * rho_f * d * d * cd(w * d / nu) * w * w - d * d * d * (1 - 1 / s); };
  double lo = 1e-12, hi = 1.0;
  while (excess(hi) < 0) hi *= 2;
  for (int k = 0; k < 200; ++k) (excess(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

double simulated_settling(const std::string& law, double d, double s, double R) {
  auto o = sedtest::free_space(10.0);
  o.density_ratio = s;
  o.gravity_z = -1.0;
  sed::Grains g;
  g.add(5.0, 5.0, 1e5, d);
  sed::Simulation sim(o, g);
  DragOptions drag;
  drag.law = law;
  auto term = std::make_shared<FluidDrag>(drag, s, R);
  sim.add_force_term(term);
  // Run for many relaxation times m / k of the terminal state.
  const double w = terminal_velocity(term->drag(), d, s);
  const double tau = d * d * d / term->drag().conductance(d, w);
  sim.run_until(30.0 * tau);
  return -sim.grains().vz[0];
}

}  // namespace

TEST_CASE("drag registry: names and a clear error for an unknown law", "[drag]") {
  CHECK(names() == std::vector<std::string>{"dallavalle", "ferguson-church", "schiller-naumann", "stokes", "user"});
  DragOptions o;
  o.law = "newton";
  CHECK_THROWS_WITH(make(o), Catch::Matchers::Contains("drag.law = 'newton' is unknown") &&
                                 Catch::Matchers::Contains("'ferguson-church'"));
  o.law = "ferguson-church";
  o.c_inf = -1;
  CHECK_THROWS_AS(make(o), sed::ParameterError);
}

TEST_CASE("drag laws have their limits", "[drag]") {
  const auto fc = make(DragOptions{});
  CHECK(re_times_cd(fc, 0.0) == Approx(24.0));                // Stokes at small Re
  CHECK(drag_coefficient(fc, 1e12) == Approx(0.5).epsilon(1e-4));  // C_inf at large Re
  DragOptions dv;
  dv.law = "dallavalle";
  CHECK(drag_coefficient(make(dv), 1e12) == Approx(0.63 * 0.63).epsilon(1e-4));
  DragOptions st;
  st.law = "stokes";
  CHECK(drag_coefficient(make(st), 0.37) == Approx(24.0 / 0.37));
  for (double re : {0.01, 1.0, 50.0, 2000.0}) {
    CHECK(drag_coefficient(fc, re) == Approx(cd_ferguson_church(re)));
    CHECK(drag_coefficient(make(dv), re) == Approx(cd_dallavalle(re)));
  }
}

TEST_CASE("a single grain settles at the root of its drag law's force balance", "[drag][settling]") {
  const std::pair<const char*, std::function<double(double)>> laws[] = {
      {"ferguson-church", cd_ferguson_church},
      {"stokes", cd_stokes},
      {"schiller-naumann", cd_schiller_naumann},
      {"dallavalle", cd_dallavalle},
  };
  for (const auto& [law, cd] : laws)
    for (double R : {0.5, 300.0}) {  // Stokes regime (Re_s << 1) and Newton regime (Re_s >> 100)
      const double s = 2.65, d = 1.0;
      const double expected = settling_root(cd, d, s, R);
      INFO(law << " R = " << R << " w_s = " << expected);
      CHECK(simulated_settling(law, d, s, R) == Approx(expected).epsilon(1e-3));
    }
}

TEST_CASE("stiff drag (R = 0.01, s = 1.5) stays stable at the default DEM step", "[drag][settling]") {
  // The drag relaxation time m / k is about one default step here: an explicit drag would blow up;
  // the semi-implicit one settles at the root of the force balance.
  const double s = 1.5, R = 0.01, d = 1.0;
  auto o = sedtest::free_space(10.0);
  o.density_ratio = s;
  o.gravity_z = -1.0;
  sed::Grains g;
  g.add(5.0, 5.0, 1e3, d);
  sed::Simulation sim(o, g);
  DragOptions drag;
  auto term = std::make_shared<FluidDrag>(drag, s, R);
  sim.add_force_term(term);
  const double tau = d * d * d / term->drag().conductance(d, 0.0);
  INFO("relaxation time / step = " << tau / sim.time_step());
  CHECK(tau / sim.time_step() < 2.0);
  sim.run_until(0.2);
  CHECK(std::isfinite(sim.grains().vz[0]));
  CHECK(-sim.grains().vz[0] == Approx(settling_root(cd_ferguson_church, d, s, R)).epsilon(1e-3));
}

TEST_CASE("a user-defined drag law is the built-in one when it computes the same G(Re)", "[drag]") {
  DragOptions user;
  user.law = "user";
  user.user_re_times_cd = [](double re) {  // Ferguson & Church, written out
    const double a = std::sqrt(0.5 * re) + std::sqrt(24.0);
    return a * a;
  };
  const DragModel built_in = make(DragOptions{}), custom = make(user);
  for (double re : {0.0, 1e-3, 0.7, 13.0, 450.0}) CHECK(re_times_cd(custom, re) == re_times_cd(built_in, re));
  DragOptions missing;
  missing.law = "user";
  CHECK_THROWS_WITH(make(missing), Catch::Matchers::Contains("needs drag.user_re_times_cd"));
  user.user_re_times_cd = [](double) { return -1.0; };
  CHECK_THROWS_WITH(re_times_cd(make(user), 2.0), Catch::Matchers::Contains("= -1 is invalid"));
}
