#include "libsed/grains.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "libsed/error.hpp"

namespace sed {

std::size_t Grains::add(double px, double py, double pz, double d, bool is_fixed) {
  check_positive("grain diameter", d, "d");
  check_finite("grain position x", px, "d");
  check_finite("grain position y", py, "d");
  check_finite("grain position z", pz, "d");
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz}) v->push_back(0.0);
  x.back() = px;
  y.back() = py;
  z.back() = pz;
  diameter.push_back(d);
  const double m = d * d * d;
  mass.push_back(m);
  inv_mass.push_back(is_fixed ? 0.0 : 1.0 / m);
  inv_inertia.push_back(is_fixed ? 0.0 : 10.0 / (m * d * d));
  fixed.push_back(is_fixed ? 1 : 0);
  return x.size() - 1;
}

void Grains::validate() const {
  const std::size_t n = x.size();
  for (auto* v : {&y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &diameter, &mass, &inv_mass,
                  &inv_inertia})
    if (v->size() != n) throw ParameterError("grains: arrays have inconsistent lengths");
  if (fixed.size() != n) throw ParameterError("grains: arrays have inconsistent lengths");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string g = "grain " + std::to_string(i) + " ";
    check_positive(g + "diameter", diameter[i], "d");
    for (auto [name, arr] : {std::pair{"x", &x}, {"y", &y}, {"z", &z}, {"vx", &vx}, {"vy", &vy}, {"vz", &vz},
                             {"wx", &wx}, {"wy", &wy}, {"wz", &wz}})
      check_finite(g + name, (*arr)[i]);
  }
}

void Grains::clear_loads() {
  for (auto* v : {&fx, &fy, &fz, &tx, &ty, &tz}) std::fill(v->begin(), v->end(), 0.0);
}

void Grains::permute(const std::vector<std::size_t>& order) {
  if (order.size() != size()) throw ParameterError("grains: permutation of the wrong length");
  auto apply = [&](auto& v) {
    auto copy = v;
    for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
  };
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &diameter, &mass, &inv_mass,
                  &inv_inertia})
    apply(*v);
  apply(fixed);
  for (auto* v : {&drag_k, &drag_ux, &drag_uy, &drag_uz, &sleep_state, &sleep_clock})
    if (v->size() == order.size()) apply(*v);
}

void Grains::sort_spatially(double column) {
  check_positive("column", column, "d");
  std::vector<std::size_t> order(size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double ca = std::floor(x[a] / column), cb = std::floor(x[b] / column);
    return ca < cb || (ca == cb && z[a] < z[b]);
  });
  permute(order);
}

double Grains::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (fixed[i]) continue;
    const double inertia = inv_inertia[i] > 0 ? 1.0 / inv_inertia[i] : 0.0;
    e += 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]) +
         0.5 * inertia * (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]);
  }
  return e;
}

}  // namespace sed
