#include "libsed/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "libsed/error.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sed {

namespace {
using Clock = std::chrono::steady_clock;
inline double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
}  // namespace

void SleepOptions::validate() const {
  check_range("sleep.speed", speed, 0.0, 1.0, false, true, "sqrt(g d)");
  check_range("sleep.duration", duration, 0.0, 1000.0, false, true, "sqrt(d/g)");
  check_range("sleep.drag_fraction", drag_fraction, 0.0, 10.0, false, true, "of the buoyant weight");
  if (pair_scan != "awake" && pair_scan != "all")
    throw unknown_name_error("sleep.pair_scan", pair_scan, {"all", "awake"});
}

void SimulationOptions::validate(double min_diameter, double max_diameter) const {
  domain.validate(max_diameter);
  sleep.validate();
  contact.validate();
  if (!std::isnan(time_step)) check_positive("time_step", time_step, "sqrt(d/g)");
  check_range("time_step_fraction", time_step_fraction, 0.0, 0.5, false, true, "of the contact time t_c");
  check_range("skin", skin, 0.0, 2.0, false, true, "d");
  if (neighbour_rebuild != "moved" && neighbour_rebuild != "all")
    throw unknown_name_error("neighbour_rebuild", neighbour_rebuild, {"all", "moved"});
  check_range("gravity_x", gravity_x, -10.0, 10.0, true, true, "g");
  check_range("gravity_y", gravity_y, -10.0, 10.0, true, true, "g");
  check_range("gravity_z", gravity_z, -10.0, 10.0, true, true, "g");
  if (!(std::isinf(density_ratio) && density_ratio > 0))
    check_range("density_ratio", density_ratio, 1.0, INFINITY, false, true, "rho_p / rho_f");
  check_range("threads", threads, 1, 256, true, true);
  check_range("max_overlap_fraction", max_overlap_fraction, 0.0, 1.0, false, true, "of the smaller diameter");
  (void)min_diameter;
}

Simulation::Simulation(const SimulationOptions& options, Grains grains)
    : options_(options), grains_(std::move(grains)), model_(contact::make(options.contact)), list_(options.skin) {
  grains_.validate();
  const std::size_t n = grains_.size();
  if (n == 0) throw ParameterError("grains: the scene has no grains (need at least 1)");
  double dmin = INFINITY, dmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    dmin = std::min(dmin, grains_.diameter[i]);
    dmax = std::max(dmax, grains_.diameter[i]);
  }
  options_.validate(dmin, dmax);
  scan_awake_pairs_ = options_.sleep.pair_scan == "awake";
  for (std::size_t i = 0; i < n; ++i) {
    if (grains_.z[i] < 0.0)
      throw ParameterError("grain " + std::to_string(i) + " z = " + detail::format_value(grains_.z[i]) +
                           " is below the bottom plane: must be >= 0 (d)");
    if (options_.domain.has_lid() && grains_.z[i] > options_.domain.height_z)
      throw ParameterError("grain " + std::to_string(i) + " z = " + detail::format_value(grains_.z[i]) +
                           " is above the lid: must be <= domain.height_z = " +
                           detail::format_value(options_.domain.height_z) + " (d)");
  }
  contact_time_ = contact::binary_contact_time(options_.contact, dmin, dmin, false);
  stable_dt_ = contact::stability_time_step(options_.contact, dmin);
  dt_ = std::isnan(options_.time_step) ? options_.time_step_fraction * contact_time_ : options_.time_step;
  if (dt_ > stable_dt_) {
    std::ostringstream m;
    m << "time_step = " << dt_ << " exceeds the stability bound " << stable_dt_
      << " sqrt(d/g) (2/omega of the stiffest binary contact, grains of diameter " << dmin
      << "): must be <= " << stable_dt_ << "; the default is t_c/20 = " << contact_time_ / 20.0;
    throw ParameterError(m.str());
  }
  const double buoyancy = std::isinf(options_.density_ratio) ? 1.0 : 1.0 - 1.0 / options_.density_ratio;
  // Buoyancy comes from the fluid's hydrostatic pressure, whose gradient is along z (the fluid
  // column's axis): it reduces the z component only. Along a slope (gravity_x != 0) the fluid's
  // own weight reaches the grains through the Archimedes shear force V dtau_f/dz of the coupled
  // fluid (dtau_f/dz = -rho_f g sin(slope) in clear fluid), not through buoyancy.
  ax_ = options_.gravity_x;
  ay_ = options_.gravity_y;
  az_ = options_.gravity_z * buoyancy;
  for (auto* h : {&wall_hist_tx_, &wall_hist_ty_, &wall_hist_tz_, &wall_hist_rx_, &wall_hist_ry_, &wall_hist_rz_})
    h->assign(n, 0.0);
  init_sleep();  // grains that carry a sleep state (copied from a run) keep it
  if (!options_.rotation)
    for (auto* w : {&grains_.wx, &grains_.wy, &grains_.wz}) std::fill(w->begin(), w->end(), 0.0);
  rebuild();
  std::visit([&](const auto& law) { compute_loads(law, 0.0); }, model_);
}

void Simulation::init_sleep() {
  Grains& g = grains_;
  const std::size_t n = g.size();
  if (!options_.sleep.enabled) {
    g.sleep_state.clear();
    g.sleep_clock.clear();
    return;
  }
  if (g.sleep_state.size() != n || g.sleep_clock.size() != n) {
    g.sleep_state.assign(n, 0.0);
    g.sleep_clock.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) g.sleep_state[i] = g.fixed[i] ? 1.0 : 0.0;
  }
}

std::size_t Simulation::sleeping_count() const {
  const Grains& g = grains_;
  std::size_t k = 0;
  for (std::size_t i = 0; i < g.sleep_state.size(); ++i) k += (!g.fixed[i] && g.sleep_state[i] > 0.0) ? 1 : 0;
  return k;
}

// With neighbour_rebuild = "moved": the free slots a build leaves per strip for the pairs of grains
// searched again (a fraction of its pairs), the share of grains moved beyond which the whole list is
// rebuilt instead, and the displacement (a fraction of skin/2) beyond which a grain is searched
// again along with those that passed skin/2, so that the fast grains are searched together rather
// than one refresh each. Measured (paper size, developed states, 3000 steps, 1 thread): the list
// took 1.08 s with the grains past skin/2 alone (2010 refreshes), 0.37 s with those past 0.7
// skin/2, 0.31 s past 0.5 skin/2 (533 refreshes), 0.27 s past 0.3 skin/2 in paper-air at a 0.3 d
// skin (whole rebuilds: 2.66 s at the 0.5 d skin); 1.39 s, 0.10 s and 0.10 s in paper-water.
constexpr double kSpareSlots = 0.1;
constexpr double kRefreshShare = 1.0 / 8.0;
constexpr double kRefreshAlong = 0.5;

void Simulation::rebuild() {
  list_.build(grains_, options_.domain, 16, options_.threads, options_.neighbour_rebuild == "moved" ? kSpareSlots : 0.0);
  pairs_renumbered_ = true;
  find_wall_candidates();
}

void Simulation::refresh_neighbours() {
  if (options_.neighbour_rebuild == "all") return rebuild();
  const std::vector<std::int32_t> moved = list_.moved(grains_, kRefreshAlong);
  if (static_cast<double>(moved.size()) > kRefreshShare * static_cast<double>(grains_.size())) return rebuild();
  list_.refresh(grains_, moved);
  pairs_renumbered_ = true;
  find_wall_candidates();
}

void Simulation::find_wall_candidates() {
  // Walls: grains whose reference is within skin/2 of a wall (they move less than skin/2 from it
  // before they are searched again), or that still carry a wall history.
  floor_candidates_.clear();
  lid_candidates_.clear();
  const Grains& g = grains_;
  const double* z0 = list_.reference_z().data();
  const double reach = 0.5 * list_.skin();
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.fixed[i]) continue;
    const double r = 0.5 * g.diameter[i];
    const bool history = wall_hist_tx_[i] != 0 || wall_hist_ty_[i] != 0 || wall_hist_tz_[i] != 0 ||
                         wall_hist_rx_[i] != 0 || wall_hist_ry_[i] != 0 || wall_hist_rz_[i] != 0;
    if (z0[i] - r < reach || history) floor_candidates_.push_back(static_cast<std::int32_t>(i));
    if (options_.domain.has_lid() && options_.domain.height_z - z0[i] - r < reach)
      lid_candidates_.push_back(static_cast<std::int32_t>(i));
  }
}

void Simulation::canonicalize() { rebuild(); }

ContactHistory Simulation::contact_history() const {
  ContactHistory h;
  const NeighbourList& l = list_;
  for (std::size_t p = 0; p < l.size(); ++p) {
    if (l.hist_tx[p] == 0 && l.hist_ty[p] == 0 && l.hist_tz[p] == 0 && l.hist_rx[p] == 0 && l.hist_ry[p] == 0 &&
        l.hist_rz[p] == 0)
      continue;
    h.pair_i.push_back(l.pair_i[p]);
    h.pair_j.push_back(l.pair_j[p]);
    h.shift_x.push_back(l.shift_x[p]);
    h.shift_y.push_back(l.shift_y[p]);
    h.tangential_x.push_back(l.hist_tx[p]);
    h.tangential_y.push_back(l.hist_ty[p]);
    h.tangential_z.push_back(l.hist_tz[p]);
    h.rolling_x.push_back(l.hist_rx[p]);
    h.rolling_y.push_back(l.hist_ry[p]);
    h.rolling_z.push_back(l.hist_rz[p]);
  }
  h.wall_tangential_x.assign(wall_hist_tx_.begin(), wall_hist_tx_.end());
  h.wall_tangential_y.assign(wall_hist_ty_.begin(), wall_hist_ty_.end());
  h.wall_tangential_z.assign(wall_hist_tz_.begin(), wall_hist_tz_.end());
  h.wall_rolling_x.assign(wall_hist_rx_.begin(), wall_hist_rx_.end());
  h.wall_rolling_y.assign(wall_hist_ry_.begin(), wall_hist_ry_.end());
  h.wall_rolling_z.assign(wall_hist_rz_.begin(), wall_hist_rz_.end());
  return h;
}

void Simulation::restore(const Grains& grains, double time, std::size_t steps, const ContactHistory& h) {
  grains.validate();
  const std::size_t n = grains_.size();
  if (grains.size() != n)
    throw ParameterError("checkpoint: " + std::to_string(grains.size()) + " grains, but the scene has " +
                         std::to_string(n));
  for (std::size_t i = 0; i < n; ++i)
    if (grains.diameter[i] != grains_.diameter[i] || grains.fixed[i] != grains_.fixed[i])
      throw ParameterError("checkpoint: grain " + std::to_string(i) + " differs from the scene's (diameter or fixed)");
  const std::size_t m = h.pair_i.size();
  for (const auto* v : {&h.tangential_x, &h.tangential_y, &h.tangential_z, &h.rolling_x, &h.rolling_y, &h.rolling_z})
    if (v->size() != m) throw ParameterError("checkpoint: contact history arrays differ in length");
  if (h.pair_j.size() != m || h.shift_x.size() != m || h.shift_y.size() != m)
    throw ParameterError("checkpoint: contact history arrays differ in length");
  for (const auto* v : {&h.wall_tangential_x, &h.wall_tangential_y, &h.wall_tangential_z, &h.wall_rolling_x,
                        &h.wall_rolling_y, &h.wall_rolling_z})
    if (v->size() != n) throw ParameterError("checkpoint: wall history needs one value per grain");
  for (std::size_t p = 0; p < m; ++p)
    if (h.pair_i[p] < 0 || h.pair_j[p] < 0 || static_cast<std::size_t>(h.pair_i[p]) >= n ||
        static_cast<std::size_t>(h.pair_j[p]) >= n)
      throw ParameterError("checkpoint: contact " + std::to_string(p) + " names a grain that does not exist");
  check_finite("checkpoint time", time, "sqrt(d/g)");
  grains_ = grains;
  init_sleep();  // a checkpoint without sleep state (sleeping was off) starts with every grain awake
  if (!options_.rotation)  // as at construction: rotation off keeps every w at 0 (the loops no longer read it)
    for (auto* w : {&grains_.wx, &grains_.wy, &grains_.wz}) std::fill(w->begin(), w->end(), 0.0);
  time_ = time;
  steps_ = steps;
  peak_overlap_ = 0.0;
  NeighbourList& l = list_;
  auto put = [m](auto& dst, const auto& src) {
    dst.resize(m);
    std::copy(src.begin(), src.end(), dst.begin());
  };
  put(l.pair_i, h.pair_i);
  put(l.pair_j, h.pair_j);
  put(l.shift_x, h.shift_x);
  put(l.shift_y, h.shift_y);
  put(l.hist_tx, h.tangential_x);
  put(l.hist_ty, h.tangential_y);
  put(l.hist_tz, h.tangential_z);
  put(l.hist_rx, h.rolling_x);
  put(l.hist_ry, h.rolling_y);
  put(l.hist_rz, h.rolling_z);
  std::copy(h.wall_tangential_x.begin(), h.wall_tangential_x.end(), wall_hist_tx_.begin());
  std::copy(h.wall_tangential_y.begin(), h.wall_tangential_y.end(), wall_hist_ty_.begin());
  std::copy(h.wall_tangential_z.begin(), h.wall_tangential_z.end(), wall_hist_tz_.begin());
  std::copy(h.wall_rolling_x.begin(), h.wall_rolling_x.end(), wall_hist_rx_.begin());
  std::copy(h.wall_rolling_y.begin(), h.wall_rolling_y.end(), wall_hist_ry_.begin());
  std::copy(h.wall_rolling_z.begin(), h.wall_rolling_z.end(), wall_hist_rz_.begin());
  canonicalize();
}

void Simulation::add_force_term(std::shared_ptr<ForceTerm> term) {
  if (!term) throw ParameterError("force term: null");
  term->set_threads(options_.threads);
  terms_.push_back(std::move(term));
  std::visit([&](const auto& law) { compute_loads(law, 0.0); }, model_);
}

void Simulation::step(std::size_t n) {
  std::visit([&](const auto& law) { advance(law, n); }, model_);
}

void Simulation::run_until(double t) {
  check_finite("t", t, "sqrt(d/g)");
  if (t <= time_) return;
  const double n = std::ceil((t - time_) / dt_ - 1e-9);
  if (!(n <= max_steps_per_call)) {
    std::ostringstream m;
    m << "t = " << detail::format_value(t) << " is too far ahead: from time " << detail::format_value(time_)
      << " it takes " << n << " steps of " << dt_ << " sqrt(d/g); at most " << max_steps_per_call
      << " steps are allowed per call";
    throw ParameterError(m.str());
  }
  step(static_cast<std::size_t>(n));
}

namespace {

struct KickArrays {
  double *__restrict x, *__restrict y, *__restrict z, *__restrict vx, *__restrict vy, *__restrict vz;
  double *__restrict wx, *__restrict wy, *__restrict wz, *__restrict fx, *__restrict fy, *__restrict fz;
  double *__restrict tx, *__restrict ty, *__restrict tz;
  const double *__restrict im, *__restrict ii, *__restrict x0, *__restrict y0, *__restrict z0;
  const double *__restrict dk, *__restrict dux, *__restrict duy, *__restrict duz;  // implicit drag
  double *__restrict sleep, *__restrict clock;  // sleeping (Grains::sleep_state, sleep_clock)
  const double* __restrict dia;
};

// Sleeping's constants for a kick: the squared sleep speed, the time to fall asleep, and the
// squared drag (per unit mass) that wakes a sleeping grain.
struct SleepConstants {
  double speed2 = 0, duration = 0, wake_accel2 = 0;
};

// Grains [begin, end): half kick (twice with Owed: the previous step's closing half kick, the same
// operations), then with Drift the drift, the loads cleared, the displacement since the last list
// build and a finiteness probe. A plain counted loop the compiler vectorises.
// With Sleep, a sleeping grain keeps velocity 0 in every pass, and a Drift pass updates the sleep
// state: a grain woken in the last step (state 2) or pushed by the fluid's drag wakes (it moves from
// the next pass on, after its contacts have all been evaluated once), one slow for long enough
// falls asleep and stops.
// Without Spin (rotation off) the angular velocities stay 0 and the torques are neither read nor
// integrated (they are still cleared: a force term may write them).
template <bool Drift, bool Owed, bool Drag, bool Sleep, bool Spin>
void kick_range(const KickArrays& a, double h, double dt, double ax, double ay, double az, bool have_reference,
                const SleepConstants& sc, std::size_t begin, std::size_t end, double& moved2_out, int& bad_out) {
  double *__restrict x = a.x, *__restrict y = a.y, *__restrict z = a.z;
  double *__restrict vx = a.vx, *__restrict vy = a.vy, *__restrict vz = a.vz;
  double *__restrict wx = a.wx, *__restrict wy = a.wy, *__restrict wz = a.wz;
  double *__restrict fx = a.fx, *__restrict fy = a.fy, *__restrict fz = a.fz;
  double *__restrict tx = a.tx, *__restrict ty = a.ty, *__restrict tz = a.tz;
  const double *__restrict im = a.im, *__restrict ii = a.ii;
  const double *__restrict x0 = a.x0, *__restrict y0 = a.y0, *__restrict z0 = a.z0;
  const double *__restrict dk = a.dk, *__restrict dux = a.dux, *__restrict duy = a.duy, *__restrict duz = a.duz;
  double *__restrict sleep = a.sleep, *__restrict clock = a.clock;
  const double* __restrict dia = a.dia;
  double moved2 = 0.0;
  int bad = 0;
  // End of a drift for grain i now at (px, py, pz): its loads cleared; returns its squared
  // displacement since the list's last search (0 without one), for the rebuild criterion.
  auto drifted = [&](std::size_t i, double px, double py, double pz) {
    fx[i] = fy[i] = fz[i] = 0.0;
    tx[i] = ty[i] = tz[i] = 0.0;
    if (!have_reference) return 0.0;
    const double dx = px - x0[i], dy = py - y0[i], dz = pz - z0[i];
    return dx * dx + dy * dy + dz * dz;
  };
#pragma omp simd reduction(max : moved2) reduction(+ : bad)
  for (std::size_t i = begin; i < end; ++i) {
    if constexpr (Sleep && Drift && Owed) {
      // Inside a call (Owed: not its first pass, whose full pass zeroes any velocity written into a
      // sleeper between calls), a grain asleep before this pass (fixed ones too) stays at rest: its
      // velocities are +0 (written so below), its position does not change. What the full pass would
      // do for it is its wake test, its loads cleared, its share of the rebuild criterion and its
      // finiteness probe: only that, without its velocities and arithmetic (the kick is scalar
      // code; most of a bed sleeps).
      const double state = sleep[i];
      if (state > 0.0) {
        bool pushed = false;
        if constexpr (Drag) {
          const double k = dk[i] * im[i];
          pushed = k * k * (dux[i] * dux[i] + duy[i] * duy[i] + duz[i] * duz[i]) > sc.wake_accel2;
        }
        sleep[i] = (state > 1.5 || (im[i] > 0.0 && pushed)) ? 0.0 : 1.0;
        clock[i] = 0.0;
        const double px = x[i], py = y[i], pz = z[i];
        // a non-finite load makes the full pass's velocity non-finite: the same here, for the
        // diagnosis (report_non_finite names the grain)
        const double loads = fx[i] + fy[i] + fz[i] + (Spin ? tx[i] + ty[i] + tz[i] : 0.0);
        const double d2 = drifted(i, px, py, pz);
        moved2 = d2 > moved2 ? d2 : moved2;
        const double probe = px + py + pz + loads;
        if (probe - probe != 0.0) {
          vx[i] = probe - probe;  // NaN
          ++bad;
        }
        continue;
      }
    }
    const double mobile = im[i] > 0.0 ? 1.0 : 0.0;
    const double gx = fx[i] * im[i] + mobile * ax, gy = fy[i] * im[i] + mobile * ay, gz = fz[i] * im[i] + mobile * az;
    double ex = 0.0, ey = 0.0, ez = 0.0, qx = 0.0, qy = 0.0, qz = 0.0;
    if constexpr (Spin) {
      ex = tx[i] * ii[i], ey = ty[i] * ii[i], ez = tz[i] * ii[i];
      qx = wx[i], qy = wy[i], qz = wz[i];
    }
    double ux = vx[i], uy = vy[i], uz = vz[i];
    // Semi-implicit drag: v <- (v + h (a + c u_f)) / (1 + h c), c = k / m (0 for fixed grains).
    const double c = Drag ? h * dk[i] * im[i] : 0.0, inv = Drag ? 1.0 / (1.0 + c) : 1.0;
    for (int kick = 0; kick < (Owed ? 2 : 1); ++kick) {  // Owed: the previous step's closing half kick first
      if constexpr (Drag) {
        ux = (ux + h * gx + c * dux[i]) * inv;
        uy = (uy + h * gy + c * duy[i]) * inv;
        uz = (uz + h * gz + c * duz[i]) * inv;
      } else {
        ux += h * gx;
        uy += h * gy;
        uz += h * gz;
      }
      if constexpr (Spin) {
        qx += h * ex;
        qy += h * ey;
        qz += h * ez;
      }
    }
    if constexpr (Sleep) {
      const double state = sleep[i];
      // asleep before this pass: stays at rest. u - u is +0 for a finite u (never -0, which a
      // product by 0 could give) and NaN for a non-finite one, which the probe then reports.
      const bool awake = !(state > 0.0);
      ux = awake ? ux : ux - ux, uy = awake ? uy : uy - uy, uz = awake ? uz : uz - uz;
      qx = awake ? qx : qx - qx, qy = awake ? qy : qy - qy, qz = awake ? qz : qz - qz;
      if constexpr (Drift) {
        const double r = 0.5 * dia[i];
        const double v2 = ux * ux + uy * uy + uz * uz, w2 = (qx * qx + qy * qy + qz * qz) * r * r;
        const bool slow = awake && mobile > 0.0 && v2 < sc.speed2 && w2 < sc.speed2;
        const double t = slow ? clock[i] + dt : 0.0;
        const bool falls = t >= sc.duration;
        double pushed = 0.0;
        if constexpr (Drag) {
          const double k = dk[i] * im[i];
          pushed = k * k * (dux[i] * dux[i] + duy[i] * duy[i] + duz[i] * duz[i]) > sc.wake_accel2 ? 1.0 : 0.0;
        }
        const bool wakes = state > 1.5 || (state > 0.0 && mobile > 0.0 && pushed > 0.0);
        sleep[i] = awake ? (falls ? 1.0 : 0.0) : (wakes ? 0.0 : 1.0);
        clock[i] = falls ? 0.0 : t;
        ux = falls ? ux - ux : ux, uy = falls ? uy - uy : uy, uz = falls ? uz - uz : uz;
        qx = falls ? qx - qx : qx, qy = falls ? qy - qy : qy, qz = falls ? qz - qz : qz;
      }
    }
    vx[i] = ux, vy[i] = uy, vz[i] = uz;
    if constexpr (Spin) wx[i] = qx, wy[i] = qy, wz[i] = qz;
    if constexpr (Drift) {
      const double px = x[i] + dt * ux, py = y[i] + dt * uy, pz = z[i] + dt * uz;
      x[i] = px, y[i] = py, z[i] = pz;
      const double d2 = drifted(i, px, py, pz);
      moved2 = d2 > moved2 ? d2 : moved2;
      const double probe = px + py + pz + ux + uy + uz + qx + qy + qz;
      bad += (probe - probe != 0.0) ? 1 : 0;  // NaN or infinity
    }
  }
  moved2_out = moved2;
  bad_out = bad;
}

}  // namespace

template <bool Drift, bool Owed>
double Simulation::kick() {
  if (options_.rotation)
    return options_.sleep.enabled ? kick_all<Drift, Owed, true, true>() : kick_all<Drift, Owed, false, true>();
  return options_.sleep.enabled ? kick_all<Drift, Owed, true, false>() : kick_all<Drift, Owed, false, false>();
}

template <bool Drift, bool Owed, bool Sleep, bool Spin>
double Simulation::kick_all() {
  Grains& g = grains_;
  const std::size_t n = g.size();
  const bool have_reference = list_.reference_x().size() == n;
  const KickArrays a{g.x.data(),  g.y.data(),  g.z.data(),  g.vx.data(), g.vy.data(), g.vz.data(), g.wx.data(),
                     g.wy.data(), g.wz.data(), g.fx.data(), g.fy.data(), g.fz.data(), g.tx.data(), g.ty.data(),
                     g.tz.data(), g.inv_mass.data(), g.inv_inertia.data(), list_.reference_x().data(),
                     list_.reference_y().data(), list_.reference_z().data(), g.drag_k.data(), g.drag_ux.data(),
                     g.drag_uy.data(), g.drag_uz.data(), g.sleep_state.data(), g.sleep_clock.data(),
                     g.diameter.data()};
  const bool drag = g.drag_k.size() == n;
  SleepConstants sc;
  if constexpr (Sleep) {
    const SleepOptions& so = options_.sleep;
    const double weight = std::sqrt(ax_ * ax_ + ay_ * ay_ + az_ * az_);  // buoyant weight per unit mass
    sc = {so.speed * so.speed, so.duration, so.drag_fraction * so.drag_fraction * weight * weight};
  }
  double moved2 = 0.0;
  int bad = 0;
#pragma omp parallel num_threads(options_.threads) reduction(max : moved2) reduction(+ : bad)
  {
    int t = 0, nt = 1;
#ifdef _OPENMP
    t = omp_get_thread_num();
    nt = omp_get_num_threads();
#endif
    double m = 0.0;
    int b = 0;
    const std::size_t b0 = n * t / nt, b1 = n * (t + 1) / nt;
    if (drag)
      kick_range<Drift, Owed, true, Sleep, Spin>(a, 0.5 * dt_, dt_, ax_, ay_, az_, have_reference, sc, b0, b1, m, b);
    else
      kick_range<Drift, Owed, false, Sleep, Spin>(a, 0.5 * dt_, dt_, ax_, ay_, az_, have_reference, sc, b0, b1, m, b);
    moved2 = std::max(moved2, m);
    bad += b;
  }
  if (bad || !have_reference) return INFINITY;
  return moved2;
}

void Simulation::report_non_finite() const {
  const Grains& g = grains_;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!std::isfinite(g.x[i] + g.y[i] + g.z[i] + g.vx[i] + g.vy[i] + g.vz[i] + g.wx[i] + g.wy[i] + g.wz[i])) {
      std::ostringstream m;
      m << "the run went unstable at step " << steps_ + 1 << " (t = " << time_ + dt_ << "): grain " << i
        << " has a non-finite position, velocity or angular velocity: either a non-finite value was written into"
        << " the state, or the time step " << dt_ << " sqrt(d/g) is too large for it (the default is t_c/20 = "
        << contact_time_ / 20.0 << ")";
      throw InstabilityError(m.str());
    }
  throw InstabilityError("the run went unstable at step " + std::to_string(steps_ + 1) + ": non-finite state");
}

template <class Law>
void Simulation::advance(const Law& law, std::size_t nsteps) {
  // Inside a call, a step's closing half kick is folded into the next step's opening pass: the same
  // operations in the same order, so results do not depend on how steps are chunked (tested).
  for (std::size_t s = 0; s < nsteps; ++s) {
    const auto t0 = Clock::now();
    const double moved2 = s > 0 ? kick<true, true>() : kick<true, false>();
    const auto t1 = Clock::now();
    if (!(moved2 <= 0.25 * list_.skin() * list_.skin())) {
      if (!(moved2 < INFINITY) && list_.reference_x().size() == grains_.size()) report_non_finite();
      refresh_neighbours();
    }
    const auto t2 = Clock::now();
    compute_loads(law, dt_);
    const auto t3 = Clock::now();
    if (s + 1 == nsteps) kick<false, false>();
    const auto t4 = Clock::now();
    time_ += dt_;
    ++steps_;
    times_.integration += seconds(t0, t1) + seconds(t3, t4);
    times_.neighbours += seconds(t1, t2);
  }
}

template <class Law>
void Simulation::compute_loads(const Law& law, double dt_history) {
  const auto t0 = Clock::now();
  if (dt_history == 0.0) grains_.clear_loads();  // inside a step, the opening kick has cleared them
  pair_forces(law, dt_history);
  wall_forces(law, dt_history);
  const auto t1 = Clock::now();
  for (auto& term : terms_) term->add(grains_, time_ + dt_);
  const auto t2 = Clock::now();
  times_.contacts += seconds(t0, t1);
  times_.external += seconds(t1, t2);
}

namespace {

struct PairArrays {
  const std::int32_t *__restrict pi, *__restrict pj;
  // Each pair's periodic image shifts and the offsets [d] they index (NeighbourList::offset_table_x):
  // two bytes a pair read instead of two doubles, the tables staying in L1.
  const std::int8_t *__restrict shx, *__restrict shy;
  const double *__restrict xo, *__restrict yo;
  double *__restrict htx, *__restrict hty, *__restrict htz, *__restrict hrx, *__restrict hry, *__restrict hrz;
  const double *__restrict x, *__restrict y, *__restrict z, *__restrict vx, *__restrict vy, *__restrict vz;
  const double *__restrict wx, *__restrict wy, *__restrict wz, *__restrict dia, *__restrict im;
  double *__restrict fx, *__restrict fy, *__restrict fz, *__restrict tx, *__restrict ty, *__restrict tz;
  double *__restrict rx, *__restrict ry, *__restrict rz;
  double *__restrict nhx, *__restrict nhy, *__restrict nhz, *__restrict nrx, *__restrict nry, *__restrict nrz;
  const double* __restrict sleep;  // Grains::sleep_state (with Sleep)
  std::int32_t *__restrict ci, *__restrict cj;  // the grains of each touching pair, compacted (pair_kernel)
};

// 1 when at least one grain of a pair is awake (sleep state 0), else 0: both sleep states are read
// and combined without a branch (a short-circuit && here kept the loop from vectorising; a
// mispredicted branch per pair made the compaction 3 times slower with sleeping on).
inline std::uint8_t awake_pair(double state_i, double state_j) {
  return (state_i < state_j ? state_i : state_j) > 0.0 ? 0 : 1;
}

// Marks the pairs of [begin, end) whose loads are evaluated: those that touch (with Sleep, not
// those between two sleeping or fixed grains: nothing moves there, their springs keep their state);
// their indices are compacted, in order, from list + begin. With reset_all, every pair that does not
// touch gets its history reset (after a rebuild); otherwise reset_ended() does it for the few
// contacts that just ended. Returns the end of the compacted range. Two loops: the geometry
// vectorises, the compaction is a cheap scalar pass.
template <bool Sleep>
std::size_t compact_touching(const PairArrays& a, std::uint8_t* __restrict flag, std::int32_t* __restrict list,
                             std::size_t begin, std::size_t end, bool reset_all) {
  const std::int32_t *__restrict pi = a.pi, *__restrict pj = a.pj;
  const double *__restrict x = a.x, *__restrict y = a.y, *__restrict z = a.z, *__restrict dia = a.dia;
  const std::int8_t *__restrict shx = a.shx, *__restrict shy = a.shy;
  const double *__restrict xo = a.xo, *__restrict yo = a.yo;
  double *__restrict htx = a.htx, *__restrict hty = a.hty, *__restrict htz = a.htz;
  double *__restrict hrx = a.hrx, *__restrict hry = a.hry, *__restrict hrz = a.hrz;
  const double* __restrict sl = a.sleep;
  if (reset_all) {
#pragma omp simd
    for (std::size_t p = begin; p < end; ++p) {
      const std::int32_t i = pi[p], j = pj[p];
      const double dx = x[j] + xo[shx[p]] - x[i], dy = y[j] + yo[shy[p]] - y[i], dz = z[j] - z[i];
      const double rs = 0.5 * (dia[i] + dia[j]);
      const bool touching = dx * dx + dy * dy + dz * dz < rs * rs;
      std::uint8_t evaluate = touching ? 1 : 0;
      if constexpr (Sleep) evaluate &= awake_pair(sl[i], sl[j]);
      flag[p] = evaluate;
      const double keep = touching ? 1.0 : 0.0;
      htx[p] *= keep;
      hty[p] *= keep;
      htz[p] *= keep;
      hrx[p] *= keep;
      hry[p] *= keep;
      hrz[p] *= keep;
    }
  } else {
#pragma omp simd
    for (std::size_t p = begin; p < end; ++p) {
      const std::int32_t i = pi[p], j = pj[p];
      const double dx = x[j] + xo[shx[p]] - x[i], dy = y[j] + yo[shy[p]] - y[i], dz = z[j] - z[i];
      const double rs = 0.5 * (dia[i] + dia[j]);
      std::uint8_t evaluate = dx * dx + dy * dy + dz * dz < rs * rs ? 1 : 0;
      if constexpr (Sleep) evaluate &= awake_pair(sl[i], sl[j]);
      flag[p] = evaluate;
    }
  }
  std::size_t k = begin;
  for (std::size_t p = begin; p < end; ++p) {
    list[k] = static_cast<std::int32_t>(p);
    k += flag[p];
  }
  return k;
}

// With Sleep, after the first step of a list: the touching pairs of one strip found among its
// candidates (AwakePairs: the slots with an awake grain, block by block, their grains and shifts
// copied), the same pairs in the same order as compact_touching<true> finds among all slots.
std::size_t compact_awake(const PairArrays& a, const AwakePairs& awake, std::uint8_t* __restrict flag,
                          std::int32_t* __restrict list, int strip, std::size_t begin) {
  const double *__restrict x = a.x, *__restrict y = a.y, *__restrict z = a.z, *__restrict dia = a.dia;
  const double *__restrict xo = a.xo, *__restrict yo = a.yo;
  const std::int32_t *__restrict ci = awake.grain_i().data(), *__restrict cj = awake.grain_j().data();
  const std::int32_t* __restrict slot = awake.slot().data();
  const std::int8_t *__restrict shx = awake.shift_x().data(), *__restrict shy = awake.shift_y().data();
  std::size_t k = begin;
  for (std::size_t b = awake.strip_block()[strip]; b < awake.strip_block()[strip + 1]; ++b) {
    const std::size_t q0 = awake.block_slot()[b], q1 = q0 + awake.block_count()[b];
#pragma omp simd
    for (std::size_t q = q0; q < q1; ++q) {
      const std::int32_t i = ci[q], j = cj[q];
      const double dx = x[j] + xo[shx[q]] - x[i], dy = y[j] + yo[shy[q]] - y[i], dz = z[j] - z[i];
      const double rs = 0.5 * (dia[i] + dia[j]);
      flag[q] = dx * dx + dy * dy + dz * dz < rs * rs ? 1 : 0;
    }
    for (std::size_t q = q0; q < q1; ++q) {
      list[k] = slot[q];
      k += flag[q];
    }
  }
  return k;
}

// Contacts evaluated last step (prev, sorted) but not now (now, sorted) lose their springs when they
// ended; with Sleep a pair may instead have left because both grains sleep: it still touches and
// keeps its springs.
template <bool Sleep>
void reset_ended(const PairArrays& a, const std::int32_t* prev, std::size_t prev_begin, std::size_t prev_end,
                 const std::int32_t* now, std::size_t now_begin, std::size_t now_end) {
  std::size_t k = now_begin;
  for (std::size_t q = prev_begin; q < prev_end; ++q) {
    const std::int32_t p = prev[q];
    while (k < now_end && now[k] < p) ++k;
    if (k < now_end && now[k] == p) continue;
    if constexpr (Sleep) {
      const std::int32_t i = a.pi[p], j = a.pj[p];
      const double dx = a.x[j] + a.xo[a.shx[p]] - a.x[i], dy = a.y[j] + a.yo[a.shy[p]] - a.y[i], dz = a.z[j] - a.z[i];
      const double rs = 0.5 * (a.dia[i] + a.dia[j]);
      if (dx * dx + dy * dy + dz * dz < rs * rs) continue;  // asleep together, still touching
    }
    a.htx[p] = a.hty[p] = a.htz[p] = 0.0;
    a.hrx[p] = a.hry[p] = a.hrz[p] = 0.0;
  }
}

// Without Spin (rotation off: every w is 0) the contact point moves with the grains' centres, the
// rolling springs stay at rest, and no torque is stored.
template <class Law, bool Spin>
double pair_kernel(const Law lw, const PairArrays& a, double dt, double max_overlap_fraction,
                   const std::int32_t* __restrict list, std::size_t begin, std::size_t end, double& peak_overlap) {
  const std::int32_t *__restrict pi = a.pi, *__restrict pj = a.pj;
  const std::int8_t *__restrict shx = a.shx, *__restrict shy = a.shy;
  const double *__restrict xo = a.xo, *__restrict yo = a.yo;
  double *__restrict htx = a.htx, *__restrict hty = a.hty, *__restrict htz = a.htz;
  double *__restrict hrx = a.hrx, *__restrict hry = a.hry, *__restrict hrz = a.hrz;
  const double *__restrict x = a.x, *__restrict y = a.y, *__restrict z = a.z;
  const double *__restrict vx = a.vx, *__restrict vy = a.vy, *__restrict vz = a.vz;
  const double *__restrict wx = a.wx, *__restrict wy = a.wy, *__restrict wz = a.wz;
  const double *__restrict dia = a.dia, *__restrict im = a.im;
  double *__restrict fx = a.fx, *__restrict fy = a.fy, *__restrict fz = a.fz;
  double *__restrict tx = a.tx, *__restrict ty = a.ty, *__restrict tz = a.tz;
  double *__restrict rx = a.rx, *__restrict ry = a.ry, *__restrict rz = a.rz;
  double *__restrict nhx = a.nhx, *__restrict nhy = a.nhy, *__restrict nhz = a.nhz;
  double *__restrict nrx = a.nrx, *__restrict nry = a.nry, *__restrict nrz = a.nrz;
  std::int32_t *__restrict ci = a.ci, *__restrict cj = a.cj;
  double worst = -1.0, peak = 0.0;
#pragma omp simd reduction(max : worst, peak)
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t p = static_cast<std::size_t>(list[k]);
    const std::int32_t i = pi[p], j = pj[p];
    const double dx = x[j] + xo[shx[p]] - x[i], dy = y[j] + yo[shy[p]] - y[i], dz = z[j] - z[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double ri = 0.5 * dia[i], rj = 0.5 * dia[j], rs = ri + rj;
    const double dist = std::sqrt(d2);  // every pair here touches (compact_touching)
    const double inv = 1.0 / (dist > 1e-300 ? dist : 1e-300);
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double delta = rs - dist;
    // contact-point velocity of i relative to j: v_i - v_j + (r_i w_i + r_j w_j) x n
    double vcx = vx[i] - vx[j], vcy = vy[i] - vy[j], vcz = vz[i] - vz[j];
    double dwx = 0.0, dwy = 0.0, dwz = 0.0;
    if constexpr (Spin) {
      const double sx = ri * wx[i] + rj * wx[j], sy = ri * wy[i] + rj * wy[j], sz = ri * wz[i] + rj * wz[j];
      vcx += sy * nz - sz * ny;
      vcy += sz * nx - sx * nz;
      vcz += sx * ny - sy * nx;
      dwx = wx[i] - wx[j], dwy = wy[i] - wy[j], dwz = wz[i] - wz[j];
    }
    const double r_eff = ri * rj / rs;
    const double m_eff = 1.0 / (im[i] + im[j]);
    double xtx = htx[p], xty = hty[p], xtz = htz[p];
    double xrx = 0.0, xry = 0.0, xrz = 0.0, rtx = 0.0, rty = 0.0, rtz = 0.0;
    if constexpr (Law::has_rolling) xrx = hrx[p], xry = hry[p], xrz = hrz[p];
    double ffx, ffy, ffz, nfx, nfy, nfz;
    lw.evaluate(1.0, delta, nx, ny, nz, vcx, vcy, vcz, dwx, dwy, dwz, r_eff, m_eff, dt, xtx, xty, xtz, xrx, xry, xrz,
                ffx, ffy, ffz, nfx, nfy, nfz, rtx, rty, rtz);
    // Results go to the compacted slot k (contiguous stores vectorise; scattered ones would not);
    // the new history is copied back to its pair afterwards. The pair's grains go there too: the
    // scatter then reads them in sequence instead of through list[k] and the pair arrays.
    ci[k] = i;
    cj[k] = j;
    nhx[k] = xtx;
    nhy[k] = xty;
    nhz[k] = xtz;
    fx[k] = ffx;
    fy[k] = ffy;
    fz[k] = ffz;
    if constexpr (Spin) {
      tx[k] = nfx;
      ty[k] = nfy;
      tz[k] = nfz;
    }
    if constexpr (Law::has_rolling) {
      nrx[k] = xrx;
      nry[k] = xry;
      nrz[k] = xrz;
      rx[k] = rtx;
      ry[k] = rty;
      rz[k] = rtz;
    }
    // Overlap beyond the allowed fraction of the smaller diameter (> 0: unstable); no division.
    const double excess = delta - max_overlap_fraction * 2.0 * (ri < rj ? ri : rj);
    worst = excess > worst ? excess : worst;
    peak = delta > peak ? delta : peak;
  }
  peak_overlap = peak;
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t p = static_cast<std::size_t>(list[k]);
    htx[p] = nhx[k];
    hty[p] = nhy[k];
    htz[p] = nhz[k];
    if constexpr (Law::has_rolling) {
      hrx[p] = nrx[k];
      hry[p] = nry[k];
      hrz[p] = nrz[k];
    }
  }
  return worst;
}

// The grains' loads: the per-pair results of pair_kernel summed into both grains of each pair of
// one strip. Pairs of one owner are contiguous: its loads are summed in registers and written
// once. A free function with restrict pointers taken by value: as a lambda capturing them by
// reference, every pair reloaded each pointer through the closure (perf: the pass was 22 % of a
// step). With Sleep, a sleeping grain touched by one that moves faster than the sleep speed wakes
// (state 2: from the next step on); strip-local like the loads, and idempotent: the same for any
// thread count.
struct ScatterArrays {
  double *__restrict fx, *__restrict fy, *__restrict fz, *__restrict tx, *__restrict ty, *__restrict tz;
  double* __restrict sleep;  // Grains::sleep_state (with Sleep)
  double wake2;              // the squared sleep speed (with Sleep)
};

template <class Law, bool Sleep, bool Spin>
void scatter_strip(const PairArrays& a, const ScatterArrays& o, std::size_t begin, std::size_t end) {
  const std::int32_t *__restrict ci = a.ci, *__restrict cj = a.cj;
  const double *__restrict dia = a.dia, *__restrict im = a.im;
  const double *__restrict vx = a.vx, *__restrict vy = a.vy, *__restrict vz = a.vz;
  const double *__restrict fx = a.fx, *__restrict fy = a.fy, *__restrict fz = a.fz;
  const double *__restrict tx = a.tx, *__restrict ty = a.ty, *__restrict tz = a.tz;
  const double *__restrict rx = a.rx, *__restrict ry = a.ry, *__restrict rz = a.rz;
  double *__restrict gfx = o.fx, *__restrict gfy = o.fy, *__restrict gfz = o.fz;
  double *__restrict gtx = o.tx, *__restrict gty = o.ty, *__restrict gtz = o.tz;
  double* __restrict sl = o.sleep;
  const double wake2 = o.wake2;
  auto wake = [sl, im, vx, vy, vz, wake2](std::int32_t sleeper, std::int32_t other) {
    if (sl[sleeper] == 1.0 && im[sleeper] > 0.0 &&
        vx[other] * vx[other] + vy[other] * vy[other] + vz[other] * vz[other] > wake2)
      sl[sleeper] = 2.0;
  };
  std::size_t k = begin;
  while (k < end) {
    const std::int32_t i = ci[k];
    double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0, srx = 0, sry = 0, srz = 0;
    for (; k < end && ci[k] == i; ++k) {
      const std::int32_t j = cj[k];
      const double rj = 0.5 * dia[j];
      if constexpr (Sleep) {
        wake(j, i);
        wake(i, j);
      }
      sfx += fx[k];
      sfy += fy[k];
      sfz += fz[k];
      gfx[j] -= fx[k];
      gfy[j] -= fy[k];
      gfz[j] -= fz[k];
      if constexpr (!Spin) continue;  // rotation off: no torques
      stx += tx[k];
      sty += ty[k];
      stz += tz[k];
      if constexpr (Law::has_rolling) {
        srx += rx[k];
        sry += ry[k];
        srz += rz[k];
        gtx[j] += rj * tx[k] - rx[k];
        gty[j] += rj * ty[k] - ry[k];
        gtz[j] += rj * tz[k] - rz[k];
      } else {
        gtx[j] += rj * tx[k];
        gty[j] += rj * ty[k];
        gtz[j] += rj * tz[k];
      }
    }
    gfx[i] += sfx;
    gfy[i] += sfy;
    gfz[i] += sfz;
    if constexpr (Spin) {
      const double ri = 0.5 * dia[i];
      gtx[i] += ri * stx + srx;
      gty[i] += ri * sty + sry;
      gtz[i] += ri * stz + srz;
    }
  }
}

}  // namespace

template <class Law>
void Simulation::pair_forces(const Law& law, double dt_history) {
  if (options_.rotation) {
    if (options_.sleep.enabled) pair_forces_impl<Law, true, true>(law, dt_history);
    else pair_forces_impl<Law, false, true>(law, dt_history);
  } else {
    if (options_.sleep.enabled) pair_forces_impl<Law, true, false>(law, dt_history);
    else pair_forces_impl<Law, false, false>(law, dt_history);
  }
}

template <class Law, bool Sleep, bool Spin>
void Simulation::pair_forces_impl(const Law& law, double dt_history) {
  Grains& g = grains_;
  NeighbourList& L = list_;
  const std::size_t np = L.size();
  for (auto* b : {&pf_x_, &pf_y_, &pf_z_, &pt_x_, &pt_y_, &pt_z_, &pr_x_, &pr_y_, &pr_z_, &nh_x_, &nh_y_, &nh_z_,
                  &nr_x_, &nr_y_, &nr_z_})
    if (b->size() < np) b->resize(np);
  for (auto* b : {&pc_i_, &pc_j_})
    if (b->size() < np) b->resize(np);
  const double dt = dt_history;
  const std::int32_t *pi = L.pair_i.data(), *pj = L.pair_j.data();
  const std::int8_t *shx = L.shift_x.data(), *shy = L.shift_y.data();
  const double *xo = L.offset_table_x(), *yo = L.offset_table_y();
  double *htx = L.hist_tx.data(), *hty = L.hist_ty.data(), *htz = L.hist_tz.data();
  double *hrx = L.hist_rx.data(), *hry = L.hist_ry.data(), *hrz = L.hist_rz.data();
  const double *x = g.x.data(), *y = g.y.data(), *z = g.z.data();
  const double *vx = g.vx.data(), *vy = g.vy.data(), *vz = g.vz.data();
  const double *wx = g.wx.data(), *wy = g.wy.data(), *wz = g.wz.data();
  const double *dia = g.diameter.data(), *im = g.inv_mass.data();
  double *fx = pf_x_.data(), *fy = pf_y_.data(), *fz = pf_z_.data();
  double *tx = pt_x_.data(), *ty = pt_y_.data(), *tz = pt_z_.data();
  double *rx = pr_x_.data(), *ry = pr_y_.data(), *rz = pr_z_.data();
  double worst = -1.0, peak = 0.0;
  const Law lw = law;  // a local copy: the compiler then knows no store in the loop changes it
  const PairArrays arrays{pi, pj, shx, shy, xo, yo, htx, hty, htz, hrx, hry, hrz, x, y, z, vx, vy, vz, wx, wy, wz,
                          dia, im, fx, fy, fz, tx, ty, tz, rx, ry, rz, nh_x_.data(), nh_y_.data(), nh_z_.data(),
                          nr_x_.data(), nr_y_.data(), nr_z_.data(), g.sleep_state.data(), pc_i_.data(),
                          pc_j_.data()};

  // Pass 0: which pairs touch (typically under half of the listed ones); only those get the full
  // contact law and the scatter. Pass 1: loads per touching pair (independent, vectorised).
  const int ns = L.strips();
  const std::size_t* sb = L.strip_begin.data();
  std::swap(touching_, touching_prev_);
  std::swap(touching_end_, touching_prev_end_);
  const bool reset_all = pairs_renumbered_ || touching_prev_end_.size() != static_cast<std::size_t>(ns);
  pairs_renumbered_ = false;
  if (touching_.size() < np) touching_.resize(np);
  touching_end_.resize(ns);
  std::int32_t* list = touching_.data();
  const std::int32_t* prev = touching_prev_.data();
  if (touching_flag_.size() < np) touching_flag_.resize(np);
  std::uint8_t* flags = touching_flag_.data();
  // With Sleep the touching test reads only the pairs with an awake grain, once the list's
  // first step has reset the histories of every pair that does not touch.
  bool from_awake = false;
  if constexpr (Sleep) {
    if (scan_awake_pairs_) {
      if (!awake_pairs_.current(L, g.size())) awake_pairs_.rebuild(L, g.sleep_state.data(), g.size());
      else awake_pairs_.update(L, g.sleep_state.data());
      from_awake = !reset_all;
    }
  }
#pragma omp parallel num_threads(options_.threads) reduction(max : worst, peak)
  {
#pragma omp for schedule(static)
    for (int s = 0; s < ns; ++s) {
      touching_end_[s] = from_awake ? compact_awake(arrays, awake_pairs_, flags, list, s, sb[s])
                                    : compact_touching<Sleep>(arrays, flags, list, sb[s], sb[s + 1], reset_all);
      if (!reset_all) reset_ended<Sleep>(arrays, prev, sb[s], touching_prev_end_[s], list, sb[s], touching_end_[s]);
    }
#pragma omp for schedule(static)
    for (int s = 0; s < ns; ++s) {
      double strip_peak = 0.0;
      worst = std::max(worst, pair_kernel<Law, Spin>(lw, arrays, dt, options_.max_overlap_fraction, list, sb[s],
                                          touching_end_[s], strip_peak));
      peak = std::max(peak, strip_peak);
    }
  }
  if (dt_history > 0.0) peak_overlap_ = std::max(peak_overlap_, peak);  // steps only, not re-evaluations

  // Pass 2: scatter, strip by strip (even strips in parallel, then odd strips): no two threads
  // touch a grain at once and the summation order is the same for any thread count.
  const ScatterArrays out{g.fx.data(), g.fy.data(), g.fz.data(), g.tx.data(), g.ty.data(), g.tz.data(),
                          g.sleep_state.data(), options_.sleep.speed * options_.sleep.speed};
  auto scatter = [&](int s) { scatter_strip<Law, Sleep, Spin>(arrays, out, sb[s], touching_end_[s]); };
  if (ns == 1) {
    scatter(0);
  } else {
    for (int phase = 0; phase < 2; ++phase) {
#pragma omp parallel for num_threads(options_.threads) schedule(static)
      for (int s = phase; s < ns; s += 2) scatter(s);
    }
  }

  if (worst > 0.0) {
    // Diagnosis (rare path): find the worst pair again.
    std::size_t wp = 0;
    double wr = -1;
    for (std::size_t p = 0; p < np; ++p) {
      const std::int32_t i = pi[p], j = pj[p];
      const double dx = x[j] + xo[shx[p]] - x[i], dy = y[j] + yo[shy[p]] - y[i], dz = z[j] - z[i];
      const double ri = 0.5 * dia[i], rj = 0.5 * dia[j];
      const double r = (ri + rj - std::sqrt(dx * dx + dy * dy + dz * dz)) / (2.0 * std::min(ri, rj));
      if (r > wr) wr = r, wp = p;
    }
    const std::int32_t i = pi[wp], j = pj[wp];
    const double ri = 0.5 * dia[i], rj = 0.5 * dia[j];
    const double delta = wr * 2.0 * std::min(ri, rj);
    const double m_eff = 1.0 / (im[i] + im[j]);
    const double k = law.normal.stiffness(delta, ri * rj / (ri + rj));
    const double dx = x[j] + xo[shx[wp]] - x[i], dy = y[j] + yo[shy[wp]] - y[i], dz = z[j] - z[i];
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double vn = ((vx[i] - vx[j]) * dx + (vy[i] - vy[j]) * dy + (vz[i] - vz[j]) * dz) / dist;
    std::ostringstream m;
    if (steps_ == 0 && dt_history == 0.0) {  // at construction: bad input, not an instability
      m << "grains: the initial configuration is invalid: grains " << i << " and " << j << " overlap by " << delta
        << " d (" << 100.0 * wr << "% of the smaller diameter, allowed up to " << 100.0 * options_.max_overlap_fraction
        << "%); place the grains apart (prepare_bed makes valid beds)";
      throw ParameterError(m.str());
    }
    m << "the run went unstable at step " << steps_ + 1 << " (t = " << time_ + dt_ << "): grains " << i << " and " << j
      << " overlap by " << delta << " d (" << 100.0 * wr << "% of the smaller diameter, limit "
      << 100.0 * options_.max_overlap_fraction << "%), approaching at " << vn
      << " sqrt(g d). With the contact stiffness at this overlap (" << k
      << " m g/d) a stable time step is <= " << 0.1 * 2.0 / std::sqrt(k / m_eff) << " sqrt(d/g) (current "
      << dt_ << "); if the step is already that small the contact is too soft for impacts this fast: raise the"
      << " stiffness.";
    throw InstabilityError(m.str());
  }
}

template <class Law>
void Simulation::wall_forces(const Law& law, double dt_history) {
  Grains& g = grains_;
  const double* dia = g.diameter.data();
  double worst = 0.0;
  std::int32_t worst_grain = -1;
  // Bottom plane z = 0: frictional wall with the scene's law (the floor under a rough bottom).
  for (const std::int32_t i : floor_candidates_) {
    const double r = 0.5 * dia[i];
    const double delta = r - g.z[i];
    const bool touching = delta > 0.0;
    if (!touching && wall_hist_tx_[i] == 0.0 && wall_hist_ty_[i] == 0.0 && wall_hist_tz_[i] == 0.0 &&
        wall_hist_rx_[i] == 0.0 && wall_hist_ry_[i] == 0.0 && wall_hist_rz_[i] == 0.0)
      continue;
    if (touching && delta / dia[i] > worst) worst = delta / dia[i], worst_grain = i;
    if (touching && dt_history > 0.0) peak_overlap_ = std::max(peak_overlap_, delta);
    const V3 nrm{0.0, 0.0, -1.0};
    const V3 w{g.wx[i], g.wy[i], g.wz[i]};
    const V3 vc = V3{g.vx[i], g.vy[i], g.vz[i]} + cross(r * w, nrm);
    V3 xt{wall_hist_tx_[i], wall_hist_ty_[i], wall_hist_tz_[i]};
    V3 xr{wall_hist_rx_[i], wall_hist_ry_[i], wall_hist_rz_[i]};
    contact::ContactOutput out;
    law.evaluate(touching, delta, nrm, vc, w, r, g.mass[i], dt_history, xt, xr, out);
    wall_hist_tx_[i] = xt.x, wall_hist_ty_[i] = xt.y, wall_hist_tz_[i] = xt.z;
    wall_hist_rx_[i] = xr.x, wall_hist_ry_[i] = xr.y, wall_hist_rz_[i] = xr.z;
    g.fx[i] += out.force_i.x;
    g.fy[i] += out.force_i.y;
    g.fz[i] += out.force_i.z;
    const V3 t = r * out.n_cross_ft + out.rolling_torque_i;
    g.tx[i] += t.x;
    g.ty[i] += t.y;
    g.tz[i] += t.z;
  }
  if (options_.domain.has_lid()) {
    // Frictionless lid z = H_z: normal spring and dashpot only.
    Law lid = law;
    lid.friction = 0.0;
    lid.tangential_damping_ratio = 0.0;
    if constexpr (Law::has_rolling) lid.rolling.mu = 0.0;
    const double H = options_.domain.height_z;
    for (const std::int32_t i : lid_candidates_) {
      const double r = 0.5 * dia[i];
      const double delta = r - (H - g.z[i]);
      if (delta <= 0.0) continue;
      if (delta / dia[i] > worst) worst = delta / dia[i], worst_grain = i;
      if (dt_history > 0.0) peak_overlap_ = std::max(peak_overlap_, delta);
      V3 xt{0, 0, 0}, xr{0, 0, 0};
      contact::ContactOutput out;
      lid.evaluate(true, delta, V3{0.0, 0.0, 1.0}, V3{0.0, 0.0, g.vz[i]}, V3{0, 0, 0}, r, g.mass[i], dt_history, xt,
                   xr, out);
      g.fz[i] += out.force_i.z;
    }
  }
  if (worst > options_.max_overlap_fraction) {
    std::ostringstream m;
    const double k = law.normal.stiffness(worst * dia[worst_grain], 0.5 * dia[worst_grain]);
    if (steps_ == 0 && dt_history == 0.0) {  // at construction: bad input, not an instability
      m << "grains: the initial configuration is invalid: grain " << worst_grain << " overlaps a wall by "
        << worst * dia[worst_grain] << " d (" << 100.0 * worst << "% of its diameter, allowed up to "
        << 100.0 * options_.max_overlap_fraction << "%)";
      throw ParameterError(m.str());
    }
    m << "the run went unstable at step " << steps_ + 1 << " (t = " << time_ + dt_ << "): grain " << worst_grain
      << " overlaps a wall by " << worst * dia[worst_grain] << " d (" << 100.0 * worst << "% of its diameter, limit "
      << 100.0 * options_.max_overlap_fraction << "%), moving at vz = " << g.vz[worst_grain]
      << " sqrt(g d). A stable time step for this contact is <= "
      << 0.1 * 2.0 / std::sqrt(k / g.mass[worst_grain]) << " sqrt(d/g) (current " << dt_ << ")";
    throw InstabilityError(m.str());
  }
}

double Simulation::potential_energy() const {
  const Grains& g = grains_;
  double e = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.fixed[i]) e -= g.mass[i] * (ax_ * g.x[i] + ay_ * g.y[i] + az_ * g.z[i]);
  std::visit(
      [&](const auto& law) {
        const NeighbourList& L = list_;
        for (std::size_t p = 0; p < L.size(); ++p) {
          const auto i = L.pair_i[p], j = L.pair_j[p];
          const double dx = g.x[j] + L.offset_x[p] - g.x[i], dy = g.y[j] + L.offset_y[p] - g.y[i],
                       dz = g.z[j] - g.z[i];
          const double ri = 0.5 * g.diameter[i], rj = 0.5 * g.diameter[j];
          const double delta = ri + rj - std::sqrt(dx * dx + dy * dy + dz * dz);
          e += law.normal_energy(delta, ri * rj / (ri + rj));
        }
        for (std::size_t i = 0; i < g.size(); ++i) {
          if (g.fixed[i]) continue;
          const double r = 0.5 * g.diameter[i];
          e += law.normal_energy(r - g.z[i], r);
          if (options_.domain.has_lid()) e += law.normal_energy(r - (options_.domain.height_z - g.z[i]), r);
        }
      },
      model_);
  return e;
}

OverlapStats Simulation::overlaps() const {
  const Grains& g = grains_;
  const NeighbourList& L = list_;
  OverlapStats o;
  double sum = 0.0;
  for (std::size_t p = 0; p < L.size(); ++p) {
    const auto i = L.pair_i[p], j = L.pair_j[p];
    const double dx = g.x[j] + L.offset_x[p] - g.x[i], dy = g.y[j] + L.offset_y[p] - g.y[i], dz = g.z[j] - g.z[i];
    const double ri = 0.5 * g.diameter[i], rj = 0.5 * g.diameter[j];
    const double delta = ri + rj - std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(delta > 0.0)) continue;
    const double f = delta / (2.0 * std::min(ri, rj));
    ++o.contacts;
    sum += f;
    if (f > o.max_fraction) o.max_fraction = f, o.worst_i = i, o.worst_j = j;
  }
  o.mean_fraction = o.contacts ? sum / static_cast<double>(o.contacts) : 0.0;
  return o;
}

}  // namespace sed
