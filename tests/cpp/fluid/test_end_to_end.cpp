// End to end on small beds: the paper's water-like scene (s = 2, R = 10) transports at Shields
// 0.3 and reaches a statistically steady flux; at Shields 0.06 (below the threshold, 0.12) the
// flux dies out.
#include <cmath>
#include <memory>
#include <vector>

#include "../catch_compat.hpp"
#include "libsed/bed.hpp"
#include "libsed/fluid/coupled_fluid.hpp"
#include "libsed/simulation.hpp"

namespace {

// Saturated flux per unit width (paper's Eq. 12), rescaled: Q = q / sqrt((s - 1) g d^3).
double flux(const sed::Grains& g, double area, double phi_b, double s) {
  double q = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.fixed[i]) q += M_PI / 6 * std::pow(g.diameter[i], 3) * g.vx[i];
  return q / (area * phi_b) / std::sqrt(s - 1);
}

std::vector<double> water_flux_series(double shields, double duration) {
  sed::BedOptions b;
  b.domain.length_x = 40;
  b.domain.height_z = 100;
  b.thickness = 6;
  b.seed = 1;
  const auto bed = sed::prepare_bed(b);
  sed::fluid::FluidOptions f;  // paper-water
  f.density_ratio = 2.0;
  f.galileo_number = 10.0;
  f.shields = shields;
  f.height = 60.0;
  sed::SimulationOptions o;
  o.domain = bed.domain;
  o.domain.height_z = f.height;
  o.density_ratio = f.density_ratio;
  sed::Simulation sim(o, bed.grains);
  sim.add_force_term(std::make_shared<sed::fluid::CoupledFluid>(f, bed.domain.area()));
  std::vector<double> q;
  for (double t = 2.0; t <= duration + 1e-9; t += 2.0) {
    sim.run_until(t);
    q.push_back(flux(sim.grains(), bed.domain.area(), bed.volume_fraction, f.density_ratio));
  }
  return q;
}

double mean(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t k = from; k < to; ++k) s += v[k];
  return s / (to - from);
}

}  // namespace

TEST_CASE("paper-water at Shields 0.3 reaches a statistically steady flux", "[fluid][end-to-end]") {
  const auto q = water_flux_series(0.3, 48.0);  // 24 samples
  const double early = mean(q, 12, 18), late = mean(q, 18, 24);
  INFO("Q(t): early " << early << " late " << late);
  CHECK(late > 0.1);
  CHECK(std::fabs(late - early) < 0.3 * late);
}

TEST_CASE("paper-water at Shields 0.06 stops transporting", "[fluid][end-to-end]") {
  const auto q = water_flux_series(0.06, 24.0);
  INFO("Q at the end " << q.back());
  CHECK(std::fabs(mean(q, q.size() - 4, q.size())) < 0.01);
}
