#include "libsed/bed.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "libsed/error.hpp"
#include "libsed/geometry.hpp"
#include "libsed/rng.hpp"
#include "libsed/simulation.hpp"

namespace sed {

namespace {
// Used only to turn a thickness into a grain count: measured bed volume fractions (README) are
// 0.66-0.69 in the quasi-2-D 1 d wide slab (grains wider than the slab overlap their own periodic
// image, which is not a contact) and about 0.61 in 3-D.
constexpr double quasi2d_bed_fraction = 0.68;
constexpr double bed_fraction_3d = 0.61;
constexpr double densest_fraction = 0.64;      // random close packing: more grains than this do not fit
constexpr double max_bed_grains = 1e8;         // the most grains a bed may ask for (BedOptions::validate)

// The rough bottom's lattice of fixed grains (prepare_bed), in x and in y: spacing 0.9 d, one row
// across a slab up to 1 d wide (the paper's box), a lattice row every <= 0.9 d beyond. As doubles,
// so that a huge box is measured before anything is converted or allocated.
double floor_columns(const DomainOptions& dom) { return std::max(1.0, std::ceil(dom.length_x / 0.9)); }
double floor_rows(const DomainOptions& dom) { return dom.width_y <= 1.0 + 1e-12 ? 1.0 : std::ceil(dom.width_y / 0.9); }
// The mobile grains a bed asks for (BedOptions::grain_count), as a double.
double mobile_grains(const BedOptions& o) {
  if (o.grains > 0) return static_cast<double>(o.grains);
  const double phi = o.domain.width_y < 2.0 * o.grain_size.max_diameter() ? quasi2d_bed_fraction : bed_fraction_3d;
  return o.thickness * o.domain.length_x * o.domain.width_y * phi / o.grain_size.mean_volume();
}
}  // namespace

void BedOptions::validate() const {
  grain_size.validate();
  domain.validate(grain_size.max_diameter());
  contact.validate();
  if (grains == 0) check_range("bed.thickness", thickness, 0.0, 1e4, false, true, "d");
  check_positive("bed.kinetic_energy_tolerance", kinetic_energy_tolerance, "m g d per grain");
  check_range("bed.rattler_fraction", rattler_fraction, 0.0, 0.1, true, true);
  check_positive("bed.max_time", max_time, "sqrt(d/g)");
  check_range("bed.threads", threads, 1, 256, true, true);
  const double floor = domain.rough_bottom() ? floor_columns(domain) * floor_rows(domain) : 0.0;
  const double mobile = mobile_grains(*this);
  if (!(floor + mobile <= max_bed_grains)) {
    std::ostringstream m;
    m << "domain.length_x = " << detail::format_value(domain.length_x)
      << " x domain.width_y = " << detail::format_value(domain.width_y) << " d with "
      << (grains > 0 ? "bed.grains = " + std::to_string(grains) : "bed.thickness = " + detail::format_value(thickness) + " d");
    m.precision(3);
    m << " asks for about " << floor + mobile << " grains (" << mobile << " mobile, " << floor
      << " in the rough bottom): at most " << max_bed_grains << " are allowed; make the box or the bed smaller";
    throw ParameterError(m.str());
  }
  const double capacity = densest_fraction * domain.length_x * domain.width_y * domain.height_z / grain_size.mean_volume();
  const std::size_t n = grain_count();
  if (static_cast<double>(n) > capacity) {
    std::ostringstream m;
    m << "bed.grains = " << n << " do not fit in the box (" << domain.length_x << " x " << domain.width_y << " x "
      << domain.height_z << " d): at most " << static_cast<std::size_t>(capacity)
      << " grains fit at random close packing (phi = 0.64); enlarge domain.height_z or ask for fewer grains";
    throw ParameterError(m.str());
  }
}

std::size_t BedOptions::grain_count() const {
  if (grains > 0) return grains;
  return static_cast<std::size_t>(std::llround(mobile_grains(*this)));
}

void Bed::validate() const {
  grains.validate();
  check_range("volume_fraction", volume_fraction, 0.0, 1.0, false, false, "bulk volume fraction of the bed");
  check_finite("surface_height", surface_height, "d");
  check_finite("bottom_height", bottom_height, "d");
}

std::vector<double> volume_fraction_profile(const Grains& g, const DomainOptions& dom, double dz, double z_max) {
  check_positive("dz", dz, "d");
  check_range("z_max", z_max, 0.0, 1e9, false, true, "d");
  const std::size_t nb = static_cast<std::size_t>(std::ceil(z_max / dz));
  std::vector<double> phi(nb, 0.0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double r = 0.5 * g.diameter[i], zc = g.z[i];
    for_each_layer_share(r, zc, 0.0, dz, nb, [&](std::size_t b, double v) { phi[b] += v; });
  }
  for (auto& v : phi) v /= dom.area() * dz;
  return phi;
}

void measure_bed(Bed& bed) {
  const Grains& g = bed.grains;
  double top = 0.0, bottom = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    top = std::max(top, g.z[i] + 0.5 * g.diameter[i]);
    if (g.fixed[i]) bottom = std::max(bottom, g.z[i] + 0.5 * g.diameter[i]);
  }
  bed.bottom_height = bottom;
  const double dz = 0.05;
  const auto phi = volume_fraction_profile(g, bed.domain, dz, top + 1.0);
  auto mean_between = [&](double a, double b) {
    double s = 0;
    int c = 0;
    for (std::size_t k = 0; k < phi.size(); ++k) {
      const double zk = (k + 0.5) * dz;
      if (zk >= a && zk <= b) s += phi[k], ++c;
    }
    return c ? s / c : 0.0;
  };
  auto surface_for = [&](double phib) {
    for (std::size_t k = phi.size(); k-- > 0;)
      if (phi[k] >= 0.5 * phib) return (k + 1) * dz;
    return 0.0;
  };
  if (top - bottom < 4.0) {  // too thin for a bulk: the densest mobile layer stands for it
    // (above the rough bottom, whose overlapping fixed grains reach 0.87 in a slab and more in a
    // 3-D box: that is not the bed's packing)
    double densest = 0.0;
    for (std::size_t k = 0; k < phi.size(); ++k)
      if ((k + 0.5) * dz >= bottom) densest = std::max(densest, phi[k]);
    bed.volume_fraction = densest > 0.0 ? densest : *std::max_element(phi.begin(), phi.end());
    bed.surface_height = top;
    return;
  }
  double phib = mean_between(bottom + 1.0, top - 3.0);
  double surface = surface_for(phib);
  for (int it = 0; it < 3; ++it) {
    const double hi = std::max(bottom + 1.5, surface - 2.0);
    phib = mean_between(bottom + 1.0, hi);
    surface = surface_for(phib);
  }
  bed.volume_fraction = phib;
  bed.surface_height = surface;
}

Bed prepare_bed(const BedOptions& o) {
  o.validate();
  Rng rng(o.seed);
  const DomainOptions& dom = o.domain;
  const double Lx = dom.length_x, Wy = dom.width_y;
  const double dmax = o.grain_size.max_diameter();
  const bool quasi2d = Wy < 2.0 * dmax;
  Grains g;

  // Rough bottom: a dense layer of fixed grains resting on z = 0, spacing 0.9 d (no grain can
  // fall through its gaps).
  double floor_top = 0.0;
  if (dom.rough_bottom()) {
    const long nbx = static_cast<long>(floor_columns(dom));
    const bool one_row = Wy <= 1.0 + 1e-12;  // one row across a slab up to 1 d wide (floor_rows)
    const long nby = static_cast<long>(floor_rows(dom));
    for (long ix = 0; ix < nbx; ++ix)
      for (long iy = 0; iy < nby; ++iy) {
        const double d = o.grain_size.draw(rng);
        const double y = one_row ? rng.uniform(0.0, Wy) : (iy + 0.5) * Wy / nby;
        g.add((ix + 0.5) * Lx / nbx, y, 0.5 * d, d, true);
        floor_top = std::max(floor_top, d);
      }
  }

  // Mobile grains on a loose jittered lattice above the floor.
  const std::size_t n = o.grain_count();
  const double h = 1.1 * dmax;
  const long nx = std::max(1L, static_cast<long>(std::floor(Lx / h)));
  const long ny = quasi2d ? 1 : std::max(1L, static_cast<long>(std::floor(Wy / h)));
  const double z0 = floor_top + 0.6 * dmax;
  const double deposit_top = z0 + std::ceil(static_cast<double>(n) / (nx * ny)) * h;
  if (dom.has_lid() && deposit_top > dom.height_z) {
    std::ostringstream m;
    m << "bed.grains = " << n << " do not fit below the lid for deposition: the loose deposit reaches z = "
      << deposit_top << " but domain.height_z = " << dom.height_z << " (d); raise the lid or ask for fewer grains";
    throw ParameterError(m.str());
  }
  for (std::size_t k = 0; k < n; ++k) {
    const long layer = static_cast<long>(k / (nx * ny)), slot = static_cast<long>(k % (nx * ny));
    const long ix = slot / ny, iy = slot % ny;
    const double d = o.grain_size.draw(rng);
    const double jitter = 0.05 * dmax;
    const double x = (ix + 0.5) * Lx / nx + rng.uniform(-jitter, jitter);
    const double y = quasi2d ? rng.uniform(0.0, Wy) : (iy + 0.5) * Wy / ny + rng.uniform(-jitter, jitter);
    const double z = z0 + (layer + 0.5) * h + rng.uniform(-jitter, jitter);
    g.add(x, y, z, d, false);
  }

  SimulationOptions so;
  so.domain = dom;
  so.contact = o.contact;
  so.threads = o.threads;
  Simulation sim(so, std::move(g));

  Bed bed;
  bed.domain = dom;
  bed.seed = o.seed;
  const double fall_time = std::sqrt(2.0 * std::max(1.0, deposit_top));
  const std::size_t check_every = std::max<std::size_t>(1, static_cast<std::size_t>(0.25 / sim.time_step()));
  std::vector<double> ke;
  while (sim.time() < o.max_time) {
    sim.step(check_every);
    if (sim.time() < fall_time) continue;
    const Grains& s = sim.grains();
    ke.clear();
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!s.fixed[i])
        ke.push_back(0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]) +
                     0.5 / s.inv_inertia[i] * (s.wx[i] * s.wx[i] + s.wy[i] * s.wy[i] + s.wz[i] * s.wz[i]));
    std::sort(ke.begin(), ke.end());
    const std::size_t kept = ke.size() - static_cast<std::size_t>(std::floor(o.rattler_fraction * ke.size()));
    const double mean = kept ? std::accumulate(ke.begin(), ke.begin() + kept, 0.0) / kept : 0.0;
    bed.kinetic_energy_per_grain = mean;
    bed.rattlers = static_cast<std::size_t>(ke.end() - std::upper_bound(ke.begin(), ke.end(), 10.0 * o.kinetic_energy_tolerance));
    if (mean < o.kinetic_energy_tolerance) {
      bed.settled = true;
      break;
    }
  }
  bed.settle_time = sim.time();
  bed.grains = sim.grains();
  bed.grains.sort_spatially();
  measure_bed(bed);
  return bed;
}

}  // namespace sed
