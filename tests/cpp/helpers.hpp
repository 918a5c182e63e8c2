#pragma once
// Small scene builders shared by the C++ tests.
#include <cmath>

#include "libsed/simulation.hpp"

namespace sedtest {

/// A large empty box without gravity, flat floor, open top: for isolated collisions.
inline sed::SimulationOptions free_space(double size = 20.0) {
  sed::SimulationOptions o;
  o.domain.length_x = size;
  o.domain.width_y = size;
  o.domain.height_z = size;
  o.domain.bottom = "flat";
  o.gravity_z = 0.0;
  return o;
}

/// Linearly interpolated time at which f crosses zero between (t0, f0) and (t1, f1).
inline double crossing(double t0, double f0, double t1, double f1) { return t0 + (t1 - t0) * f0 / (f0 - f1); }

}  // namespace sedtest
