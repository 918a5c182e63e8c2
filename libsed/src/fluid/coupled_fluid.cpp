#include "libsed/fluid/coupled_fluid.hpp"

#include <algorithm>
#include <chrono>
#include <type_traits>
#include <cmath>
#include <sstream>

#include "libsed/error.hpp"
#include "libsed/geometry.hpp"
#include "libsed/units.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sed::fluid {

namespace {
constexpr double max_fluid_cells = 1e7;  // FluidOptions::validate: height / dz beyond this is refused
}  // namespace

void FluidOptions::validate() const {
  check_range("fluid.density_ratio", density_ratio, 1.0, INFINITY, false, false, "rho_p / rho_f");
  check_range("fluid.galileo_number", galileo_number, 0.0, 1e5, false, true);
  check_positive("fluid.shields", shields);
  drag.validate();
  closure.validate();
  check_range("fluid.dz", dz, 0.0, 5.0, false, true, "d");
  check_range("fluid.height", height, 2.0 * dz, 1e6, false, true, "d");
  if (std::ceil(height / dz) > max_fluid_cells) {
    std::ostringstream m;
    m.precision(3);
    m << "fluid.height = " << detail::format_value(height) << " d over fluid.dz = " << detail::format_value(dz)
      << " d makes " << std::ceil(height / dz) << " fluid cells: at most " << max_fluid_cells
      << " are allowed; raise fluid.dz";
    throw ParameterError(m.str());
  }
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
  frozen_volume_.assign(layers_, 0.0);
  frozen_k_.assign(layers_, 0.0);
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

namespace {

// The grains are cut into this many fixed blocks (whatever the thread count); each block sums its
// grains' layer shares in grain order, and the blocks' sums are added in block order: the same
// additions for any thread count.
constexpr std::size_t kCouplingBlocks = 16;

// Pass 1 for grain i: the fluid velocity at its centre (linear between the faces) and its drag
// conductance.
template <class Law>
inline void fluid_at_grain(const Law& law, double rho_f, double nu, double inv_dz, double last_face,
                           const double* __restrict u_face, const double* __restrict z, const double* __restrict dia,
                           const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
                           double* __restrict dk, double* __restrict dux, std::size_t i) {
  const double s = std::min(z[i] * inv_dz, last_face);
  const double kf = std::min(std::floor(s), last_face - 1.0);
  const std::size_t k = static_cast<std::size_t>(kf);
  const double uf = u_face[k] + (s - kf) * (u_face[k + 1] - u_face[k]);
  const double wx = uf - vx[i], wy = -vy[i], wz = -vz[i];
  const double speed = std::sqrt(wx * wx + wy * wy + wz * wz);
  dk[i] = drag::DragForce::conductance(law, rho_f, nu, dia[i], speed);
  dux[i] = uf;
}

// Pass 1 over grains [begin, end), vectorised (Simd) or in order (a drag law written in Python,
// which may throw: no exception may leave a simd loop). A function of restrict pointers, not a
// lambda: through a lambda's captures GCC lost the no-aliasing and left the single-thread loop
// scalar (perf, 2026-12-16).
template <bool Simd, class Law>
void fluid_at_grains(const Law law, double rho_f, double nu, double inv_dz, double last_face,
                     const double* __restrict u_face, const double* __restrict z, const double* __restrict dia,
                     const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
                     double* __restrict dk, double* __restrict dux, std::size_t begin, std::size_t end) {
  if constexpr (Simd) {
#pragma omp simd
    for (std::size_t i = begin; i < end; ++i)
      fluid_at_grain(law, rho_f, nu, inv_dz, last_face, u_face, z, dia, vx, vy, vz, dk, dux, i);
  } else {
    for (std::size_t i = begin; i < end; ++i)
      fluid_at_grain(law, rho_f, nu, inv_dz, last_face, u_face, z, dia, vx, vy, vz, dk, dux, i);
  }
}

}  // namespace

void CoupledFluid::add(Grains& g, double time) {
  time_ = time;
  const std::size_t n = g.size();
  const double dz = options_.dz, top = z_edges_.back();
  for (auto* v : {&g.drag_k, &g.drag_ux, &g.drag_uy, &g.drag_uz})
    if (v->size() != n) v->assign(n, 0.0);
  const double hindrance = options_.drag.hindrance_exponent;
  const double rho_f = drag_.rho_f, nu = drag_.nu, inv_dz = 1.0 / dz;
  const double last_face = static_cast<double>(layers_);  // u_ has layers_ + 1 values, at z = k dz
  const double* __restrict u_face = u_.data();
  const double *__restrict z = g.z.data(), *__restrict dia = g.diameter.data();
  const double *__restrict vx = g.vx.data(), *__restrict vy = g.vy.data(), *__restrict vz = g.vz.data();
  double *__restrict dk = g.drag_k.data(), *__restrict dux = g.drag_ux.data();
  // A drag law written in Python takes the GIL and may throw: it runs on this thread only.
  const bool python_law = std::holds_alternative<drag::UserDefined>(drag_.model);
  const bool serial = threads() == 1 || python_law;

  // Pass 1, per grain (vectorised): the fluid velocity at the centre (linear between the faces)
  // and the drag conductance k (f = k (u_f - v)).
  // One pass over the sizes: the first grain outside the fluid grid, if any, and the largest
  // diameter (the most layers a grain spans, for pass 2's scratch).
  std::size_t outside = n;
  double largest = 0.0;
#pragma omp simd reduction(min : outside) reduction(max : largest)
  for (std::size_t i = 0; i < n; ++i) {
    const double r = 0.5 * dia[i];
    largest = std::max(largest, dia[i]);
    outside = (z[i] + r > top || z[i] - r < 0.0) ? std::min(outside, i) : outside;
  }
  if (outside < n)
    throw ParameterError("fluid: grain " + std::to_string(outside) + " at z = " + detail::format_value(g.z[outside]) +
                         " is outside the fluid grid [0, " + detail::format_value(top) + "] d: raise fluid.height");
  std::visit(
      [&](const auto& model) {
        const auto law = model;  // a local copy: no store in the loop can change its constants
        if (python_law) {
          fluid_at_grains<false>(law, rho_f, nu, inv_dz, last_face, u_face, z, dia, vx, vy, vz, dk, dux, 0, n);
          return;
        }
        auto block = [&](std::size_t begin, std::size_t end) {
          fluid_at_grains<true>(law, rho_f, nu, inv_dz, last_face, u_face, z, dia, vx, vy, vz, dk, dux, begin, end);
        };
        if (serial) {
          block(0, n);
          return;
        }
#pragma omp parallel num_threads(threads())
        {
          int t = 0, nt = 1;
#ifdef _OPENMP
          t = omp_get_thread_num();
          nt = omp_get_num_threads();
#endif
          block(n * t / nt, n * (t + 1) / nt);
        }
      },
      drag_.model);

  // Pass 2, per grain: its volume in each layer it spans (exact sphere slabs, from the cap volume
  // below each face: one cubic per face), the hindrance of its conductance, the Archimedes shear
  // V_p dtau_f/dz by the same volume weights, and its block's coupling sums. A sleeping grain's
  // shares go into the frozen sums once per window (the header's top comment); not with
  // hindrance, whose conductance (written here) also decides whether the drag wakes a grain.
  const std::size_t span = static_cast<std::size_t>(std::floor(largest * inv_dz)) + 2;  // layers per grain, at most
  const std::size_t blocks = std::min(kCouplingBlocks, n);
  constexpr std::size_t arrays = 5;  // per block and layer: volume, K, K u_p; the frozen sums' change: volume, K
  if (block_sums_.size() != blocks * arrays * layers_) {
    block_sums_.assign(blocks * arrays * layers_, 0.0);
    block_lo_.assign(blocks, 0);
    block_hi_.assign(blocks, layers_);  // all dirty
  }
  if (shares_.size() < blocks * span) shares_.resize(blocks * span);
  const double* __restrict dtau = dtau_dz_.data();
  const double* __restrict phi_layer = phi_.data();
  double* __restrict gfx = g.fx.data();
  const std::uint8_t* __restrict fixed = g.fixed.data();
  const bool archimedes_shear = options_.archimedes_shear;
  const bool freeze = hindrance == 0.0 && g.sleep_state.size() == n;
  if (freeze ? frozen_.size() != n : (!frozen_.empty() || frozen_hi_ > frozen_lo_)) frozen_rebuild_ = true;
  // a new window (the fluid at the sleeping grains changed), other grains, or sleeping switched
  const bool rebuild = frozen_rebuild_ || (freeze && samples_ == 0);
  if (rebuild) {
    if (freeze) frozen_.assign(n, 0);
    else frozen_.clear();
    std::fill(frozen_volume_.begin(), frozen_volume_.end(), 0.0);
    std::fill(frozen_k_.begin(), frozen_k_.end(), 0.0);
    frozen_lo_ = layers_, frozen_hi_ = 0;
    frozen_rebuild_ = false;
  }
  const double* __restrict sleep = freeze ? g.sleep_state.data() : nullptr;
  std::uint8_t* __restrict frozen = frozen_.data();
  // Without hindrance a grain's conductance is known before its layers are: its shares go into
  // the sums as they are computed (one loop); with it, phi over the layers comes first.
  // Freeze (never with hindrance) is a template argument: the plain loop stays as tight as without
  // sleeping (a run-time test per grain cost a fifth of the pass).
  auto grain_block = [&](std::size_t b, auto hindered_constant, auto freeze_constant) {
    constexpr bool hindered = decltype(hindered_constant)::value;
    constexpr bool frozen_sums = decltype(freeze_constant)::value;
    double* __restrict sv = &block_sums_[b * arrays * layers_];
    double* __restrict sk = sv + layers_;
    double* __restrict skv = sk + layers_;
    double* __restrict fv = skv + layers_;
    double* __restrict fk = fv + layers_;
    for (std::size_t q = block_lo_[b]; q < block_hi_[b]; ++q) sv[q] = sk[q] = skv[q] = fv[q] = fk[q] = 0.0;
    double* __restrict share = &shares_[b * span];
    std::size_t lo_all = layers_, hi_all = 0;
    for (std::size_t i = n * b / blocks, end = n * (b + 1) / blocks; i < end; ++i) {
      bool asleep = false, was_frozen = false;
      if constexpr (frozen_sums) {
        asleep = sleep[i] > 0.0;
        was_frozen = frozen[i] != 0;
        frozen[i] = asleep ? 1 : 0;
        if (asleep && was_frozen) continue;  // its shares are in the frozen sums
      }
      const double r = 0.5 * dia[i], zc = z[i];
      const std::size_t lo = static_cast<std::size_t>((zc - r) * inv_dz);
      const std::size_t hi = std::min(layers_ - 1, static_cast<std::size_t>((zc + r) * inv_dz));
      const std::size_t count = std::min(hi - lo + 1, span);
      // the cap volume below the top face of the grain's layer c (all of it at the last layer):
      // below zc + h, h in [-r, r]: pi (r^2 h - h^3 / 3 + 2 r^3 / 3)
      const double r2 = r * r, cap0 = 2.0 * r2 * r / 3.0;
      auto cap_below = [&](std::size_t c) {
        const double h = c + 1 == count ? r : std::max(std::min((lo + c + 1) * dz - zc, r), -r);
        return pi * (r2 * h - h * h * h * (1.0 / 3.0) + cap0);
      };
      const double volume = pi / 6.0 * dia[i] * dia[i] * dia[i];
      double k = dk[i];
      double kf = k / volume, kfv = kf * vx[i];
      if constexpr (frozen_sums) {
        if (asleep || was_frozen) {
          // Into the frozen sums (fell asleep, or a new window) or out of them (woke: not moved
          // yet, the same shares and conductance as when they went in).
          const double sign = asleep ? 1.0 : -1.0;
          double below = 0.0;
          for (std::size_t c = 0; c < count; ++c) {
            const std::size_t q = lo + c;
            const double cap = cap_below(c);
            const double v = std::max(cap - below, 0.0);
            below = cap;
            fv[q] += sign * v;
            fk[q] += sign * (kf * v);
          }
          lo_all = std::min(lo_all, lo);
          hi_all = std::max(hi_all, lo + count);
          if (asleep) continue;
        }
      }
      double below = 0.0, archimedes = 0.0, phi = 0.0;
      for (std::size_t c = 0; c < count; ++c) {
        const std::size_t q = lo + c;
        const double cap = cap_below(c);
        const double v = std::max(cap - below, 0.0);  // >= 0 also where rounding put a face at the sphere's end
        below = cap;
        archimedes += v * dtau[q];
        if constexpr (hindered) {
          share[c] = v;
          phi += v * phi_layer[q];
        } else {
          sv[q] += v;
          sk[q] += kf * v;
          skv[q] += kfv * v;
        }
      }
      if constexpr (hindered) {
        // phi at the grain: the last window's phi over the layers it spans, volume-weighted;
        // porosity floored at 0.1, as in the fluid
        k *= std::pow(1.0 - std::min(phi / volume, 0.9), -hindrance);
        dk[i] = k;
        kf = k / volume, kfv = kf * vx[i];
        for (std::size_t c = 0; c < count; ++c) {
          sv[lo + c] += share[c];
          sk[lo + c] += kf * share[c];
          skv[lo + c] += kfv * share[c];
        }
      }
      if (archimedes_shear && !fixed[i]) gfx[i] += archimedes;
      lo_all = std::min(lo_all, lo);
      hi_all = std::max(hi_all, lo + count);
    }
    block_lo_[b] = lo_all;
    block_hi_[b] = hi_all;  // layers [lo, hi) hold this step's sums; zeroed at the next call
  };
  auto one_block = [&](std::size_t b) {
    if (hindrance > 0.0) grain_block(b, std::true_type{}, std::false_type{});
    else if (freeze) grain_block(b, std::false_type{}, std::true_type{});
    else grain_block(b, std::false_type{}, std::false_type{});
  };
  if (serial) {
    for (std::size_t b = 0; b < blocks; ++b) one_block(b);
  } else {
#pragma omp parallel for num_threads(threads()) schedule(static)
    for (std::size_t b = 0; b < blocks; ++b) one_block(b);
  }
  if (freeze) {
    for (std::size_t b = 0; b < blocks; ++b) {  // the frozen sums' changes, in block order
      const double* fv = &block_sums_[(b * arrays + 3) * layers_];
      const double* fk = fv + layers_;
      for (std::size_t q = block_lo_[b]; q < block_hi_[b]; ++q) {
        frozen_volume_[q] += fv[q];
        frozen_k_[q] += fk[q];
      }
      if (block_hi_[b] > block_lo_[b]) {
        frozen_lo_ = std::min(frozen_lo_, block_lo_[b]);
        frozen_hi_ = std::max(frozen_hi_, block_hi_[b]);
      }
    }
  }
  for (std::size_t q = frozen_lo_; q < frozen_hi_; ++q) {  // the sleeping grains, at every step
    sum_volume_[q] += frozen_volume_[q];
    sum_k_[q] += frozen_k_[q];
  }
  for (std::size_t b = 0; b < blocks; ++b) {  // the blocks' sums, in block order
    const double* sv = &block_sums_[b * arrays * layers_];
    const double *sk = sv + layers_, *skv = sk + layers_;
    for (std::size_t q = block_lo_[b]; q < block_hi_[b]; ++q) {
      sum_volume_[q] += sv[q];
      sum_k_[q] += sk[q];
      sum_kv_[q] += skv[q];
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
  s.frozen_volume = frozen_volume_;
  s.frozen_conductance = frozen_k_;
  s.frozen.assign(frozen_.begin(), frozen_.end());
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
  if (s.frozen.empty()) {  // a checkpoint without sleeping (or from before the frozen sums): rebuilt
    std::fill(frozen_volume_.begin(), frozen_volume_.end(), 0.0);
    std::fill(frozen_k_.begin(), frozen_k_.end(), 0.0);
    frozen_.clear();
    frozen_lo_ = layers_, frozen_hi_ = 0;
    frozen_rebuild_ = true;
  } else {
    check(s.frozen_volume, n, "frozen_volume");
    check(s.frozen_conductance, n, "frozen_conductance");
    frozen_volume_ = s.frozen_volume;
    frozen_k_ = s.frozen_conductance;
    frozen_.assign(s.frozen.begin(), s.frozen.end());
    frozen_lo_ = layers_, frozen_hi_ = 0;  // where they are nonzero (adding the zeros elsewhere changes nothing)
    for (std::size_t q = 0; q < n; ++q)
      if (frozen_volume_[q] != 0.0 || frozen_k_[q] != 0.0) frozen_lo_ = std::min(frozen_lo_, q), frozen_hi_ = q + 1;
    frozen_rebuild_ = false;
  }
  last_update_time_ = s.last_update_time;
  time_ = s.time;
  samples_ = s.samples;
  calls_ = s.calls;
  updates_ = s.updates;
}

}  // namespace sed::fluid
