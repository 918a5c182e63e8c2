#pragma once
// The fluid drag on the grains as a ForceTerm, for a given fluid velocity profile u(z) (x
// direction), linearly interpolated on a uniform grid (constant beyond its ends). The coupled
// fluid column will feed this profile; a uniform profile (one value) models a quiescent or
// uniformly moving fluid. The drag is integrated semi-implicitly (Grains::drag_k): stable at the
// default DEM step whatever the drag relaxation time m / k (small R, s near 1).
#include <vector>

#include "libsed/drag/drag.hpp"
#include "libsed/forces.hpp"

namespace sed::drag {

struct VelocityProfile {
  double z0 = 0.0;               ///< height of the first value [d]
  double dz = 1.0;               ///< spacing [d], > 0
  std::vector<double> u{0.0};    ///< fluid velocity u_x at z0 + k dz [sqrt(g d)]
  double at(double z) const;
  void validate() const;
};

class FluidDrag final : public ForceTerm {
 public:
  /// density_ratio s > 1 and galileo_number R > 0 fix rho_f = 6/(pi s) and nu = sqrt(s - 1)/R.
  FluidDrag(const DragOptions& options, double density_ratio, double galileo_number, VelocityProfile profile = {});
  std::string name() const override { return "fluid-drag"; }
  void add(Grains& grains, double time) override;
  const DragForce& drag() const { return drag_; }
  void set_profile(VelocityProfile profile);

 private:
  DragForce drag_;
  VelocityProfile profile_;
};

}  // namespace sed::drag
