#include "libsed/forces.hpp"

#include "libsed/error.hpp"

namespace sed {

HorizontalBodyForce::HorizontalBodyForce(double z_min, double acceleration_x)
    : z_min_(z_min), acceleration_x_(acceleration_x) {
  check_finite("body_force.z_min", z_min, "d");
  check_finite("body_force.acceleration_x", acceleration_x, "g");
}

void HorizontalBodyForce::add(Grains& g, double /*time*/) {
  const std::size_t n = g.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!g.fixed[i] && g.z[i] > z_min_) g.fx[i] += g.mass[i] * acceleration_x_;
}

}  // namespace sed
