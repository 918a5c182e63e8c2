#pragma once
// The DEM engine: assembles the contact law, neighbour list and force terms a scene asks for and
// advances the grains by velocity Verlet with rotation (I = m d_p^2 / 10).
//
// One step (dt):  v += dt/2 a;  w += dt/2 alpha;  x += dt v;  [rebuild list if needed];
//                 loads = contacts(x, v, w) + walls + force terms;  v += dt/2 a;  w += dt/2 alpha.
// Contact dashpots and springs see the half-step velocities (as in LAMMPS' velocity Verlet).
// Same options + same grains + same thread count give bit-identical trajectories; in fact the
// summation order does not depend on the thread count at all (see neighbours.hpp).
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "libsed/array.hpp"

#include "libsed/contact/registry.hpp"
#include "libsed/domain.hpp"
#include "libsed/forces.hpp"
#include "libsed/grains.hpp"
#include "libsed/awake_pairs.hpp"
#include "libsed/neighbours.hpp"

namespace sed {

/// Grain sleeping: a static bed's grains stop costing contact and integration work. A mobile grain
/// whose speed |v| and rim speed |w| d_p/2 stay below `speed` for `duration` falls asleep: its
/// velocity is set to 0 and it stays put; contacts between two sleeping (or fixed) grains are not
/// evaluated (their springs keep their state: nothing moves). It wakes, from the next step on, when
/// a grain touching it moves faster than `speed`, or when the fluid's drag on it at rest,
/// k |u_f|, exceeds `drag_fraction` of its buoyant weight. Off by default; its effect on q_sat is
/// measured by bench/accuracy.py (issue 6).
struct SleepOptions {
  /// true or false. false (default): sleeping trades exactness for speed, so it is asked for
  /// (measured on paper-water: q_sat within 2 %, README, "Grain sleeping"; bench/sleeping.py).
  bool enabled = false;
  /// Sleep / wake speed [sqrt(g d)], allowed (0, 1]. 0.05, measured: a driven bed's grains vibrate at
  /// 0.005 to 0.02 (elastic waves from the impacts; paper-water, Shields 0.3): 0.05 lets them sleep,
  /// 0.01 lets none (README, "Grain sleeping").
  double speed = 0.05;
  /// Time below `speed` before a grain sleeps [sqrt(d/g)], allowed (0, 1000]. 1: a convention, not
  /// measured on its own: some 30 binary contact times at the default k_n (t_c = 0.031), so that a
  /// grain slowing through rest within a collision stays awake. With the sleeping defaults, q_sat of
  /// paper-water moved by -0.32 % +- 0.66 (15 off/on pairs, README, "Grain sleeping").
  double duration = 1.0;
  /// Fluid drag on a grain at rest, k |u_f|, that wakes it [of its buoyant weight], allowed (0, 10].
  /// 0.1: a convention, not measured on its own: well below the friction that holds a resting grain
  /// (mu = 0.5 times its buoyant weight); lower wakes grains sooner. Measured together: see `duration`.
  double drag_fraction = 0.1;
  /// Which listed pairs the touching test reads while grains sleep: "awake" (default) only those
  /// with an awake grain (AwakePairs, kept current through wakes and falls: paper-water 1.1 and
  /// paper-air 1.3 to 1.4 times as fast, README, "Grain sleeping"); "all" every slot of the list.
  /// The same pairs in the same order either way, so the same bytes (tests/cpp/test_sleep.cpp);
  /// "all" is there to check that.
  std::string pair_scan = "awake";

  void validate() const;
};

struct SimulationOptions {
  DomainOptions domain;             ///< the box (a scene takes the bed's)
  contact::ContactOptions contact;  ///< the contact law (a scene takes the bed's)
  /// Time step [sqrt(d/g)]; NaN (default) means time_step_fraction * t_c, with t_c the binary
  /// contact time of the two smallest grains. Allowed > 0 and up to the stability bound (2/omega
  /// of the stiffest binary contact): a larger step is refused before the first step.
  double time_step = std::numeric_limits<double>::quiet_NaN();
  /// Default dt / t_c [-], allowed (0, 0.5]. 1/20: a common DEM choice (about 20 steps per contact),
  /// measured here: binary collisions' restitution and contact time within 2 %, energy error 6e-4
  /// in an undamped dense gas (README, "Accuracy notes"); bench/accuracy.py measures q_sat from
  /// t_c/10 to t_c/80.
  double time_step_fraction = 1.0 / 20.0;
  /// Verlet skin [d], allowed (0, 2]. 0.2, measured: paper-water's throughput is flat from 0.1 to
  /// 0.3 d (README, bench/scenes.py --skin); paper-air does best at 0.3 d, its preset's. The contacts
  /// do not depend on it (the forces differ by rounding only).
  double skin = 0.2;
  /// When a grain has moved more than skin/2 since it was last searched for neighbours:
  /// "moved" (default) searches again only the grains that did (a whole rebuild when more than
  /// 1/8 of the grains did); "all" rebuilds the whole list. The same contacts either way; the
  /// forces differ by rounding only (the pairs are summed in another order). In saltation a few
  /// hundred fast grains of 15000 set the rebuild rate, and "moved" saves most of the list's cost
  /// (bench/scenes.py --rebuild).
  std::string neighbour_rebuild = "moved";
  /// Gravity [g], each component allowed [-10, 10]; the magnitude is 1 in reduced units, tilt it to
  /// model an incline. (0, 0, -1) (default): vertical; a scene tilts it by fluid.slope.
  double gravity_x = 0.0, gravity_y = 0.0, gravity_z = -1.0;
  /// Density ratio s = rho_p / rho_f for buoyancy (the z component of gravity times (1 - 1/s): the
  /// fluid's pressure is hydrostatic along z; along a slope see the coupled fluid) [-]; allowed > 1,
  /// +inf (default) = no fluid. A scene with a fluid sets it to fluid.density_ratio.
  double density_ratio = std::numeric_limits<double>::infinity();
  /// OpenMP threads, allowed [1, 256]. 1: a convention; a run is bit-identical for any count (README).
  int threads = 1;
  /// A contact whose overlap exceeds this fraction of the smaller diameter stops the run with an
  /// InstabilityError (diagnosis in the message) [-]. Allowed (0, 1]. 0.25: a convention, no
  /// physical reason: soft-sphere grains are meant to overlap by a small fraction of d (the
  /// stability map calls a run stable at a mean overlap below 1 % of d, README), so a quarter of a
  /// diameter means impacts too fast for the stiffness. The impact estimates refuse or warn against it.
  double max_overlap_fraction = 0.25;
  SleepOptions sleep;  ///< grain sleeping (off by default)
  /// true (default): the grains rotate, I = m d_p^2 / 10 (the paper's Eq. 1). false: they do not
  /// (angular velocities held at 0, torques unused), e.g. to compare with models of sliding grains.
  bool rotation = true;

  void validate(double min_diameter, double max_diameter) const;
};

/// Wall-clock seconds spent per phase since the last reset.
struct PhaseTimes {
  double neighbours = 0, contacts = 0, integration = 0, external = 0;
  double total() const { return neighbours + contacts + integration + external; }
};

/// The contact history a checkpoint keeps: every pair with a nonzero spring (grains i, j, image
/// shift of j, tangential and rolling spring displacements [d]) and the wall springs per grain.
struct ContactHistory {
  std::vector<std::int32_t> pair_i, pair_j;
  std::vector<std::int8_t> shift_x, shift_y;
  std::vector<double> tangential_x, tangential_y, tangential_z, rolling_x, rolling_y, rolling_z;
  std::vector<double> wall_tangential_x, wall_tangential_y, wall_tangential_z;
  std::vector<double> wall_rolling_x, wall_rolling_y, wall_rolling_z;
};

/// The grain-grain overlaps now, as fractions of the smaller diameter of each touching pair.
struct OverlapStats {
  std::size_t contacts = 0;
  double max_fraction = 0.0, mean_fraction = 0.0;
  std::int64_t worst_i = -1, worst_j = -1;  ///< the pair with the largest overlap (-1: none touching)
};

class Simulation {
 public:
  Simulation(const SimulationOptions& options, Grains grains);

  /// Advances n steps; throws InstabilityError (state kept as it was before the failing step's
  /// forces were used) when a contact overlap or a non-finite value shows the run went unstable.
  void step(std::size_t n = 1);
  /// Steps until time() >= t [sqrt(d/g)]; t must be finite and at most max_steps_per_call steps
  /// ahead (ParameterError otherwise). A t <= time() does nothing.
  void run_until(double t);
  static constexpr double max_steps_per_call = 1e15;

  double time() const { return time_; }
  std::size_t steps() const { return steps_; }
  double time_step() const { return dt_; }
  /// Binary contact time of the two smallest grains and the stability bound of the step [sqrt(d/g)].
  double contact_time() const { return contact_time_; }
  double stable_time_step() const { return stable_dt_; }

  Grains& grains() { return grains_; }
  const Grains& grains() const { return grains_; }
  const NeighbourList& neighbours() const { return list_; }
  NeighbourList& neighbours() { return list_; }
  const SimulationOptions& options() const { return options_; }
  const contact::ContactModel& contact_model() const { return model_; }

  void add_force_term(std::shared_ptr<ForceTerm> term);

  // --- Checkpoints. The state between two steps is: the grains (every array, the last loads and
  // drag conductances included), time, step count, the contact history and the force terms'
  // own state. A checkpoint first calls canonicalize(), which rebuilds the neighbour list from
  // the positions and the history alone; restore() ends with the same rebuild, so a restored
  // run continues bit-identically to the run that wrote the checkpoint.
  void canonicalize();
  ContactHistory contact_history() const;
  /// Replaces the state (after construction and add_force_term): grains as saved (same count and
  /// order), time, steps, history; then canonicalize(). Force terms restore their own state.
  void restore(const Grains& grains, double time, std::size_t steps, const ContactHistory& history);
  void clear_force_terms() { terms_.clear(); }

  /// The overlaps of the touching pairs now (a stability diagnostic: they should stay a few % of d).
  OverlapStats overlaps() const;
  /// The largest overlap any evaluated contact (grain-grain or grain-wall) reached in a step
  /// since construction, restore() or the last reset_peak_overlap() [d]: how close a run came to
  /// the max_overlap_fraction stop (a fraction of the smaller diameter) between samples, e.g. at
  /// the fastest impacts. Load re-evaluations without a step (construction, add_force_term) do not
  /// count, nor do contacts between two sleeping grains (not evaluated). pysed's Simulation.run
  /// reads and resets it at each sample.
  double peak_overlap() const { return peak_overlap_; }
  void reset_peak_overlap() { peak_overlap_ = 0.0; }
  /// Grains asleep now (0 when sleeping is off; fixed grains not counted).
  std::size_t sleeping_count() const;

  /// Kinetic energy (translation + rotation) of mobile grains [m g d].
  double kinetic_energy() const { return grains_.kinetic_energy(); }
  /// Gravitational (with buoyancy) potential energy plus elastic normal-spring energy of all
  /// contacts and walls [m g d]. Tangential springs are not included.
  double potential_energy() const;

  const PhaseTimes& phase_times() const { return times_; }
  void reset_phase_times() { times_ = PhaseTimes{}; }

 private:
  template <class Law>
  void advance(const Law& law, std::size_t n);
  // dt_history: the time over which the springs' history advances (dt in a step, 0 when loads are
  // only re-evaluated, e.g. at construction).
  template <class Law>
  void compute_loads(const Law& law, double dt_history);
  template <class Law>
  void pair_forces(const Law& law, double dt_history);
  /// Sleep: sleeping on; Spin: rotation on (off: no torques, w stays 0). Both chosen once per call,
  /// as template arguments, so the loops pay for neither when it is off.
  template <class Law, bool Sleep, bool Spin>
  void pair_forces_impl(const Law& law, double dt_history);
  template <class Law>
  void wall_forces(const Law& law, double dt_history);
  /// Half kick v += dt/2 a, w += dt/2 alpha (twice with Owed: the previous step's closing half
  /// kick first). With Drift (start of a step) also x += dt v and the loads cleared, in the same
  /// pass; it then returns the largest squared displacement since the last list build (+inf if a
  /// value is not finite or there is no list yet).
  template <bool Drift, bool Owed>
  double kick();
  template <bool Drift, bool Owed, bool Sleep, bool Spin>
  double kick_all();
  void rebuild();
  // The grains that moved more than skin/2 searched again (neighbour_rebuild), then the walls.
  void refresh_neighbours();
  // The grains that may reach a wall before they move skin/2 from their reference.
  void find_wall_candidates();
  /// Sleep arrays for sleeping on (kept if the grains carry them, else every mobile grain awake and
  /// the fixed ones asleep), none for sleeping off.
  void init_sleep();
  [[noreturn]] void report_non_finite() const;

  SimulationOptions options_;
  Grains grains_;
  contact::ContactModel model_;
  NeighbourList list_;
  std::vector<std::shared_ptr<ForceTerm>> terms_;
  // Pairs in contact this step, compacted strip by strip (order kept): [strip_begin[s], touching_end_[s]).
  Array<std::int32_t> touching_, touching_prev_;
  Array<std::uint8_t> touching_flag_;
  std::vector<std::size_t> touching_end_, touching_prev_end_;
  bool pairs_renumbered_ = true;  // set by a rebuild: the previous touching set is meaningless
  AwakePairs awake_pairs_;        // with sleeping: the listed pairs with an awake grain
  bool scan_awake_pairs_ = true;  // options_.sleep.pair_scan == "awake", read once (not per step)
  Array<std::int32_t> floor_candidates_, lid_candidates_;  // grains that may touch a wall before the next rebuild
  double dt_ = 0, time_ = 0, contact_time_ = 0, stable_dt_ = 0;
  double peak_overlap_ = 0;  // see peak_overlap()
  double ax_ = 0, ay_ = 0, az_ = 0;  // gravity with buoyancy
  std::size_t steps_ = 0;
  PhaseTimes times_;
  // per-pair loads from the vectorised pass, scattered in the second pass
  Array<double> pf_x_, pf_y_, pf_z_, pt_x_, pt_y_, pt_z_, pr_x_, pr_y_, pr_z_;
  Array<double> nh_x_, nh_y_, nh_z_, nr_x_, nr_y_, nr_z_;  // new history of the touching pairs
  Array<std::int32_t> pc_i_, pc_j_;  // the grains of each touching pair, in the compacted order
  Array<double> wall_hist_tx_, wall_hist_ty_, wall_hist_tz_, wall_hist_rx_, wall_hist_ry_, wall_hist_rz_;
};

}  // namespace sed
