#pragma once
// Small geometric helpers.
#include <algorithm>
#include <cmath>

#include "libsed/units.hpp"

namespace sed {

/// Volume of the part of a sphere (radius r, centre height zc) between the planes z = z_lo and
/// z = z_hi (exact spherical-segment volume). Used for volume fractions phi(z).
inline double sphere_slab_volume(double r, double zc, double z_lo, double z_hi) {
  const double a = std::max(z_lo - zc, -r), b = std::min(z_hi - zc, r);
  if (b <= a) return 0.0;
  // integral of pi (r^2 - h^2) dh from a to b
  return pi * (r * r * (b - a) - (b * b * b - a * a * a) / 3.0);
}

}  // namespace sed
