#pragma once
// Reduced units of Duran, Andreotti & Claudin (2014), their Table 1. Inside libsed every quantity
// is expressed in these units:
//   length d (mean grain diameter), acceleration g, time sqrt(d/g), velocity sqrt(g d),
//   mass m = (pi/6) rho_p d^3 (mass of a grain of the mean diameter), force m g,
//   contact stiffness m g / d, damping coefficient m sqrt(g/d), moment of inertia m d^2,
//   stress (fluid shear stress, Young's modulus) m g / d^2, angular velocity sqrt(g/d).
// Grains share one material density rho_p, so a grain of diameter d_p (in units of d) has mass d_p^3.
//
// Control numbers (PHYSICS.md): density ratio s = rho_p/rho_f, Galileo number
// R = (d/nu) sqrt((s-1) g d), Shields number Theta = rho_f u*^2 / ((rho_p - rho_f) g d);
// in reduced units nu = sqrt(s-1)/R and u* = sqrt(Theta (s-1)).
#include <cmath>
#include "libsed/error.hpp"

namespace sed {

constexpr double pi = 3.14159265358979323846;

/// Conversion between SI and reduced units for one material/fluid pair.
struct UnitSystem {
  double diameter_m = 1e-3;        ///< mean grain diameter d [m]
  double grain_density = 2650.0;   ///< rho_p [kg/m^3]
  double fluid_density = 1000.0;   ///< rho_f [kg/m^3]
  double kinematic_viscosity = 1e-6;  ///< nu [m^2/s]
  double gravity = 9.81;           ///< g [m/s^2]

  void validate() const {
    check_positive("units.diameter_m", diameter_m, "m");
    check_positive("units.grain_density", grain_density, "kg/m^3");
    check_positive("units.fluid_density", fluid_density, "kg/m^3");
    check_positive("units.kinematic_viscosity", kinematic_viscosity, "m^2/s");
    check_positive("units.gravity", gravity, "m/s^2");
  }
  // Scales: multiply a reduced value by the scale to get SI.
  double length() const { return diameter_m; }                           ///< [m]
  double time() const { return std::sqrt(diameter_m / gravity); }        ///< [s]
  double velocity() const { return std::sqrt(gravity * diameter_m); }    ///< [m/s]
  double mass() const { return pi / 6.0 * grain_density * diameter_m * diameter_m * diameter_m; }  ///< [kg]
  double force() const { return mass() * gravity; }                     ///< [N]
  double stiffness() const { return force() / diameter_m; }             ///< [N/m]
  double damping() const { return mass() * std::sqrt(gravity / diameter_m); }  ///< [kg/s]
  double stress() const { return force() / (diameter_m * diameter_m); }  ///< [Pa]
  double inertia() const { return mass() * diameter_m * diameter_m; }    ///< [kg m^2]
  double angular_velocity() const { return std::sqrt(gravity / diameter_m); }  ///< [1/s]

  // Dimensionless control numbers.
  double density_ratio() const { return grain_density / fluid_density; }  ///< s
  /// Galileo number R = (d/nu) sqrt((s-1) g d); requires s > 1.
  double galileo_number() const {
    const double s = density_ratio();
    return diameter_m / kinematic_viscosity * std::sqrt((s - 1.0) * gravity * diameter_m);
  }
  /// Shields number for a shear velocity u* [m/s].
  double shields_number(double shear_velocity) const {
    check_non_negative("shear_velocity", shear_velocity, "m/s");
    return fluid_density * shear_velocity * shear_velocity /
           ((grain_density - fluid_density) * gravity * diameter_m);
  }
  /// Kinematic viscosity in reduced units, sqrt(g d^3) = d * sqrt(g d).
  double reduced_viscosity() const { return kinematic_viscosity / (diameter_m * velocity()); }
};

}  // namespace sed
