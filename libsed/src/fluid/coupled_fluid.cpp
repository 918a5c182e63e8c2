#include "libsed/fluid/coupled_fluid.hpp"

#include <algorithm>
#include <chrono>
#include <type_traits>
#include <cmath>

#include "libsed/error.hpp"
#include "libsed/geometry.hpp"
#include "libsed/units.hpp"

namespace sed::fluid {

void FluidOptions::validate() const {
  check_range("fluid.density_ratio", density_ratio, 1.0, INFINITY, false, false, "rho_p / rho_f");
  check_positive("fluid.galileo_number", galileo_number);
  check_positive("fluid.shields", shields);
  drag.validate();
  closure.validate();
  check_range("fluid.dz", dz, 0.0, 5.0, false, true, "d");
  check_range("fluid.height", height, 2.0 * dz, 1e6, false, true, "d");
  check_range("fluid.update_interval", static_cast<double>(update_interval), 1.0, 1e9, true, true, "steps");
  check_range("fluid.averaging_time", averaging_time, 0.0, 1e6, true, true, "sqrt(d/g)");
  check_range("fluid.rtol", rtol, 1e-12, 1e-2, true, true);
  check_range("fluid.steady_tolerance", steady_tolerance, 1e-14, 1e-2, true, true, "u*");
  check_range("fluid.atol", atol, 1e-14, 1e-2, true, true, "u*");
  if (linear_solver != "band" && linear_solver != "gmres")
    throw unknown_name_error("fluid.linear_solver", linear_solver, {"band", "gmres"});
  if (top != "shear" && top != "free-surface") throw unknown_name_error("fluid.top", top, {"free-surface", "shear"});
  check_range("fluid.slope", slope, 0.0, 0.5, true, true, "sin of the bed angle");
  if (top == "free-surface" && !(slope > 0.0))
    throw ParameterError("fluid.slope = " + detail::format_value(slope) +
                         " is invalid with fluid.top = 'free-surface': an open channel is driven down a slope > 0");
  check_range("fluid.water_depth", water_depth, 0.0, 1e6, true, true, "d");
  if (column != "transient" && column != "steady")
    throw unknown_name_error("fluid.column", column, {"steady", "transient"});
}
std::vector<std::string> preset_names() { return {"paper-air", "paper-viscous", "paper-water"}; }

FluidOptions preset(const std::string& name, double shields) {
  FluidOptions f;
  if (name == "paper-water") f.density_ratio = 2.0, f.galileo_number = 10.0;
  else if (name == "paper-air") f.density_ratio = 2000.0, f.galileo_number = 10.0;
  else if (name == "paper-viscous") f.density_ratio = 2.0, f.galileo_number = 0.1;
  else throw unknown_name_error("preset", name, preset_names());
  f.shields = shields;
  f.validate();
  return f;
}

FluidOptions from_si(const UnitSystem& units, double shear_velocity) {
  units.validate();
  check_positive("shear_velocity", shear_velocity, "m/s");
  FluidOptions f;
  f.density_ratio = units.density_ratio();
  if (!(f.density_ratio > 1.0))
    throw ParameterError("units: grain_density must exceed fluid_density (s = " + detail::format_value(f.density_ratio) +
                         ", must be > 1)");
  f.galileo_number = units.galileo_number();
  f.shields = units.shields_number(shear_velocity);
  f.validate();
  return f;
}

double FluidOptions::rho_f() const { return 6.0 / (pi * density_ratio); }
double FluidOptions::nu() const { return std::sqrt(density_ratio - 1.0) / galileo_number; }
double FluidOptions::ustar() const { return std::sqrt(shields * (density_ratio - 1.0)); }

CoupledFluid::CoupledFluid(const FluidOptions& options, double area) : options_(options), area_(area) {
  options_.validate();
  check_positive("fluid area", area, "d^2");
  layers_ = static_cast<std::size_t>(std::ceil(options_.height / options_.dz));
  drag_.model = drag::make(options_.drag);
  drag_.rho_f = options_.rho_f();
  drag_.nu = options_.nu();
  z_edges_.resize(layers_ + 1);
  for (std::size_t k = 0; k <= layers_; ++k) z_edges_[k] = k * options_.dz;
  u_.assign(layers_ + 1, 0.0);
  tau_.assign(layers_ + 1, options_.rho_f() * options_.ustar() * options_.ustar());
  l_.assign(layers_ + 1, 0.0);
  phi_.assign(layers_, 0.0);
  K_.assign(layers_, 0.0);
  up_.assign(layers_, 0.0);
  dtau_dz_.assign(layers_, 0.0);
  sum_volume_.assign(layers_, 0.0);
  sum_k_.assign(layers_, 0.0);
  sum_kv_.assign(layers_, 0.0);
  {
    TransientColumnOptions t;
    t.closure = options_.closure;
    t.rho = options_.rho_f();
    t.nu = options_.nu();
    t.dz = options_.dz;
    t.cells = layers_;
    t.rho_ustar2 = t.rho * options_.ustar() * options_.ustar();
    t.body_force = t.rho * options_.slope;  // rho_f g sin(slope), g = 1
    if (options_.top == "free-surface") {
      t.top_stress = 0.0;
      t.free_surface_damping = true;
    }
    t.rtol = options_.rtol;
    t.atol = options_.atol * options_.ustar();
    t.linear_solver = options_.linear_solver;
    column_ = std::make_unique<TransientColumn>(t);
  }
}

void CoupledFluid::add(Grains& g, double time) {
  time_ = time;
  const std::size_t n = g.size();
  const double dz = options_.dz, top = z_edges_.back();
  for (auto* v : {&g.drag_k, &g.drag_ux, &g.drag_uy, &g.drag_uz})
    if (v->size() != n) v->assign(n, 0.0);
  const double hindrance = options_.drag.hindrance_exponent;
  drag::VelocityProfile profile;
  profile.z0 = 0.0;
  profile.dz = dz;
  profile.u = u_;
  std::size_t outside = n;  // the first grain outside the fluid grid, if any
  // One thread, or a drag law written in Python (it takes the GIL and may throw): a single serial
  // pass. Otherwise a parallel pass (per grain: drag conductance, fluid velocity, Archimedes shear
  // and its layer shares, no grain writing another's data), then the sums in grain order: the
  // same additions either way.
  const bool direct = threads() == 1 || std::holds_alternative<drag::UserDefined>(drag_.model);
  if (!direct) {  // buffers for the layer shares: a grain of diameter D spans <= floor(D/dz) + 2 layers
    double largest = 0.0;
    for (std::size_t i = 0; i < n; ++i) largest = std::max(largest, g.diameter[i]);
    span_ = static_cast<std::size_t>(std::floor(largest / dz)) + 2;
    first_layer_.resize(n);
    layer_count_.resize(n);
    shares_.resize(n * span_);
  }
  std::visit(
      [&](const auto& law) {
        auto grain = [&](std::size_t i, std::size_t& first_outside) {
          const double r = 0.5 * g.diameter[i], zc = g.z[i];
          if (zc + r > top || zc - r < 0.0) {
            first_outside = std::min(first_outside, i);
            if (!direct) layer_count_[i] = 0;
            return;
          }
          const double uf = profile.at(zc);
          const double wx = uf - g.vx[i], wy = -g.vy[i], wz = -g.vz[i];
          double k = drag::DragForce::conductance(law, drag_.rho_f, drag_.nu, g.diameter[i],
                                                  std::sqrt(wx * wx + wy * wy + wz * wz));
          if (hindrance > 0.0) {
            // phi at the grain: the last window's phi over the layers it spans, volume-weighted.
            double phi = 0.0, total = 0.0;
            for_each_layer_share(r, zc, 0.0, dz, layers_, [&](std::size_t q, double v) {
              phi += v * phi_[q];
              total += v;
            });
            phi = total > 0.0 ? std::min(phi / total, 0.9) : 0.0;  // porosity floored at 0.1, as in the fluid
            k *= std::pow(1.0 - phi, -hindrance);
          }
          g.drag_k[i] = k;
          g.drag_ux[i] = uf;
          double archimedes = 0.0;
          if (direct) {  // one thread: the coupling sums at once, in grain order
            const double volume = pi / 6.0 * g.diameter[i] * g.diameter[i] * g.diameter[i];
            for_each_layer_share(r, zc, 0.0, dz, layers_, [&](std::size_t q, double v) {
              sum_volume_[q] += v;
              sum_k_[q] += k * (v / volume);
              sum_kv_[q] += k * (v / volume) * g.vx[i];
              archimedes += v * dtau_dz_[q];  // V_p dtau_f/dz, by the same volume weights
            });
          } else {
            std::size_t count = 0;
            double* share = &shares_[i * span_];
            for_each_layer_share(r, zc, 0.0, dz, layers_, [&](std::size_t q, double v) {
              if (count == 0) first_layer_[i] = static_cast<std::uint32_t>(q);
              share[count++] = v;
              archimedes += v * dtau_dz_[q];
            });
            layer_count_[i] = static_cast<std::uint8_t>(count);
          }
          if (options_.archimedes_shear && !g.fixed[i]) g.fx[i] += archimedes;
        };
        using Law = std::decay_t<decltype(law)>;
        if (direct) {
          for (std::size_t i = 0; i < n; ++i) grain(i, outside);
        } else if constexpr (!std::is_same_v<Law, drag::UserDefined>) {
#pragma omp parallel for num_threads(threads()) schedule(static) reduction(min : outside)
          for (std::size_t i = 0; i < n; ++i) grain(i, outside);
        }
      },
      drag_.model);
  if (outside < n)
    throw ParameterError("fluid: grain " + std::to_string(outside) + " at z = " + detail::format_value(g.z[outside]) +
                         " is outside the fluid grid [0, " + detail::format_value(top) + "] d: raise fluid.height");
  // The coupling sums of the parallel pass, in grain order (the same additions as the serial pass).
  for (std::size_t i = 0; i < n && !direct; ++i) {
    const double volume = pi / 6.0 * g.diameter[i] * g.diameter[i] * g.diameter[i];
    const double k = g.drag_k[i], kv = g.vx[i];
    const double* share = &shares_[i * span_];
    for (std::size_t c = 0, q = first_layer_[i]; c < layer_count_[i]; ++c, ++q) {
      const double v = share[c];
      sum_volume_[q] += v;
      sum_k_[q] += k * (v / volume);
      sum_kv_[q] += k * (v / volume) * kv;
    }
  }
  ++samples_;
  ++calls_;
  if (updates_ == 0 || samples_ >= options_.update_interval) update();
}

void CoupledFluid::update() {
  if (samples_ == 0) return;
  const double dz = options_.dz;
  // Weight of the history in the moving average (0: this window alone).
  const double keep = (options_.averaging_time > 0.0 && updates_ > 0)
                          ? std::exp(-(time_ - last_update_time_) / options_.averaging_time)
                          : 0.0;
  for (std::size_t q = 0; q < layers_; ++q) {
    const double phi = sum_volume_[q] / (samples_ * area_ * dz);
    // Overlapping fixed bottom grains can exceed phi = 1 locally; porosity is floored at 0.1.
    const double porosity = std::max(1.0 - phi, 0.1);
    const double K = sum_k_[q] / (samples_ * area_ * dz * porosity);
    const double Kup = sum_k_[q] > 0.0 ? K * (sum_kv_[q] / sum_k_[q]) : 0.0;
    if (keep > 0.0) {
      const double K_avg = keep * K_[q] + (1.0 - keep) * K;
      const double Kup_avg = keep * K_[q] * up_[q] + (1.0 - keep) * Kup;
      phi_[q] = keep * phi_[q] + (1.0 - keep) * phi;
      K_[q] = K_avg;
      up_[q] = K_avg > 0.0 ? Kup_avg / K_avg : 0.0;
    } else {
      phi_[q] = phi;
      K_[q] = K;
      up_[q] = K > 0.0 ? Kup / K : 0.0;
    }
  }
  column_->set_grains(phi_, K_, up_);
  if (options_.top == "free-surface") {
    // the bed level for the mixing length's damping: the top of the highest layer with phi >= 0.3
    std::size_t q = layers_;
    while (q > 0 && phi_[q - 1] < 0.3) --q;
    column_->set_surface_bed(std::min(q * dz, (layers_ - 1) * dz));
  }
  const auto solve_start = std::chrono::steady_clock::now();
  if (updates_ == 0 || options_.column == "steady") {
    // The steady column of these grains on the grid, warm-started from the last solution. A
    // transient column starts from it too, rather than from a fluid at rest, whose spin-up over
    // a tall column takes hundreds of sqrt(d/g).
    column_->solve_steady(options_.steady_tolerance);
  } else if (time_ > last_update_time_) {
    column_->advance(time_ - last_update_time_);
  }
  last_update_time_ = time_;
  u_ = column_->face_velocity();
  solve_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
  tau_ = column_->face_stress();
  l_ = column_->face_mixing_length();
  for (std::size_t q = 0; q < layers_; ++q) dtau_dz_[q] = (tau_[q + 1] - tau_[q]) / dz;
  std::fill(sum_volume_.begin(), sum_volume_.end(), 0.0);
  std::fill(sum_k_.begin(), sum_k_.end(), 0.0);
  std::fill(sum_kv_.begin(), sum_kv_.end(), 0.0);
  samples_ = 0;
  ++updates_;
}

}  // namespace sed::fluid

namespace sed::fluid {

FluidState CoupledFluid::state() const {
  FluidState s;
  s.u = u_;
  s.tau = tau_;
  s.mixing_length = l_;
  s.phi = phi_;
  s.conductance = K_;
  s.grain_velocity = up_;
  s.dtau_dz = dtau_dz_;
  s.sum_volume = sum_volume_;
  s.sum_conductance = sum_k_;
  s.sum_conductance_velocity = sum_kv_;
  s.column_u = column_->u();
  s.column_time = column_->time();
  s.column_step = column_->next_initial_step();
  s.last_update_time = last_update_time_;
  s.time = time_;
  s.samples = samples_;
  s.calls = calls_;
  s.updates = updates_;
  return s;
}

void CoupledFluid::restore(const FluidState& s) {
  const std::size_t n = layers_;
  auto check = [](const std::vector<double>& v, std::size_t size, const char* name) {
    if (v.size() != size)
      throw ParameterError(std::string("fluid checkpoint: ") + name + " has " + std::to_string(v.size()) +
                           " values, the fluid grid needs " + std::to_string(size) + " (same fluid.height and dz?)");
  };
  check(s.u, n + 1, "u");
  check(s.tau, n + 1, "tau");
  check(s.mixing_length, n + 1, "mixing_length");
  for (const auto* v : {&s.phi, &s.conductance, &s.grain_velocity, &s.dtau_dz, &s.sum_volume, &s.sum_conductance,
                        &s.sum_conductance_velocity, &s.column_u})
    check(*v, n, "a layer array");
  u_ = s.u;
  tau_ = s.tau;
  l_ = s.mixing_length;
  phi_ = s.phi;
  K_ = s.conductance;
  up_ = s.grain_velocity;
  dtau_dz_ = s.dtau_dz;
  sum_volume_ = s.sum_volume;
  sum_k_ = s.sum_conductance;
  sum_kv_ = s.sum_conductance_velocity;
  column_->restore(s.column_u, s.column_time, s.column_step);
  last_update_time_ = s.last_update_time;
  time_ = s.time;
  samples_ = s.samples;
  calls_ = s.calls;
  updates_ = s.updates;
}

}  // namespace sed::fluid
