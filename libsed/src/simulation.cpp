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

void SimulationOptions::validate(double min_diameter, double max_diameter) const {
  domain.validate(max_diameter);
  contact.validate();
  if (!std::isnan(time_step)) check_positive("time_step", time_step, "sqrt(d/g)");
  check_range("time_step_fraction", time_step_fraction, 0.0, 0.5, false, true, "of the contact time t_c");
  check_range("skin", skin, 0.0, 2.0, false, true, "d");
  check_finite("gravity_x", gravity_x, "g");
  check_finite("gravity_y", gravity_y, "g");
  check_finite("gravity_z", gravity_z, "g");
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
  ax_ = options_.gravity_x * buoyancy;
  ay_ = options_.gravity_y * buoyancy;
  az_ = options_.gravity_z * buoyancy;
  for (auto* h : {&wall_hist_tx_, &wall_hist_ty_, &wall_hist_tz_, &wall_hist_rx_, &wall_hist_ry_, &wall_hist_rz_})
    h->assign(n, 0.0);
  list_.build(grains_, options_.domain);
  std::visit([&](const auto& law) { compute_loads(law); }, model_);
}

void Simulation::add_force_term(std::shared_ptr<ForceTerm> term) {
  if (!term) throw ParameterError("force term: null");
  terms_.push_back(std::move(term));
  std::visit([&](const auto& law) { compute_loads(law); }, model_);
}

void Simulation::step(std::size_t n) {
  std::visit([&](const auto& law) { advance(law, n); }, model_);
}

void Simulation::run_until(double t) {
  check_finite("until", t, "sqrt(d/g)");
  if (t <= time_) return;
  const auto n = static_cast<std::size_t>(std::ceil((t - time_) / dt_ - 1e-9));
  step(n);
}

void Simulation::half_kick() {
  Grains& g = grains_;
  const std::size_t n = g.size();
  const double h = 0.5 * dt_, ax = ax_, ay = ay_, az = az_;
  double *vx = g.vx.data(), *vy = g.vy.data(), *vz = g.vz.data();
  double *wx = g.wx.data(), *wy = g.wy.data(), *wz = g.wz.data();
  const double *fx = g.fx.data(), *fy = g.fy.data(), *fz = g.fz.data();
  const double *tx = g.tx.data(), *ty = g.ty.data(), *tz = g.tz.data();
  const double *im = g.inv_mass.data(), *ii = g.inv_inertia.data();
#pragma omp parallel for simd num_threads(options_.threads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double mobile = im[i] > 0.0 ? 1.0 : 0.0;
    vx[i] += h * (fx[i] * im[i] + mobile * ax);
    vy[i] += h * (fy[i] * im[i] + mobile * ay);
    vz[i] += h * (fz[i] * im[i] + mobile * az);
    wx[i] += h * tx[i] * ii[i];
    wy[i] += h * ty[i] * ii[i];
    wz[i] += h * tz[i] * ii[i];
  }
}

void Simulation::drift() {
  Grains& g = grains_;
  const std::size_t n = g.size();
  const double dt = dt_;
  double *x = g.x.data(), *y = g.y.data(), *z = g.z.data();
  const double *vx = g.vx.data(), *vy = g.vy.data(), *vz = g.vz.data();
#pragma omp parallel for simd num_threads(options_.threads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    z[i] += dt * vz[i];
  }
}

template <class Law>
void Simulation::advance(const Law& law, std::size_t nsteps) {
  for (std::size_t s = 0; s < nsteps; ++s) {
    const auto t0 = Clock::now();
    half_kick();
    drift();
    const auto t1 = Clock::now();
    const double moved2 = list_.max_displacement_squared(grains_);
    if (!(moved2 < INFINITY) && list_.reference_x().size() == grains_.size()) {
      for (std::size_t i = 0; i < grains_.size(); ++i)
        if (!std::isfinite(grains_.x[i] + grains_.y[i] + grains_.z[i] + grains_.vx[i] + grains_.vy[i] + grains_.vz[i])) {
          std::ostringstream m;
          m << "the run went unstable at step " << steps_ + 1 << " (t = " << time_ + dt_ << "): grain " << i
            << " has a non-finite position or velocity; the time step " << dt_
            << " sqrt(d/g) is above the stable range for this state (default t_c/20 = " << contact_time_ / 20.0
            << ")";
          throw InstabilityError(m.str());
        }
    }
    if (moved2 > 0.25 * list_.skin() * list_.skin()) list_.build(grains_, options_.domain);
    const auto t2 = Clock::now();
    compute_loads(law);
    const auto t3 = Clock::now();
    half_kick();
    const auto t4 = Clock::now();
    time_ += dt_;
    ++steps_;
    times_.integration += seconds(t0, t1) + seconds(t3, t4);
    times_.neighbours += seconds(t1, t2);
  }
}

template <class Law>
void Simulation::compute_loads(const Law& law) {
  const auto t0 = Clock::now();
  grains_.clear_loads();
  pair_forces(law);
  wall_forces(law);
  const auto t1 = Clock::now();
  for (auto& term : terms_) term->add(grains_, time_ + dt_);
  const auto t2 = Clock::now();
  times_.contacts += seconds(t0, t1);
  times_.external += seconds(t1, t2);
}

template <class Law>
void Simulation::pair_forces(const Law& law) {
  Grains& g = grains_;
  NeighbourList& L = list_;
  const std::size_t np = L.size();
  for (auto* b : {&pf_x_, &pf_y_, &pf_z_, &pt_x_, &pt_y_, &pt_z_, &pr_x_, &pr_y_, &pr_z_})
    if (b->size() < np) b->resize(np);
  const double dt = dt_;
  const std::int32_t *pi = L.pair_i.data(), *pj = L.pair_j.data();
  const double *ox = L.offset_x.data(), *oy = L.offset_y.data();
  double *htx = L.hist_tx.data(), *hty = L.hist_ty.data(), *htz = L.hist_tz.data();
  double *hrx = L.hist_rx.data(), *hry = L.hist_ry.data(), *hrz = L.hist_rz.data();
  const double *x = g.x.data(), *y = g.y.data(), *z = g.z.data();
  const double *vx = g.vx.data(), *vy = g.vy.data(), *vz = g.vz.data();
  const double *wx = g.wx.data(), *wy = g.wy.data(), *wz = g.wz.data();
  const double *dia = g.diameter.data(), *im = g.inv_mass.data();
  double *fx = pf_x_.data(), *fy = pf_y_.data(), *fz = pf_z_.data();
  double *tx = pt_x_.data(), *ty = pt_y_.data(), *tz = pt_z_.data();
  double *rx = pr_x_.data(), *ry = pr_y_.data(), *rz = pr_z_.data();
  double worst = 0.0;

  // Pass 1: loads per pair (independent, vectorisable).
#pragma omp parallel for simd num_threads(options_.threads) schedule(static) reduction(max : worst)
  for (std::size_t p = 0; p < np; ++p) {
    const std::int32_t i = pi[p], j = pj[p];
    const double dx = x[j] + ox[p] - x[i], dy = y[j] + oy[p] - y[i], dz = z[j] - z[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double ri = 0.5 * dia[i], rj = 0.5 * dia[j], rs = ri + rj;
    const bool touching = d2 < rs * rs;
    const double dist = std::sqrt(d2);
    const double inv = 1.0 / std::max(dist, 1e-300);
    const V3 n{dx * inv, dy * inv, dz * inv};
    const double delta = rs - dist;
    const V3 wsum{ri * wx[i] + rj * wx[j], ri * wy[i] + rj * wy[j], ri * wz[i] + rj * wz[j]};
    const V3 vc = V3{vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j]} + cross(wsum, n);
    const V3 wrel{wx[i] - wx[j], wy[i] - wy[j], wz[i] - wz[j]};
    const double r_eff = ri * rj / rs;
    const double m_eff = 1.0 / (im[i] + im[j]);
    V3 xt{htx[p], hty[p], htz[p]};
    V3 xr{hrx[p], hry[p], hrz[p]};
    contact::ContactOutput out;
    law.evaluate(touching, delta, n, vc, wrel, r_eff, m_eff, dt, xt, xr, out);
    htx[p] = xt.x;
    hty[p] = xt.y;
    htz[p] = xt.z;
    fx[p] = out.force_i.x;
    fy[p] = out.force_i.y;
    fz[p] = out.force_i.z;
    tx[p] = out.n_cross_ft.x;
    ty[p] = out.n_cross_ft.y;
    tz[p] = out.n_cross_ft.z;
    if constexpr (Law::has_rolling) {
      hrx[p] = xr.x;
      hry[p] = xr.y;
      hrz[p] = xr.z;
      rx[p] = out.rolling_torque_i.x;
      ry[p] = out.rolling_torque_i.y;
      rz[p] = out.rolling_torque_i.z;
    }
    const double ratio = touching ? delta / (2.0 * std::min(ri, rj)) : 0.0;
    worst = std::max(worst, ratio);
  }

  // Pass 2: scatter, strip by strip (even strips in parallel, then odd strips): no two threads
  // touch a grain at once and the summation order is the same for any thread count.
  double *gfx = g.fx.data(), *gfy = g.fy.data(), *gfz = g.fz.data();
  double *gtx = g.tx.data(), *gty = g.ty.data(), *gtz = g.tz.data();
  const std::size_t* sb = L.strip_begin.data();
  auto scatter = [&](int s) {
    for (std::size_t p = sb[s]; p < sb[s + 1]; ++p) {
      const std::int32_t i = pi[p], j = pj[p];
      const double ri = 0.5 * dia[i], rj = 0.5 * dia[j];
      gfx[i] += fx[p];
      gfy[i] += fy[p];
      gfz[i] += fz[p];
      gfx[j] -= fx[p];
      gfy[j] -= fy[p];
      gfz[j] -= fz[p];
      if constexpr (Law::has_rolling) {
        gtx[i] += ri * tx[p] + rx[p];
        gty[i] += ri * ty[p] + ry[p];
        gtz[i] += ri * tz[p] + rz[p];
        gtx[j] += rj * tx[p] - rx[p];
        gty[j] += rj * ty[p] - ry[p];
        gtz[j] += rj * tz[p] - rz[p];
      } else {
        gtx[i] += ri * tx[p];
        gty[i] += ri * ty[p];
        gtz[i] += ri * tz[p];
        gtx[j] += rj * tx[p];
        gty[j] += rj * ty[p];
        gtz[j] += rj * tz[p];
      }
    }
  };
  const int ns = L.strips();
  if (ns == 1) {
    scatter(0);
  } else {
    for (int phase = 0; phase < 2; ++phase) {
#pragma omp parallel for num_threads(options_.threads) schedule(static)
      for (int s = phase; s < ns; s += 2) scatter(s);
    }
  }

  if (worst > options_.max_overlap_fraction) {
    // Diagnosis (rare path): find the worst pair again.
    std::size_t wp = 0;
    double wr = -1;
    for (std::size_t p = 0; p < np; ++p) {
      const std::int32_t i = pi[p], j = pj[p];
      const double dx = x[j] + ox[p] - x[i], dy = y[j] + oy[p] - y[i], dz = z[j] - z[i];
      const double ri = 0.5 * dia[i], rj = 0.5 * dia[j];
      const double r = (ri + rj - std::sqrt(dx * dx + dy * dy + dz * dz)) / (2.0 * std::min(ri, rj));
      if (r > wr) wr = r, wp = p;
    }
    const std::int32_t i = pi[wp], j = pj[wp];
    const double ri = 0.5 * dia[i], rj = 0.5 * dia[j];
    const double delta = wr * 2.0 * std::min(ri, rj);
    const double m_eff = 1.0 / (im[i] + im[j]);
    const double k = law.normal.stiffness(delta, ri * rj / (ri + rj));
    const double dx = x[j] + ox[wp] - x[i], dy = y[j] + oy[wp] - y[i], dz = z[j] - z[i];
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double vn = ((vx[i] - vx[j]) * dx + (vy[i] - vy[j]) * dy + (vz[i] - vz[j]) * dz) / dist;
    std::ostringstream m;
    m << "the run went unstable at step " << steps_ << " (t = " << time_ << "): grains " << i << " and " << j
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
void Simulation::wall_forces(const Law& law) {
  Grains& g = grains_;
  const std::size_t n = g.size();
  const double dt = dt_;
  const double* dia = g.diameter.data();
  // Bottom plane z = 0: frictional wall with the scene's law (the floor under a rough bottom).
  for (std::size_t i = 0; i < n; ++i) {
    if (g.fixed[i]) continue;
    const double r = 0.5 * dia[i];
    const double delta = r - g.z[i];
    const bool touching = delta > 0.0;
    if (!touching && wall_hist_tx_[i] == 0.0 && wall_hist_ty_[i] == 0.0 && wall_hist_tz_[i] == 0.0) continue;
    const V3 nrm{0.0, 0.0, -1.0};
    const V3 w{g.wx[i], g.wy[i], g.wz[i]};
    const V3 vc = V3{g.vx[i], g.vy[i], g.vz[i]} + cross(r * w, nrm);
    V3 xt{wall_hist_tx_[i], wall_hist_ty_[i], wall_hist_tz_[i]};
    V3 xr{wall_hist_rx_[i], wall_hist_ry_[i], wall_hist_rz_[i]};
    contact::ContactOutput out;
    law.evaluate(touching, delta, nrm, vc, w, r, g.mass[i], dt, xt, xr, out);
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
  if (!options_.domain.has_lid()) return;
  // Frictionless lid z = H_z: normal spring and dashpot only.
  Law lid = law;
  lid.friction = 0.0;
  lid.tangential_damping_ratio = 0.0;
  if constexpr (Law::has_rolling) lid.rolling.mu = 0.0;
  const double H = options_.domain.height_z;
  for (std::size_t i = 0; i < n; ++i) {
    if (g.fixed[i]) continue;
    const double r = 0.5 * dia[i];
    const double delta = r - (H - g.z[i]);
    if (delta <= 0.0) continue;
    const V3 nrm{0.0, 0.0, 1.0};
    V3 xt{0, 0, 0}, xr{0, 0, 0};
    contact::ContactOutput out;
    lid.evaluate(true, delta, nrm, V3{0.0, 0.0, g.vz[i]}, V3{0, 0, 0}, r, g.mass[i], dt, xt, xr, out);
    g.fz[i] += out.force_i.z;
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

}  // namespace sed
