#pragma once
// Per-grain external forces. Gravity and buoyancy are a constant acceleration folded into the
// integrator (SimulationOptions), so they cost nothing extra. Any other term (a body force now,
// the fluid forces later) is a ForceTerm: called once per step, it loops over the grains itself,
// so a scene that adds no term pays nothing and a term costs one virtual call per step, never per grain.
#include <memory>
#include <string>

#include "libsed/grains.hpp"

namespace sed {

class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  virtual std::string name() const = 0;
  /// Adds this term's force [m g] (and torque [m g d]) to grains.f*, grains.t* for the current
  /// state at simulated time `time`. Must not change positions or velocities.
  virtual void add(Grains& grains, double time) = 0;
  /// OpenMP threads the term may use (set by Simulation::add_force_term to the simulation's).
  /// A term must give the same result for any thread count.
  void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }
  int threads() const { return threads_; }

 private:
  int threads_ = 1;
};

/// A horizontal force per unit mass (an acceleration [g]) on every mobile grain whose centre is
/// above z_min [d]. Drives the top layers of a bed for the core benchmark and the demo, until the
/// fluid (which does this physically) is in place.
class HorizontalBodyForce final : public ForceTerm {
 public:
  HorizontalBodyForce(double z_min, double acceleration_x);
  std::string name() const override { return "horizontal-body-force"; }
  void add(Grains& grains, double time) override;
  double z_min() const { return z_min_; }
  double acceleration_x() const { return acceleration_x_; }

 private:
  double z_min_, acceleration_x_;
};

}  // namespace sed
