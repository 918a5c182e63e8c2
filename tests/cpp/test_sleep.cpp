// Grain sleeping (SimulationOptions::sleep): a resting bed falls asleep and stays exactly where it
// was; an impact wakes it where the grain lands and rebounds as from an awake bed; the fluid's drag
// wakes it; it is deterministic, independent of the thread count and of chunking, and restarts
// exactly from a checkpoint.
#include <cmath>
#include <cstring>
#include <memory>

#include "catch_compat.hpp"
#include "libsed/bed.hpp"
#include "libsed/error.hpp"
#include "libsed/simulation.hpp"

namespace {

template <class A>
bool same_bytes(const A& a, const A& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

const sed::Bed& settled_bed() {
  static const sed::Bed bed = [] {
    sed::BedOptions b;
    b.domain.length_x = 20;
    b.domain.height_z = 60;
    b.thickness = 5;
    b.seed = 7;
    return sed::prepare_bed(b);
  }();
  return bed;
}

sed::SimulationOptions options(const sed::Bed& bed, bool sleep, int threads = 1) {
  sed::SimulationOptions o;
  o.domain = bed.domain;
  o.threads = threads;
  o.sleep.enabled = sleep;
  o.sleep.speed = 0.05;
  o.sleep.duration = 0.5;
  return o;
}

/// A grain dropped from 3 d above the bed's highest grain at (x, speed) downwards; its index.
std::size_t drop(sed::Grains& g, double x, double speed) {
  double top = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) top = std::max(top, g.z[i]);
  const std::size_t k = g.add(x, 0.5, top + 3.0, 1.0);
  g.vz[k] = -speed;
  return k;
}

/// The fluid's drag on every grain above z_min from time t_on: k = 1, u_f = (speed, 0, 0); the
/// integrator applies k (u_f - v) implicitly (what a coupled fluid does).
class Wind final : public sed::ForceTerm {
 public:
  Wind(double z_min, double t_on, double speed) : z_min_(z_min), t_on_(t_on), speed_(speed) {}
  std::string name() const override { return "test-wind"; }
  void add(sed::Grains& g, double time) override {
    for (auto* v : {&g.drag_k, &g.drag_ux, &g.drag_uy, &g.drag_uz}) v->assign(g.size(), 0.0);
    if (time < t_on_) return;
    for (std::size_t i = 0; i < g.size(); ++i)
      if (!g.fixed[i] && g.z[i] > z_min_) g.drag_k[i] = 1.0, g.drag_ux[i] = speed_;
  }

 private:
  double z_min_, t_on_, speed_;
};

/// A non-finite load on one grain from time t_on (a broken force term).
class BadLoad final : public sed::ForceTerm {
 public:
  BadLoad(std::size_t grain, double t_on) : grain_(grain), t_on_(t_on) {}
  std::string name() const override { return "test-bad-load"; }
  void add(sed::Grains& g, double time) override {
    if (time >= t_on_) g.fx[grain_] += std::nan("");
  }

 private:
  std::size_t grain_;
  double t_on_;
};

}  // namespace

TEST_CASE("a resting bed falls asleep and stays exactly where it was", "[sleep]") {
  const auto& bed = settled_bed();
  sed::Simulation sim(options(bed, true), bed.grains);
  const std::size_t mobile = sim.grains().mobile_count();
  sim.run_until(2.0);
  CHECK(sim.sleeping_count() > 0.9 * mobile);
  const sed::Grains before = sim.grains();
  sim.run_until(4.0);
  const auto& g = sim.grains();
  double moved = 0.0, energy = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.fixed[i] || g.sleep_state[i] == 0.0) continue;
    REQUIRE(before.sleep_state[i] > 0.0);  // nothing woke a resting bed
    moved = std::max(moved, std::fabs(g.x[i] - before.x[i]) + std::fabs(g.z[i] - before.z[i]));
    energy += g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i];
  }
  CHECK(moved == 0.0);
  CHECK(energy == 0.0);
  // at rest means +0 (the drift pass skips a sleeper's velocities, relying on them being +0)
  std::size_t negative_zeros = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.sleep_state[i] > 0.0)
      for (double v : {g.vx[i], g.vy[i], g.vz[i], g.wx[i], g.wy[i], g.wz[i]}) negative_zeros += std::signbit(v);
  CHECK(negative_zeros == 0);
  // and the awake bed barely moves either: sleeping froze a bed at rest, not one in motion
  sed::Simulation awake(options(bed, false), bed.grains);
  awake.run_until(4.0);
  double drift = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) drift = std::max(drift, std::fabs(awake.grains().z[i] - g.z[i]));
  CHECK(drift < 0.02);
  CHECK(awake.sleeping_count() == 0);
  CHECK(awake.grains().sleep_state.empty());
}

TEST_CASE("a sleeper stays at rest whatever is written into it, and a non-finite load on it is reported", "[sleep]") {
  // Inside a run call the drift pass skips a sleeper's velocities: a velocity written into a
  // sleeping grain between calls is zeroed by the next call's first pass, as every pass did before
  // (the grain does not move), and a non-finite load on a sleeper stops the run naming the grain.
  const auto& bed = settled_bed();
  sed::Grains grains = bed.grains;
  drop(grains, 10.0, 0.5);  // lands near t = 2: awake grains touching sleepers from then on
  sed::Simulation sim(options(bed, true), grains), control(options(bed, true), grains);
  sim.run_until(2.0);
  control.run_until(2.0);
  sed::Grains& w = sim.grains();
  std::size_t written = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!(w.sleep_state[i] > 0.0)) continue;
    w.vx[i] = 0.3, w.vz[i] = -0.2, w.wy[i] = -2.0;  // sleepers, fixed grains too
    ++written;
  }
  REQUIRE(written > 0.5 * w.size());
  sim.run_until(2.5);
  control.run_until(2.5);
  // the same run as if nothing had been written: no contact felt those velocities
  CHECK(same_bytes(sim.grains().x, control.grains().x));
  CHECK(same_bytes(sim.grains().z, control.grains().z));
  CHECK(same_bytes(sim.grains().vx, control.grains().vx));
  CHECK(same_bytes(sim.grains().sleep_state, control.grains().sleep_state));

  sed::Simulation broken(options(bed, true), bed.grains);
  broken.run_until(2.0);
  std::size_t j = 0;
  while (j < broken.grains().size() && !(broken.grains().sleep_state[j] == 1.0 && !broken.grains().fixed[j])) ++j;
  REQUIRE(j < broken.grains().size());
  broken.add_force_term(std::make_shared<BadLoad>(j, 2.1));
  CHECK_THROWS_WITH(broken.run_until(2.5), Catch::Matchers::Contains("grain " + std::to_string(j) + " has a non-finite"));
}

TEST_CASE("an impact wakes the bed where the grain lands and rebounds as from an awake bed", "[sleep]") {
  const auto& bed = settled_bed();
  double rebound[2] = {0.0, 0.0};
  for (int sleep = 0; sleep < 2; ++sleep) {
    sed::Simulation rest(options(bed, sleep == 1), bed.grains);
    rest.run_until(2.0);  // asleep (with sleeping on)
    sed::Grains g = rest.grains();
    const std::size_t k = drop(g, 10.0, 3.0);
    if (sleep) {
      g.sleep_state.push_back(0.0);
      g.sleep_clock.push_back(0.0);
    }
    sed::Simulation sim(options(bed, sleep == 1), g);
    const std::size_t asleep_before = sim.sleeping_count();
    double peak_awake = 0.0;
    double up = 0.0;
    while (sim.time() < 1.5) {
      sim.step(20);
      peak_awake = std::max(peak_awake, double(sim.grains().mobile_count() - sim.sleeping_count()));
      up = std::max(up, sim.grains().vz[k]);
    }
    rebound[sleep] = up;
    if (sleep) {
      CHECK(asleep_before > 0.9 * (g.mobile_count() - 1));
      CHECK(peak_awake > 5);                         // the impact woke grains around it
      CHECK(peak_awake < 0.8 * g.mobile_count());    // not the whole bed
      // and once the grain has come to rest the bed falls asleep again
      // It rolls on the surface for a while (until t = 7 to 10, depending on the bed's realisation).
      while (sim.time() < 20.0 && !(sim.grains().sleep_state[k] > 0.0)) sim.step(100);
      CHECK(sim.grains().sleep_state[k] > 0.0);
      sim.run_until(sim.time() + 1.0);
      CHECK(sim.sleeping_count() > 0.9 * g.mobile_count());
    }
  }
  INFO("rebound speed awake bed " << rebound[0] << ", sleeping bed " << rebound[1]);
  CHECK(rebound[0] > 0.3);  // a real rebound (restitution 0.5 of a binary contact at 3 sqrt(g d))
  CHECK(rebound[1] == Approx(rebound[0]).epsilon(0.15));
}

TEST_CASE("the fluid's drag wakes a sleeping bed", "[sleep]") {
  const auto& bed = settled_bed();
  sed::Simulation sim(options(bed, true), bed.grains);
  sim.add_force_term(std::make_shared<Wind>(bed.surface_height - 1.0, 2.0, 1.0));
  sim.run_until(1.9);
  const std::size_t asleep = sim.sleeping_count();
  REQUIRE(asleep > 0.9 * sim.grains().mobile_count());
  sim.run_until(3.0);
  // the drag at rest, k u_f = 1 m g, exceeds 0.1 of the weight: the top grains woke and move
  std::size_t moving = 0;
  const auto& g = sim.grains();
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.fixed[i] && g.z[i] > bed.surface_height - 1.0) moving += g.vx[i] > 0.05 ? 1 : 0;
  CHECK(moving > 10);
  CHECK(sim.sleeping_count() < asleep);
}

TEST_CASE("sleeping is deterministic, independent of threads and chunking, and restarts exactly", "[sleep][determinism]") {
  const auto& bed = settled_bed();
  auto run = [&](int threads, bool chunked) {
    sed::Simulation sim(options(bed, true, threads), bed.grains);
    sim.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.0, 0.4));
    if (chunked)
      for (int c = 0; c < 30; ++c) sim.step(100);
    else
      sim.step(3000);
    return sim.grains();
  };
  const auto a = run(1, false), b = run(2, false), c = run(2, true);
  CHECK(same_bytes(a.x, b.x));
  CHECK(same_bytes(a.vx, b.vx));
  CHECK(same_bytes(a.sleep_state, b.sleep_state));
  CHECK(same_bytes(a.x, c.x));
  CHECK(same_bytes(a.sleep_clock, c.sleep_clock));
  std::size_t asleep = 0, awake = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!a.fixed[i]) (a.sleep_state[i] > 0.0 ? asleep : awake) += 1;
  CHECK(asleep > 50);  // the bed below the driven layer sleeps ...
  CHECK(awake >= 10);  // ... the driven layer does not

  // checkpoint (state + history) and restore
  sed::Simulation first(options(bed, true), bed.grains);
  first.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.0, 0.4));
  first.step(1500);
  first.canonicalize();
  const sed::Grains saved = first.grains();
  const double saved_time = first.time();
  const auto history = first.contact_history();
  first.step(1500);
  sed::Simulation second(options(bed, true), bed.grains);
  second.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.0, 0.4));
  second.restore(saved, saved_time, 1500, history);
  second.step(1500);
  CHECK(same_bytes(first.grains().x, second.grains().x));
  CHECK(same_bytes(first.grains().sleep_state, second.grains().sleep_state));
}

TEST_CASE("the touching test over the awake pairs gives the bytes of a scan of every slot", "[sleep][determinism]") {
  // A driven layer on a sleeping bed, with grains dropped onto it: grains wake and fall asleep,
  // the list is refreshed and rebuilt, and each step's touching pairs come from AwakePairs
  // ("awake") or from every slot ("all"). The same pairs in the same order give the same bytes.
  const auto& bed = settled_bed();
  struct Outcome {
    sed::Grains grains;
    std::size_t builds, refreshes, fewest_asleep, most_asleep;
  };
  auto run = [&](const std::string& scan, int threads) {
    auto o = options(bed, true, threads);
    o.sleep.pair_scan = scan;
    sed::Simulation rest(o, bed.grains);
    rest.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.0, 0.4));
    rest.run_until(1.5);  // the bed below the driven layer asleep
    sed::Grains g = rest.grains();
    for (double x : {4.0, 11.0, 17.0}) {
      drop(g, x, 3.0);
      g.sleep_state.push_back(0.0);
      g.sleep_clock.push_back(0.0);
    }
    sed::Simulation sim(o, g);
    sim.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.0, 0.4));
    Outcome out{{}, 0, 0, g.size(), 0};
    for (int c = 0; c < 40; ++c) {
      sim.step(50);
      out.fewest_asleep = std::min(out.fewest_asleep, sim.sleeping_count());
      out.most_asleep = std::max(out.most_asleep, sim.sleeping_count());
    }
    out.grains = sim.grains();
    out.builds = sim.neighbours().builds();
    out.refreshes = sim.neighbours().refreshes();
    return out;
  };
  const auto awake = run("awake", 1), all = run("all", 1), awake2 = run("awake", 2);
  INFO("asleep " << awake.fewest_asleep << " to " << awake.most_asleep << ", builds " << awake.builds
                 << ", refreshes " << awake.refreshes);
  CHECK(awake.most_asleep > awake.fewest_asleep + 10);  // grains woke and fell asleep
  CHECK(awake.most_asleep > 50);
  CHECK(awake.refreshes + awake.builds > 2);            // the list changed under the awake pairs
  for (const auto* other : {&all, &awake2}) {
    CHECK(same_bytes(awake.grains.x, other->grains.x));
    CHECK(same_bytes(awake.grains.z, other->grains.z));
    CHECK(same_bytes(awake.grains.vx, other->grains.vx));
    CHECK(same_bytes(awake.grains.wy, other->grains.wy));
    CHECK(same_bytes(awake.grains.sleep_state, other->grains.sleep_state));
    CHECK(same_bytes(awake.grains.sleep_clock, other->grains.sleep_clock));
  }
}

TEST_CASE("sleep options are validated with the parameter's name", "[sleep][validation]") {
  const auto& bed = settled_bed();
  auto o = options(bed, true);
  o.sleep.speed = 0.0;
  CHECK_THROWS_WITH(sed::Simulation(o, bed.grains), Catch::Matchers::Contains("sleep.speed = 0"));
  o = options(bed, true);
  o.sleep.duration = -1.0;
  CHECK_THROWS_WITH(sed::Simulation(o, bed.grains), Catch::Matchers::Contains("sleep.duration"));
  o = options(bed, true);
  o.sleep.drag_fraction = std::nan("");
  CHECK_THROWS_AS(sed::Simulation(o, bed.grains), sed::ParameterError);
  o = options(bed, true);
  o.sleep.pair_scan = "some";
  CHECK_THROWS_WITH(sed::Simulation(o, bed.grains),
                    Catch::Matchers::Contains("sleep.pair_scan = 'some'") && Catch::Matchers::Contains("'awake'"));
}
