#pragma once
// Small scene builders shared by the C++ tests.
#include <cmath>

#include "libsed/bed.hpp"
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

/// A settled bed of `thickness` d in a 20 d x 1 d x 60 d box, every grain of it fixed: a rough,
/// immobile bed for the fluid (its surface height in `bed`).
inline sed::Grains fixed_rough_bed(sed::Bed& bed, double thickness = 5.0, std::uint64_t seed = 2) {
  sed::BedOptions b;
  b.domain.length_x = 20;
  b.domain.height_z = 60;
  b.thickness = thickness;
  b.seed = seed;
  bed = sed::prepare_bed(b);
  sed::Grains fixed;
  for (std::size_t i = 0; i < bed.grains.size(); ++i)
    fixed.add(bed.grains.x[i], bed.grains.y[i], bed.grains.z[i], bed.grains.diameter[i], true);
  return fixed;
}

/// Linearly interpolated time at which f crosses zero between (t0, f0) and (t1, f1).
inline double crossing(double t0, double f0, double t1, double f1) { return t0 + (t1 - t0) * f0 / (f0 - f1); }

}  // namespace sedtest
