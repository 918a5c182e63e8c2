// The new law's tests: the registry lists it and builds it from its name, it has the Stokes limit
// and the standard drag curve's values, and a grain falling through still fluid in a simulation
// ends at the root of the law's force balance (so the grain's drag, and the fluid's momentum sink
// through the same DragForce, use it). Exits non-zero on a failure.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "libsed/drag/drag.hpp"
#include "libsed/drag/drag_term.hpp"
#include "libsed/simulation.hpp"

namespace {
int failures = 0;
void check(bool ok, const char* what, double got, double expected) {
  std::printf("%-58s %12.6g  expected %12.6g  %s\n", what, got, expected, ok ? "ok" : "FAILED");
  failures += ok ? 0 : 1;
}
bool near(double a, double b, double rel) { return std::fabs(a - b) <= rel * std::fabs(b); }
}  // namespace

int main() {
  using namespace sed;
  const auto names = drag::names();
  const bool listed = std::find(names.begin(), names.end(), "haider-levenspiel") != names.end();
  check(listed, "drag::names() lists haider-levenspiel", listed, 1);

  drag::DragOptions options;
  options.law = "haider-levenspiel";
  const drag::DragModel model = drag::make(options);
  check(std::holds_alternative<drag::HaiderLevenspiel>(model), "make() builds it from its name", 1, 1);

  // Stokes at small Re: C_d Re / 24 -> 1.
  const double stokes = drag::drag_coefficient(model, 1e-5) * 1e-5 / 24.0;
  check(near(stokes, 1.0, 1e-3), "Stokes limit: C_d Re / 24 at Re = 1e-5", stokes, 1.0);
  // The standard drag curve for spheres (Clift, Grace & Weber 1978, Table 5.2): C_d = 1.09 at
  // Re = 100, 0.41 at 1e4; Haider & Levenspiel state their fit within a few per cent.
  const double at100 = drag::drag_coefficient(model, 100.0), at1e4 = drag::drag_coefficient(model, 1e4);
  check(near(at100, 1.09, 0.03), "C_d at Re = 100 (standard curve 1.09, 3 %)", at100, 1.09);
  check(near(at1e4, 0.41, 0.03), "C_d at Re = 1e4 (standard curve 0.41, 3 %)", at1e4, 0.41);

  // A grain settling in water-like fluid (s = 2.65, R = 30): the simulated terminal velocity is the
  // root of the force balance (pi/8) rho_f d^2 C_d w^2 = (1 - 1/s) m g, found here by bisection.
  const double s = 2.65, R = 30.0, d = 1.0;
  const double nu = std::sqrt(s - 1.0) / R, rho_f = 6.0 / (M_PI * s);
  auto excess = [&](double w) {
    return M_PI / 8.0 * rho_f * d * d * drag::drag_coefficient(model, w * d / nu) * w * w - d * d * d * (1.0 - 1.0 / s);
  };
  double lo = 1e-9, hi = 1.0;
  while (excess(hi) < 0.0) hi *= 2.0;
  for (int k = 0; k < 200; ++k) (excess(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);
  const double root = 0.5 * (lo + hi);

  SimulationOptions o;
  o.domain.length_x = o.domain.width_y = o.domain.height_z = 10.0;
  o.domain.bottom = "flat";
  o.density_ratio = s;
  o.gravity_z = -1.0;
  Grains g;
  g.add(5.0, 5.0, 1e5, d);  // far above the floor: it falls freely
  Simulation sim(o, g);
  auto term = std::make_shared<drag::FluidDrag>(options, s, R);
  sim.add_force_term(term);
  const double relaxation = d * d * d / term->drag().conductance(d, root);  // m / k at the terminal state
  sim.run_until(30.0 * relaxation);
  check(near(-sim.grains().vz[0], root, 1e-6), "simulated terminal velocity [sqrt(g d)]", -sim.grains().vz[0], root);
  return failures == 0 ? 0 : 1;
}
