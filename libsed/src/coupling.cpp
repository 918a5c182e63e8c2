#include "libsed/coupling.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "libsed/error.hpp"
#include "libsed/geometry.hpp"
#include "libsed/units.hpp"

namespace sed {

void CouplingGrid::validate() const {
  check_finite("coupling.z_bottom", z_bottom, "d");
  check_range("coupling.dz", dz, 0.0, 10.0, false, true, "d");
  check_range("coupling.layers", static_cast<double>(layers), 1.0, 1e7, true, true);
}

GrainFluidCoupling::GrainFluidCoupling(const CouplingGrid& grid, double area) : grid_(grid), area_(area) {
  grid_.validate();
  check_positive("coupling area", area, "d^2");
  reset();
}

void GrainFluidCoupling::reset() {
  samples_ = 0;
  volume_sum_.assign(grid_.layers, 0.0);
  force_sum_.assign(grid_.layers, 0.0);
}

void GrainFluidCoupling::sample(const Grains& g, const Array<double>& drag_x) {
  if (drag_x.size() != g.size()) throw ParameterError("coupling: drag_x must have one value per grain");
  const double z0 = grid_.z_bottom, dz = grid_.dz, top = grid_.top();
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double r = 0.5 * g.diameter[i], zc = g.z[i];
    if (zc - r < z0 || zc + r > top)
      throw ParameterError("coupling: grain " + std::to_string(i) + " at z = " + detail::format_value(zc) +
                           " (diameter " + detail::format_value(g.diameter[i]) + ") is outside the fluid grid [" +
                           detail::format_value(z0) + ", " + detail::format_value(top) +
                           "] d: extend the grid to cover every grain");
    const double volume = pi / 6.0 * g.diameter[i] * g.diameter[i] * g.diameter[i];
    for_each_layer_share(r, zc, z0, dz, grid_.layers, [&](std::size_t k, double v) {
      volume_sum_[k] += v;
      force_sum_[k] += drag_x[i] * (v / volume);
    });
  }
  ++samples_;
}

std::vector<double> GrainFluidCoupling::z() const {
  std::vector<double> z(grid_.layers);
  for (std::size_t k = 0; k < z.size(); ++k) z[k] = grid_.z_bottom + (k + 0.5) * grid_.dz;
  return z;
}

std::vector<double> GrainFluidCoupling::phi() const {
  std::vector<double> p(grid_.layers, 0.0);
  if (samples_ == 0) return p;
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = volume_sum_[k] / (samples_ * area_ * grid_.dz);
  return p;
}

std::vector<double> GrainFluidCoupling::force_x() const {
  std::vector<double> f(grid_.layers, 0.0);
  if (samples_ == 0) return f;
  const auto p = phi();
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double porosity = std::max(1.0 - p[k], 1e-3);  // phi -> 1 only in overlapping fixed layers
    f[k] = force_sum_[k] / (samples_ * area_ * grid_.dz) / porosity;
  }
  return f;
}

std::vector<double> GrainFluidCoupling::grain_stress() const {
  const auto f = force_x();
  std::vector<double> tau(grid_.layers + 1, 0.0);
  for (std::size_t k = grid_.layers; k-- > 0;) tau[k] = tau[k + 1] + f[k] * grid_.dz;
  return tau;
}

std::vector<double> GrainFluidCoupling::fluid_stress(double rho_f_ustar2) const {
  check_non_negative("rho_f u*^2", rho_f_ustar2, "m g/d^2");
  auto tau = grain_stress();
  for (auto& t : tau) t = rho_f_ustar2 - t;
  return tau;
}

}  // namespace sed
