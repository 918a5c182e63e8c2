#pragma once
// A scene: everything a run is built from (the bed to prepare, the DEM options, the fluid), and
// the paper's scenes as presets in two sizes. Reduced units throughout (lengths in d, times in
// sqrt(d/g), masses in m = (pi/6) rho_p d^3).
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "libsed/bed.hpp"
#include "libsed/fluid/coupled_fluid.hpp"
#include "libsed/simulation.hpp"

namespace sed {

struct Scene {
  std::string preset;  ///< the preset it came from ("" for a scene built by hand), for provenance
  std::string size;    ///< "small" or "paper" for a preset, "" for a scene built by hand
  /// The numerical settings of a preset (scene_settings_names(): "paper", "accurate", "fast"; see
  /// scene_preset), "" for a scene built by hand; for provenance, like `preset` and `size`.
  std::string settings;
  /// The bed to prepare: box (the simulation's domain; its height is the fluid column's when a
  /// fluid is present), grain sizes, thickness, seed. Its contact law is the simulation's.
  BedOptions bed;
  /// DEM options; `domain`, `contact` and `density_ratio` are taken from the bed and the fluid
  /// when the run is built (see build_run).
  SimulationOptions simulation;
  /// true or false. true (default): the paper's model, the grains coupled to the fluid column.
  /// false: grains in vacuum (or with buoyancy only, simulation.density_ratio), e.g. to test the DEM
  /// alone (README, "Model only what a scene requires").
  bool with_fluid = true;
  /// The fluid: control numbers, drag, closure, column (FluidOptions); used when with_fluid.
  fluid::FluidOptions fluid;
  /// Saltation seed [sqrt(g d)], allowed [0, 100]: the mobile grains of the top layer (centre
  /// within 1 d below the surface) start with velocity (launch_speed, 0, launch_speed / 2). In air
  /// the wind cannot lift grains off a bed at rest below the static threshold (Shields ~0.1 in
  /// this model, far above the dynamic one, 0.004), so saltation has to be started; 0 (default) =
  /// no seed, as water above that threshold needs none (the default Shields 0.3 moves a bed at
  /// rest). paper-air uses 10: a faster launch (20) did not shorten its build-up (README).
  double launch_speed = 0.0;
  /// Share of the top layer's grains that are launched [-], allowed (0, 1]: every round(1 / f)-th
  /// grain in order of x, so the seed is spread evenly along the box. 1 (default): the whole layer
  /// (unused while launch_speed = 0). The whole top layer is some 20 times the grains the wind
  /// carries near threshold: at Shields 0.01 such a burst strips the wind, every grain lands at once
  /// and saltation dies (measured, 500 d box: none aloft after t = 60), while a seed of 1/16 of the
  /// layer (paper-air's) relaxes to the few grains the wind sustains.
  double launch_fraction = 1.0;

  /// Throws ParameterError naming the offending field. `simulation` is checked as the run will use
  /// it (SimulationOptions::validate, with the bed's box and contact law and the fluid's density
  /// ratio and slope), its fields named simulation.skin, simulation.sleep.speed, ...
  void validate() const;
};

/// The paper's scenes: "paper-water" (s = 2, R = 10), "paper-air" (s = 2000, R = 10) and
/// "paper-viscous" (s = 2, R = 0.1), at the Shields number `shields` (> 0), in a size:
///  - "paper": the paper's box, 1000 d x 1 d, a bed of about 15000 grains (11 d thick);
///  - "small": a short box for tests and demos (water, viscous: 40 d x 1 d, 6 d of bed;
///    air: 200 d x 1 d, 4 d of bed, because saltation needs room for enough grains in the air:
///    the wind supports only a few grains per 50 d of bed at Shields 0.01).
/// The fluid column reaches 60 d (small) or 200 d (paper) above the bottom for water and viscous,
/// 300 d or 1000 d for air (saltation hops reach tens of d).
/// Contacts: the paper's linear law (k_n = 5000 m g/d, damping 4.7), except for paper-air, where
/// saltating grains land at 20 to 50 sqrt(g d) and would overlap by a quarter of d or more at that
/// stiffness: there k_n = max(6e4, 2e4 Theta / 0.03) m g/d, with restitution 0.86 (the paper's
/// restitution between free grains). Measured in developed saltation (paper size, Shields 0.01,
/// from t = 400, Simulation::peak_overlap per 0.5 sqrt(d/g)): the overlaps go as k_n^(-1/2) (the
/// median, 90 % and 95 % points of 2e4 and 4e4 agree once scaled), at 2e4 the largest of each
/// 50 sqrt(d/g) was 0.14 to 0.17 d and a 300 sqrt(d/g) run stopped at 25 % of a smaller diameter
/// (an impact at 50 sqrt(g d)); the tail extrapolates to ~0.25 d at 2e4 over 1000 sqrt(d/g), so
/// 6e4 keeps such runs near 0.14 d, below the 0.2 d stop of the smallest (0.8 d) grains. Above
/// Shields 0.09 the older rule, 2e4 Theta / 0.03, is the larger (impacts at 26 and 44 sqrt(g d)
/// overlapped by 25 % at 2e4 for Shields 0.06 and 0.1). From Shields ~0.04 on, paper-air draws a
/// SoftContactWarning (ImpactEstimate): its measured largest overlaps there (0.16 to 0.20 d at
/// Shields 0.04 to 0.15) came near the 0.2 d stop of the smallest grains, though those runs finished.
/// Fluid: the paper's steady column (a transient column, with the fluid's inertia, takes
/// ~H u / u*^2 to adjust to the grains: hundreds of sqrt(d/g) for the paper's heights, measured as
/// a fluid stress 1.4 rho_f u*^2 above a 40 d water bed still at t = 60). paper-air seeds
/// saltation with launch_speed = 10 and launch_fraction = 1/16.
///
/// Numerical settings (`settings`), the trade of speed for accuracy measured by bench/accuracy.py
/// (docs/speed-accuracy.md), applied before any field a caller changes:
///  - "paper" (default): the paper's, as above: k_0 (the preset's stiffness), dt = t_c / 20, the
///    column solved every 50 steps.
///  - "accurate": the converged reference of that sweep: k_n = ACCURATE_STIFFNESS_FACTOR k_0 with
///    the dashpot scaled by sqrt(ACCURATE_STIFFNESS_FACTOR) where the preset fixes it (so every
///    pair keeps the paper's restitution; paper-air sets the restitution itself), dt = t_c *
///    ACCURATE_TIME_STEP_FRACTION, the column solved every ACCURATE_UPDATE_INTERVAL steps: 3.7 times
///    the paper's CPU time per sqrt(d/g) (19173 s against 5113 s for 1500 sqrt(d/g) at the paper's size). On paper-water (Shields 0.3, paper size, 1500 sqrt(d/g)
///    a point) the paper's settings are +0.3 % +- 1.2 from it; its own convergence is checked by the
///    sweep's points at 20 k_0 and t_c/80.
///  - "fast": the paper's with each cost setting at the cheapest value the sweep measured within
///    5 % of the reference at two standard errors (each alone; the sweep then measures them
///    together as a point of its own). So far: the column solved every FAST_UPDATE_INTERVAL steps (-0.5 % +- 1.5
///    against the reference, 16 % less CPU time than the paper's) and, at the paper's size, where
///    they were measured, a box of FAST_PAPER_LENGTH_X d (-2.0 % +- 1.0; 200 d was
///    -4.9 % +- 1.8, 100 d -4.6 % +- 1.3) on a bed FAST_PAPER_BED_THICKNESS d thick (-0.8 % +- 1.0;
///    4 d was +2.1 % +- 1.8), grain sleeping on when FAST_SLEEP (+0.1 % +- 0.8, 46 % less CPU
///    time than the paper's), contacts FAST_STIFFNESS_FACTOR times as stiff as k_0 (at the
///    reference's t_c/40 and fluid every 10 steps, 0.2 k_0 was -2.5 % +- 0.9; the steps are sqrt(5)
///    times as long) and dt = FAST_TIME_STEP_FRACTION t_c (at the reference's 4 k_0 and fluid every
///    10 steps, t_c/10 was +0.1 % +- 0.8; steps twice as long as the paper's t_c/20). The single
///    settings' errors add up to about -5 %; together, as the sweep's fast point on 8 beds, they
///    are -0.0 % +- 0.8 from the reference (3067 CPU s for all 8 beds; with the paper's t_c/20
///    they were +1.0 % +- 0.8 in 4772; bench/results/accuracy, 2026-12-21). Measured on
///    paper-water only: other presets refuse it.
Scene scene_preset(const std::string& name, double shields, const std::string& size = "small",
                   const std::string& settings = "paper");
std::vector<std::string> scene_preset_names();
std::vector<std::string> scene_size_names();
/// "paper", "accurate", "fast" (see scene_preset).
std::vector<std::string> scene_settings_names();

/// The "accurate" settings (see scene_preset): stiffness k_n / k_0 [-], dt / t_c [-], DEM steps per
/// column solve.
inline constexpr double ACCURATE_STIFFNESS_FACTOR = 4.0;
inline constexpr double ACCURATE_TIME_STEP_FRACTION = 0.025;
inline constexpr std::size_t ACCURATE_UPDATE_INTERVAL = 10;
/// The "fast" settings (see scene_preset): the stiffness over k_0 (restitution kept as in
/// "accurate"), dt / t_c [-], DEM steps per column solve, and the box length [d] and
/// bed thickness [d] at the paper's size (the small size keeps its own box and bed), and whether
/// grains sleep (SimulationOptions::sleep, its default speed, duration and drag fraction).
inline constexpr double FAST_STIFFNESS_FACTOR = 0.2;  ///< k_n / k_0, a fixed dashpot scaled by its square root
inline constexpr double FAST_TIME_STEP_FRACTION = 0.1;
inline constexpr std::size_t FAST_UPDATE_INTERVAL = 1000;
inline constexpr double FAST_PAPER_LENGTH_X = 500.0;
inline constexpr double FAST_PAPER_BED_THICKNESS = 6.0;
inline constexpr bool FAST_SLEEP = true;

/// The impacts a scene's contacts must absorb, estimated from u* before the first step (build_run),
/// each as the largest overlap [d] of two mean grains meeting head-on (undamped; the law's own
/// max_overlap, linear: v sqrt(m*/k_n), Hertz: as E^(-2/5)):
///  - typical: saltating grains hit the bed at about TYPICAL_IMPACT_FACTOR u* (measured: 26 sqrt(g d)
///    at Shields 0.06 and 44 at 0.1 in air, 2.4 and 3.1 u*). build_run refuses a scene whose typical
///    impact reaches the run's stop (SimulationOptions::max_overlap_fraction).
///  - fastest: over hundreds of sqrt(d/g) of developed transport, the fastest impacts and pile-ups
///    overlap like such an impact at FASTEST_IMPACT_FACTOR u*. A scene past the stop there is built,
///    with SceneRun::soft_contact_warning saying what a long run risks and what to change: the tail
///    is statistical, and one measured run past it (Shields 0.15) finished.
/// The stop is a fraction of the smaller grain's diameter; the mean pair's overlap is compared with
/// it as if in d: a smallest grain (0.8 d) hitting a mean one overlaps 0.82 times as much (m* 0.34
/// against 0.5) against a stop 0.8 times as large, the same margin within 3 %. The factor 10 is
/// fitted to whole runs' largest overlaps in d. Without a fluid nothing is estimated (all zero).
/// The paper-air preset draws the warning from Shields ~0.04 on (see scene_preset).
struct ImpactEstimate {
  double ustar = 0.0;             ///< the fluid's u* [sqrt(g d)] (an open channel's from its slope and depth)
  double typical_speed = 0.0;     ///< TYPICAL_IMPACT_FACTOR u* [sqrt(g d)]
  double typical_overlap = 0.0;   ///< [d]
  double fastest_speed = 0.0;     ///< FASTEST_IMPACT_FACTOR u* [sqrt(g d)]
  double fastest_overlap = 0.0;   ///< [d]
  double stop = 0.0;              ///< the run's stop, simulation.max_overlap_fraction [fraction of the smaller diameter]
  std::string stiffness_field;    ///< the option that stiffens the law ("contact.normal_stiffness", ...)
  double stiffness = 0.0;         ///< its value
  double overlap_exponent = 2.0;  ///< the stiffness goes as overlap^-overlap_exponent (linear 2, Hertz 5/2)
  /// The stiffness option's value for which the fastest impacts overlap `target` [d] (> 0);
  /// ParameterError for a scene without a fluid (nothing estimated).
  double stiffness_for_fastest(double target) const;
};
/// Typical saltation impact speed over u* (see ImpactEstimate).
inline constexpr double TYPICAL_IMPACT_FACTOR = 3.0;
/// Fastest impact speed of a long developed run over u*: the largest overlap of whole runs, as the
/// head-on speed of two mean grains that overlaps as much (Simulation::peak_overlap, undamped
/// linear law), was 5.3 to 9.3 u*: paper-air (s = 2000, R = 10) Shields 0.01 at k_n = 6e4, 9.3 (and
/// 7.6 per 50 sqrt(d/g) at 2e4, where a 300 sqrt(d/g) run stopped near 9); Shields 0.15 at 1e5, 5.3;
/// Creyssels' air (s = 2041, R = 35.5) at 6e4, Shields 0.015 / 0.022 / 0.035 / 0.05: 8.1 / 6.4 / 8.1
/// / 7.5, and 0.07 stopped at t = 67 (6.5); paper-water (s = 2, R = 10) Shields 0.3 at 5000, 7.1.
inline constexpr double FASTEST_IMPACT_FACTOR = 10.0;
/// The impact estimate of `scene` as it will run (validates the scene).
ImpactEstimate estimate_impacts(const Scene& scene);

/// A scene built: the prepared bed, the simulation on it and, with a fluid, the coupled fluid
/// (already added to the simulation as a force term).
struct SceneRun {
  Bed bed;
  std::unique_ptr<Simulation> simulation;
  std::shared_ptr<fluid::CoupledFluid> fluid;
  /// Not empty when the fastest impacts of a long run would reach the stop (ImpactEstimate): what a
  /// long run risks and the stiffness that keeps them near 2/3 of it. pysed raises it as a
  /// SoftContactWarning.
  std::string soft_contact_warning;
};
/// Prepares the bed (prepare_bed) and builds the simulation and the fluid of `scene`.
SceneRun build_run(const Scene& scene);
/// Builds the simulation and fluid of `scene` on an already prepared bed.
SceneRun build_run(const Scene& scene, const Bed& bed);

}  // namespace sed
