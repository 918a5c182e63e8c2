// End to end on the paper's scenes (scene_preset, small size): the water-like scene (s = 2,
// R = 10) transports at Shields 0.3 and reaches a statistically steady flux; at Shields 0.06
// (below the threshold, 0.12) the flux dies out; the air-like scene (s = 2000) forms a transport
// layer many times thicker than the water one.
//
// Air and the box: the wind carries only n ~ (Theta - Theta_d) grains per unit bed area
// (paper's Sec. 5); in the small box (200 d) that is a handful of grains at Shields 0.01, and a
// handful dies out by chance (no grain is lifted from rest). The quick test runs Shields 0.05
// (some 25 grains aloft in 200 d); Shields 0.01 runs in the paper's 1000 d box, tagged [slow]
// (hidden: `sed_tests "[slow]"`, part of `make validate`).
#include <cmath>
#include <vector>

#include "../catch_compat.hpp"
#include "libsed/scene.hpp"

namespace {

// Saturated flux per unit width (paper's Eq. 12), rescaled: Q = q / sqrt((s - 1) g d^3).
double flux(const sed::SceneRun& run) {
  const sed::Grains& g = run.simulation->grains();
  double q = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.fixed[i]) q += M_PI / 6 * std::pow(g.diameter[i], 3) * g.vx[i];
  return q / (run.bed.domain.area() * run.bed.volume_fraction) / std::sqrt(run.fluid->options().density_ratio - 1.0);
}

// Flux-weighted mean height above the bed surface [d]: the thickness of the transport layer.
double transport_height(const sed::SceneRun& run) {
  const sed::Grains& g = run.simulation->grains();
  double q = 0, qz = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.fixed[i]) {
      const double v = std::pow(g.diameter[i], 3) * g.vx[i];
      q += v;
      qz += v * (g.z[i] - run.bed.surface_height);
    }
  return q > 0 ? qz / q : 0.0;
}

struct Series {
  std::vector<double> flux, height;
};

Series run_scene(const sed::Scene& scene, double duration, double every) {
  auto run = sed::build_run(scene);
  Series s;
  for (double t = every; t <= duration + 1e-9; t += every) {
    run.simulation->run_until(t);
    s.flux.push_back(flux(run));
    s.height.push_back(transport_height(run));
  }
  return s;
}

double mean(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t k = from; k < to; ++k) s += v[k];
  return s / (to - from);
}

sed::Scene small(const std::string& preset, double shields) {
  auto scene = sed::scene_preset(preset, shields, "small");
  scene.simulation.threads = 2;
  scene.bed.threads = 2;
  return scene;
}

}  // namespace

TEST_CASE("paper-water at Shields 0.3 reaches a statistically steady flux", "[fluid][end-to-end]") {
  const auto q = run_scene(small("paper-water", 0.3), 48.0, 2.0).flux;  // 24 samples
  const double early = mean(q, 12, 18), late = mean(q, 18, 24);
  INFO("Q(t): early " << early << " late " << late);
  CHECK(late > 0.1);
  CHECK(std::fabs(late - early) < 0.3 * late);
}

TEST_CASE("paper-water at Shields 0.06 stops transporting", "[fluid][end-to-end]") {
  const auto q = run_scene(small("paper-water", 0.06), 24.0, 2.0).flux;
  INFO("Q at the end " << q.back());
  CHECK(std::fabs(mean(q, q.size() - 4, q.size())) < 0.01);
}

TEST_CASE("paper-air saltates in a layer many times thicker than the water one", "[fluid][end-to-end]") {
  const auto water = run_scene(small("paper-water", 0.3), 30.0, 2.0);
  const auto air = run_scene(small("paper-air", 0.05), 80.0, 2.0);
  const double h_water = mean(water.height, 5, water.height.size());
  const double h_air = mean(air.height, 20, air.height.size());
  const double q_air = mean(air.flux, 20, air.flux.size());
  INFO("transport layer: water " << h_water << " d, air " << h_air << " d; air Q " << q_air);
  CHECK(q_air > 0.005);               // saltation sustained after the seed
  CHECK(air.flux.back() > 0.0);
  CHECK(h_air > 5.0 * h_water);       // many times thicker
  CHECK(h_air > 10.0);                // hops of tens of d
}

TEST_CASE("paper-air at Shields 0.01 in the paper's box sustains saltation", "[.][slow][fluid][end-to-end]") {
  auto scene = sed::scene_preset("paper-air", 0.01, "paper");
  scene.bed.thickness = 4.0;  // thinner than the paper's 11 d: a third of the cost, same surface
  scene.simulation.threads = 2;
  scene.bed.threads = 2;
  // The seed (1/16 of the top layer) relaxes within ~40 sqrt(d/g) to the few grains the wind
  // sustains this close to threshold (measured in a 500 d box: 1 to 3 grains aloft from t = 40 to
  // 100, hopping 20 to 80 d high); the whole top layer as a seed would strip the wind and die.
  const auto air = run_scene(scene, 300.0, 5.0);
  const double h_air = mean(air.height, 40, air.height.size()), q_air = mean(air.flux, 40, air.flux.size());
  INFO("air at Shields 0.01: transport layer " << h_air << " d, Q " << q_air);
  CHECK(q_air > 0.001);
  CHECK(air.flux.back() > 0.0);
  CHECK(h_air > 10.0);
}
