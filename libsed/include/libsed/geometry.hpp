#pragma once
// Small geometric helpers.
#include <algorithm>
#include <cstddef>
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

/// Calls f(layer, volume in that layer) for each layer [z0 + k dz, z0 + (k+1) dz), k in
/// [0, layers), that a sphere (radius r, centre height zc) overlaps; parts outside are skipped.
template <class F>
void for_each_layer_share(double r, double zc, double z0, double dz, std::size_t layers, F&& f) {
  const double lo_f = std::floor((zc - r - z0) / dz), hi_f = std::floor((zc + r - z0) / dz);
  if (hi_f < 0.0 || lo_f >= static_cast<double>(layers)) return;
  const std::size_t lo = lo_f < 0.0 ? 0 : static_cast<std::size_t>(lo_f);
  const std::size_t hi = std::min(layers - 1, static_cast<std::size_t>(hi_f));
  for (std::size_t k = lo; k <= hi; ++k) f(k, sphere_slab_volume(r, zc, z0 + k * dz, z0 + (k + 1) * dz));
}

}  // namespace sed
