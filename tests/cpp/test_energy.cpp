// Conservation: an elastic, frictionless dense granular gas keeps its total energy.
#include <cmath>

#include "catch_compat.hpp"
#include "libsed/rng.hpp"
#include "libsed/simulation.hpp"

TEST_CASE("zero damping, zero friction: energy drift < 1e-5 over 1e5 steps of a dense gas", "[energy]") {
  sed::SimulationOptions o;
  o.domain.length_x = 8;
  o.domain.width_y = 8;
  o.domain.height_z = 8;
  o.domain.top = "lid";
  o.domain.bottom = "flat";
  o.gravity_z = -1.0;
  o.contact.normal_damping = 0.0;
  o.contact.friction = 0.0;
  // Each contact that begins or ends inside a step costs the velocity-Verlet integrator an O(dt^3)
  // energy error, and these add up as a random walk. Measured over 1e5 steps of this gas:
  // t_c/20: 6e-4, t_c/50: 2e-5, t_c/100: 1.4e-5, t_c/200: 1e-6 (relative).
  o.time_step_fraction = 1.0 / 200;
  sed::Rng rng(42);
  sed::Grains g;
  // ~30% volume fraction on a jittered lattice, random velocities.
  const int n = 6;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double d = rng.uniform(0.8, 1.2);
        g.add((i + 0.5) * 8.0 / n, (j + 0.5) * 8.0 / n, (k + 0.5) * 8.0 / n, d);
        g.vx.back() = rng.normal();
        g.vy.back() = rng.normal();
        g.vz.back() = rng.normal();
      }
  sed::Simulation sim(o, g);
  const double e0 = sim.kinetic_energy() + sim.potential_energy();
  double worst = 0;
  for (int block = 0; block < 100; ++block) {
    sim.step(1000);
    const double e = sim.kinetic_energy() + sim.potential_energy();
    worst = std::max(worst, std::fabs(e - e0) / e0);
  }
  INFO("steps " << sim.steps() << " rebuilds " << sim.neighbours().builds());
  CHECK(sim.steps() == 100000);
  CHECK(worst < 1e-5);
}
