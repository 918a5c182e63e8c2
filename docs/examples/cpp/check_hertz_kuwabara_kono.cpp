// The new contact law's tests: the registry lists it and builds it from its name, it refuses to
// run without the restitution it is calibrated on, and simulated head-on collisions of two grains
// (the simulation's own contact loop) give that restitution at the reference speed, the contact
// time the model reports for the time step, and the viscoelastic speed dependence
// 1 - e ~ v^{1/5} (Brilliantov et al. 1996; Schwager & Poeschel 1998). Exits non-zero on a failure.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "libsed/contact/registry.hpp"
#include "libsed/error.hpp"
#include "libsed/simulation.hpp"

namespace {
int failures = 0;
void check(bool ok, const char* what, double got, double expected) {
  std::printf("%-58s %12.6g  expected %12.6g  %s\n", what, got, expected, ok ? "ok" : "FAILED");
  failures += ok ? 0 : 1;
}
bool near(double a, double b, double rel) { return std::fabs(a - b) <= rel * std::fabs(b); }

struct Collision {
  double restitution, duration;
};
// Two free grains of diameter 1 meet head-on at speed v in empty space (no gravity).
Collision collide(const sed::contact::ContactOptions& contact, double v) {
  sed::SimulationOptions o;
  o.domain.length_x = o.domain.width_y = o.domain.height_z = 20.0;
  o.domain.bottom = "flat";
  o.gravity_z = 0.0;
  o.contact = contact;
  o.time_step_fraction = 1.0 / 400;
  sed::Grains g;
  g.add(9.49, 10.0, 10.0, 1.0);
  g.add(10.5, 10.0, 10.0, 1.0);
  g.vx[0] = 0.5 * v;
  g.vx[1] = -0.5 * v;
  sed::Simulation sim(o, g);
  auto overlap = [&] { return 1.0 - (sim.grains().x[1] - sim.grains().x[0]); };
  double t0 = -1, t1 = -1, t_prev = 0, f_prev = overlap();
  while (t1 < 0 && sim.time() < 100.0) {
    sim.step();
    const double f = overlap(), t = sim.time();
    if (t0 < 0 && f_prev <= 0 && f > 0) t0 = t_prev + (t - t_prev) * f_prev / (f_prev - f);
    if (t0 >= 0 && f_prev > 0 && f <= 0) t1 = t_prev + (t - t_prev) * f_prev / (f_prev - f);
    t_prev = t, f_prev = f;
  }
  sim.step(5);
  return {(sim.grains().vx[1] - sim.grains().vx[0]) / v, t1 - t0};
}
}  // namespace

int main() {
  using namespace sed;
  const auto names = contact::names();
  const bool listed = std::find(names.begin(), names.end(), "hertz-kuwabara-kono") != names.end();
  check(listed, "contact::names() lists hertz-kuwabara-kono", listed, 1);

  contact::ContactOptions options;
  options.law = "hertz-kuwabara-kono";
  bool refused = false;
  try {
    contact::make(options);  // no restitution set
  } catch (const ParameterError& e) {
    refused = std::string(e.what()).find("contact.restitution") != std::string::npos;
  }
  check(refused, "refused without contact.restitution (named)", refused, 1);

  options.restitution = 0.98;  // at the reference speed, 1 sqrt(g d)
  options.reference_velocity = 1.0;
  const contact::ContactModel model = contact::make(options);
  using Plain = contact::Law<contact::HertzSpring, contact::ViscoelasticDamping, contact::MindlinTangential,
                             contact::NoRolling>;
  check(std::holds_alternative<Plain>(model), "make() builds it from its name", 1, 1);

  // The calibration: the restitution at the reference speed, and the contact time the time step
  // is taken from.
  const Collision at_ref = collide(options, 1.0);
  check(near(at_ref.restitution, 0.98, 1e-3), "restitution at the reference speed (0.1 %)", at_ref.restitution, 0.98);
  const double tc = contact::binary_contact_time(options, 1.0, 1.0);
  check(near(at_ref.duration, tc, 5e-3), "contact time = binary_contact_time (0.5 %)", at_ref.duration, tc);

  // Weak dissipation: 1 - e = C A^{...} v^{1/5}, so 32 times the speed doubles 1 - e.
  const Collision slow = collide(options, 1.0 / 32.0), fast = collide(options, 8.0);
  const double up = (1.0 - at_ref.restitution) / (1.0 - slow.restitution);
  const double up8 = (1.0 - fast.restitution) / (1.0 - at_ref.restitution);
  check(near(up, 2.0, 0.05), "(1 - e(1)) / (1 - e(1/32)): 32^{1/5} = 2 (5 %)", up, 2.0);
  check(near(up8, std::pow(8.0, 0.2), 0.05), "(1 - e(8)) / (1 - e(1)): 8^{1/5} (5 %)", up8, std::pow(8.0, 0.2));
  return failures == 0 ? 0 : 1;
}
