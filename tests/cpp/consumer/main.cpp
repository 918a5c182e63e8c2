// Uses the installed library: a head-on collision of two free grains must rebound with the
// analytic restitution of the linear spring-dashpot, exp(-eta t_c).
#include <cmath>
#include <cstdio>

#include "libsed/simulation.hpp"
#include "libsed/version.hpp"

int main() {
  sed::SimulationOptions o;
  o.domain.length_x = o.domain.width_y = o.domain.height_z = 20.0;
  o.domain.bottom = "flat";
  o.gravity_z = 0.0;
  o.time_step_fraction = 1.0 / 500;
  sed::Grains g;
  g.add(9.49, 10, 10, 1.0);
  g.add(10.5, 10, 10, 1.0);
  g.vx[0] = 0.5;
  g.vx[1] = -0.5;
  sed::Simulation sim(o, g);
  sim.run_until(0.3);
  const double e = sim.grains().vx[1] - sim.grains().vx[0];
  const double w0 = std::sqrt(5000.0 / 0.5), eta = 4.7;
  const double expected = std::exp(-eta * M_PI / std::sqrt(w0 * w0 - eta * eta));
  std::printf("libsed %s: restitution %.6f, analytic %.6f\n", sed::version(), e, expected);
  return std::fabs(e / expected - 1.0) < 1e-3 ? 0 : 1;
}
