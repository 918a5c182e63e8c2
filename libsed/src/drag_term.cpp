#include "libsed/drag/drag_term.hpp"

#include <algorithm>
#include <cmath>

#include "libsed/error.hpp"
#include "libsed/units.hpp"

namespace sed::drag {

void VelocityProfile::validate() const {
  check_finite("profile.z0", z0, "d");
  check_positive("profile.dz", dz, "d");
  if (u.empty()) throw ParameterError("profile.u: needs at least one value");
  for (std::size_t k = 0; k < u.size(); ++k) check_finite("profile.u[" + std::to_string(k) + "]", u[k], "sqrt(g d)");
}

double VelocityProfile::at(double z) const {
  if (u.size() == 1) return u[0];
  const double s = (z - z0) / dz;
  if (s <= 0.0) return u.front();
  const std::size_t k = static_cast<std::size_t>(s);
  if (k + 1 >= u.size()) return u.back();
  const double f = s - static_cast<double>(k);
  return u[k] + f * (u[k + 1] - u[k]);
}

FluidDrag::FluidDrag(const DragOptions& options, double density_ratio, double galileo_number, VelocityProfile profile) {
  check_range("density_ratio", density_ratio, 1.0, INFINITY, false, false, "rho_p / rho_f");
  check_positive("galileo_number", galileo_number);
  drag_.model = make(options);
  if (options.hindrance_exponent > 0.0)
    throw ParameterError("drag.hindrance_exponent = " + detail::format_value(options.hindrance_exponent) +
                         " needs the local volume fraction phi(z) of the fluid coupling, which this force term "
                         "does not have: use 0 here");
  drag_.rho_f = 6.0 / (pi * density_ratio);
  drag_.nu = std::sqrt(density_ratio - 1.0) / galileo_number;
  drag_.hindrance_exponent = options.hindrance_exponent;
  set_profile(std::move(profile));
}

void FluidDrag::set_profile(VelocityProfile profile) {
  profile.validate();
  profile_ = std::move(profile);
}

void FluidDrag::add(Grains& g, double /*time*/) {
  // The conductance k(|u_f - v|) is evaluated here on the current (half-step) velocity; the force
  // k (u_f - v) itself is applied semi-implicitly by the integrator (Grains::drag_k).
  const std::size_t n = g.size();
  for (auto* v : {&g.drag_k, &g.drag_ux, &g.drag_uy, &g.drag_uz})
    if (v->size() != n) v->assign(n, 0.0);
  std::visit(
      [&](const auto& law) {
        for (std::size_t i = 0; i < n; ++i) {
          const double uf = profile_.at(g.z[i]);
          const double wx = uf - g.vx[i], wy = -g.vy[i], wz = -g.vz[i];
          const double speed = std::sqrt(wx * wx + wy * wy + wz * wz);
          g.drag_k[i] = DragForce::conductance(law, drag_.rho_f, drag_.nu, g.diameter[i], speed);
          g.drag_ux[i] = uf;
        }
      },
      drag_.model);
}

}  // namespace sed::drag
