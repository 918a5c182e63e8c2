#pragma once
// Structure-of-arrays grain state, in reduced units (units.hpp).
// Index i is a grain's permanent identity: libsed never reorders the arrays.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "libsed/array.hpp"

namespace sed {

struct Grains {
  // Kinematics. Positions are unwrapped between neighbour-list rebuilds and wrapped into the
  // periodic box at each rebuild (see NeighbourList::build).
  Array<double> x, y, z;     ///< centre position [d]
  Array<double> vx, vy, vz;  ///< velocity [sqrt(g d)]
  Array<double> wx, wy, wz;  ///< angular velocity [sqrt(g/d)]
  // Accumulated loads of the current step.
  Array<double> fx, fy, fz;  ///< force [m g]
  Array<double> tx, ty, tz;  ///< torque [m g d]
  // Properties.
  Array<double> diameter;     ///< d_p [d]
  Array<double> mass;         ///< d_p^3 [m] (one material density)
  Array<double> inv_mass;     ///< 1/mass, 0 for fixed grains [1/m]
  Array<double> inv_inertia;  ///< 1/I with I = mass d_p^2 / 10, 0 for fixed grains [1/(m d^2)]
  Array<std::uint8_t> fixed;  ///< 1: grain never moves (rough bottom)
  // Semi-implicit drag, filled by a drag force term each step (empty: no implicit drag): the
  // integrator applies k (u_f - v) implicitly, v <- (v + h (a + k u_f / m)) / (1 + h k / m), stable
  // for any drag relaxation time m / k, exact at the terminal velocity.
  Array<double> drag_k;                    ///< drag conductance k [m g / sqrt(g d)]
  Array<double> drag_ux, drag_uy, drag_uz; ///< fluid velocity at the grain [sqrt(g d)]
  // Sleeping (SimulationOptions::sleep; empty when it is off): 0 awake, 1 asleep (velocity 0, skipped
  // by the contact work with other sleeping or fixed grains), 2 asleep and woken (awake from the next
  // step on); fixed grains are 1. sleep_clock: time spent slower than the sleep speed [sqrt(d/g)].
  Array<double> sleep_state;
  Array<double> sleep_clock;

  std::size_t size() const { return x.size(); }
  std::size_t mobile_count() const {
    std::size_t n = 0;
    for (auto f : fixed) n += f ? 0 : 1;
    return n;
  }

  /// Appends a grain at rest. mass = d^3, I = m d^2/10 (Eq. 1 of the paper).
  std::size_t add(double px, double py, double pz, double d, bool is_fixed = false);
  /// Validates sizes and that every value is finite; throws ParameterError naming the grain.
  void validate() const;
  void clear_loads();
  /// Reorders the grains: new grain k is old grain order[k] (order is a permutation).
  void permute(const std::vector<std::size_t>& order);
  /// Storage order by x column (width `column` [d]) then height: neighbours in space become
  /// neighbours in memory, which the contact loop's speed depends on.
  void sort_spatially(double column = 1.5);
  /// Translational + rotational kinetic energy of the mobile grains [m g d].
  double kinetic_energy() const;
};

}  // namespace sed
