#pragma once
// A new mixing-length closure, the worked example of docs/extending.md: Prandtl's length over a
// hydraulically rough bed of grains, shifted by Nikuradse's roughness length z0 = k_s / 30 with
// the sand roughness k_s = d (one grain diameter, the unit of length):
//   l = kappa (z + d / 30),
// which gives the rough-wall law of the wall u / u* = ln(z / k_s) / kappa + 8.5 for z >> z0
// (Nikuradse 1933; Schlichting, Boundary-Layer Theory) where the grain Reynolds number u* d / nu
// exceeds ~70, so that viscosity does not matter.
// Installed as libsed/include/libsed/fluid/rough_wall_length.hpp; closures.hpp includes it
// (after ClosureOptions) and names it in its registry, algebraic_closures.
#include "libsed/fluid/closures.hpp"

namespace sed::fluid {

/// l = kappa (z + d / 30) [d] at height zeta above the wall's virtual origin [d].
inline double rough_wall_length(const ClosureOptions& c, double zeta, double /*ustar*/, double /*nu*/) {
  return c.kappa * (zeta + 1.0 / 30.0);
}

}  // namespace sed::fluid
