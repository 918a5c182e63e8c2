#pragma once
// Grains -> fluid coupling on a vertical grid (the paper's Eqs. 7-9):
//   phi(z)  = (1/(A dz)) < sum_p V_p,layer >,
//   F_x(z)  = 1/(1 - phi) < sum_p f_drag,x^p V_p,layer / V_p > / (A dz)
//           (= phi/(1 - phi) <sum f> / sum V of Eq. 8, with each grain spread over the layers it spans
//           by exact sphere-slab volumes V_p,layer, never binned at its centre),
//   tau_p(z) = integral from z to the top of F_x,  tau_f(z) = rho_f u*^2 - tau_p(z).
// < > is the average over the samples taken since the last reset (the averaging window).
#include <cstddef>
#include <vector>

#include "libsed/array.hpp"
#include "libsed/grains.hpp"

namespace sed {

struct CouplingGrid {
  double z_bottom = 0.0;  ///< lower edge of the first layer [d]
  double dz = 0.25;       ///< layer thickness [d], allowed (0, 10]
  std::size_t layers = 400;
  void validate() const;
  double top() const { return z_bottom + dz * static_cast<double>(layers); }
};

class GrainFluidCoupling {
 public:
  GrainFluidCoupling(const CouplingGrid& grid, double area);

  /// Adds one sample: the grains and the x-drag on each grain [m g] (same indexing). A grain
  /// extending beyond the grid is refused (the grid must cover the grains).
  void sample(const Grains& grains, const Array<double>& drag_x);
  void reset();
  std::size_t samples() const { return samples_; }

  const CouplingGrid& grid() const { return grid_; }
  /// Layer centres [d].
  std::vector<double> z() const;
  /// Time-averaged volume fraction per layer [-].
  std::vector<double> phi() const;
  /// Time-averaged grain -> fluid force per unit volume, x component [m g / d^3].
  std::vector<double> force_x() const;
  /// tau_p at the layer edges (layers + 1 values, bottom to top; 0 at the top) [m g / d^2].
  std::vector<double> grain_stress() const;
  /// tau_f = rho_f u*^2 - tau_p at the layer edges [m g / d^2].
  std::vector<double> fluid_stress(double rho_f_ustar2) const;

 private:
  CouplingGrid grid_;
  double area_;
  std::size_t samples_ = 0;
  std::vector<double> volume_sum_, force_sum_;  // summed over samples
};

}  // namespace sed
