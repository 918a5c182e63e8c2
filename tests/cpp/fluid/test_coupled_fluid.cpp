// The fluid coupled to grains: a turbulent flow over a fixed rough bed has the log law, with the
// momentum the bed absorbs equal to rho_f u*^2; hindrance acts on grains and fluid alike.
#include <cmath>
#include <memory>

#include "../catch_compat.hpp"
#include "../helpers.hpp"
#include "libsed/bed.hpp"
#include "libsed/fluid/coupled_fluid.hpp"
#include "libsed/geometry.hpp"
#include "libsed/simulation.hpp"

using namespace sed;

TEST_CASE("duran over a fixed rough bed: log law with kappa = 0.4 above the bed", "[fluid][coupled]") {
  Bed bed;
  const Grains fixed_bed = sedtest::fixed_rough_bed(bed, 5.0, 2);

  fluid::FluidOptions f;  // paper-water: s = 2, R = 10
  f.shields = 0.3;
  f.height = 300.0;
  f.update_interval = 1;
  f.column = "steady";
  SimulationOptions o;
  o.domain = bed.domain;
  o.domain.height_z = 300.0;
  o.density_ratio = f.density_ratio;
  Simulation sim(o, fixed_bed);
  auto fluid = std::make_shared<fluid::CoupledFluid>(f, bed.domain.area());
  sim.add_force_term(fluid);
  sim.step(15);  // the fixed point of K(u) over successive updates
  const auto& z = fluid->z();
  const auto& u = fluid->u();
  auto u_at = [&](double zz) {
    const std::size_t k = static_cast<std::size_t>(zz / f.dz);
    return u[k] + (zz / f.dz - k) * (u[k + 1] - u[k]);
  };
  const double zs = bed.surface_height, ustar = f.ustar();
  // Log law u = (u*/kappa_eff) ln((z - z0)/z_r): fit the virtual origin z0 on three heights, then
  // the slope (the standard fit with a displacement height over a rough bed).
  const double za = zs + 20.0, zb = zs + 60.0, zc = zs + 180.0;
  const double ua = u_at(za), ub = u_at(zb), uc = u_at(zc);
  auto mismatch = [&](double z0) {
    return (uc - ub) / (ub - ua) - std::log((zc - z0) / (zb - z0)) / std::log((zb - z0) / (za - z0));
  };
  double lo = zs - 10.0, hi = zs + 10.0;
  REQUIRE(mismatch(lo) * mismatch(hi) < 0);
  for (int k = 0; k < 100; ++k) (mismatch(lo) * mismatch(0.5 * (lo + hi)) <= 0 ? hi : lo) = 0.5 * (lo + hi);
  const double z0 = 0.5 * (lo + hi);
  const double slope = (uc - ua) / std::log((zc - z0) / (za - z0));
  INFO("surface " << zs << " virtual origin " << z0 << " updates " << fluid->updates() << " u(top) " << u.back());
  CHECK(slope == Approx(ustar / 0.4).epsilon(0.02));
  CHECK(z0 > bed.bottom_height);
  CHECK(z0 < zs + 3.0);
  // Deep in the bed the fluid is at rest and the bed has absorbed the whole stress.
  CHECK(std::fabs(u_at(1.0)) < 1e-3 * u.back());
  CHECK(fluid->fluid_stress().front() < 1e-3 * f.rho_f() * ustar * ustar);
  CHECK(fluid->fluid_stress().back() == Approx(f.rho_f() * ustar * ustar).epsilon(1e-4));
  (void)z;
}

TEST_CASE("hindrance multiplies each grain's drag by (1 - phi)^-n, and the fluid feels the same", "[fluid][coupled][drag]") {
  sed::BedOptions b;
  b.domain.length_x = 10;
  b.domain.height_z = 30;
  b.thickness = 3;
  const auto bed = sed::prepare_bed(b);
  sed::fluid::FluidOptions f;
  f.height = 20.0;
  f.update_interval = 1;  // every add() closes a window: K is this call's
  f.drag.law = "stokes";
  sed::Grains plain = bed.grains, hindered = bed.grains;
  sed::fluid::CoupledFluid clear(f, bed.domain.area());
  f.drag.hindrance_exponent = 3.0;
  sed::fluid::CoupledFluid fluid(f, bed.domain.area());
  clear.add(plain, 0.0);
  fluid.add(hindered, 0.0);  // the first window measures phi
  fluid.add(hindered, 0.0);  // the second uses it
  clear.add(plain, 0.0);
  // phi measured independently from the grain layout
  const auto phi = sed::volume_fraction_profile(bed.grains, bed.domain, f.dz, f.height);
  std::vector<double> sum_k(phi.size(), 0.0);
  for (std::size_t i = 0; i < bed.grains.size(); ++i) {
    const double r = 0.5 * bed.grains.diameter[i], volume = M_PI / 6 * std::pow(bed.grains.diameter[i], 3);
    double phi_i = 0.0, total = 0.0;
    sed::for_each_layer_share(r, bed.grains.z[i], 0.0, f.dz, phi.size(), [&](std::size_t q, double v) {
      phi_i += v * phi[q];
      total += v;
      sum_k[q] += hindered.drag_k[i] * v / volume;
    });
    phi_i = std::min(phi_i / total, 0.9);
    REQUIRE(hindered.drag_k[i] == Approx(plain.drag_k[i] * std::pow(1.0 - phi_i, -3.0)).epsilon(1e-9));
  }
  const double area = bed.domain.area();
  for (std::size_t q = 0; q < phi.size(); ++q) {
    const double porosity = std::max(1.0 - fluid.phi()[q], 0.1);
    REQUIRE(fluid.conductance()[q] * area * f.dz * porosity == Approx(sum_k[q]).epsilon(1e-9).margin(1e-14));
  }
}

TEST_CASE("averaging_time: the fluid sees an exponential moving average of the windows", "[fluid][coupled]") {
  sed::BedOptions b;
  b.domain.length_x = 10;
  b.domain.height_z = 30;
  b.thickness = 3;
  const auto bed = sed::prepare_bed(b);
  // Two grain states: the bed at rest, then the same bed with its top grains lifted by 2 d and moving.
  sed::Grains first = bed.grains, second = bed.grains;
  for (std::size_t i = 0; i < second.size(); ++i)
    if (!second.fixed[i] && second.z[i] > bed.surface_height - 1.0) {
      second.z[i] += 2.0;
      second.vx[i] = 3.0;
    }
  sed::fluid::FluidOptions f;
  f.height = 20.0;
  f.update_interval = 1;  // every add() closes a window
  sed::fluid::CoupledFluid reference(f, bed.domain.area());
  f.averaging_time = 0.5;
  sed::fluid::CoupledFluid averaged(f, bed.domain.area());
  const double dt = 0.2, keep = std::exp(-dt / f.averaging_time);
  sed::Grains a1 = first, a2 = first;
  reference.add(a1, 0.0);
  averaged.add(a2, 0.0);  // the first window is taken alone
  REQUIRE(averaged.phi() == reference.phi());
  const auto phi_first = reference.phi(), K_first = reference.conductance(), up_first = reference.grain_velocity();
  sed::Grains b1 = second, b2 = second;
  reference.add(b1, dt);  // this window alone; both fluids had the same u when the grains were sampled
  averaged.add(b2, dt);
  REQUIRE(b1.drag_k == b2.drag_k);
  bool moved = false;
  for (std::size_t q = 0; q < phi_first.size(); ++q) {
    const double phi = keep * phi_first[q] + (1 - keep) * reference.phi()[q];
    const double K = keep * K_first[q] + (1 - keep) * reference.conductance()[q];
    const double Kup = keep * K_first[q] * up_first[q] + (1 - keep) * reference.conductance()[q] * reference.grain_velocity()[q];
    REQUIRE(averaged.phi()[q] == Approx(phi).epsilon(1e-12).margin(1e-15));
    REQUIRE(averaged.conductance()[q] == Approx(K).epsilon(1e-12).margin(1e-15));
    REQUIRE(averaged.conductance()[q] * averaged.grain_velocity()[q] == Approx(Kup).epsilon(1e-12).margin(1e-15));
    moved = moved || std::fabs(reference.phi()[q] - phi_first[q]) > 0.1;
  }
  REQUIRE(moved);  // the two states differ, so the blend is tested
  // A steady grain state is a fixed point: averaging changes nothing once the windows agree.
  for (int k = 0; k < 60; ++k) {
    sed::Grains c1 = second, c2 = second;
    reference.add(c1, dt * (k + 2));
    averaged.add(c2, dt * (k + 2));
  }
  for (std::size_t q = 0; q < phi_first.size(); ++q)
    REQUIRE(averaged.phi()[q] == Approx(reference.phi()[q]).margin(1e-9));  // keep^60 = e^-24
  f.averaging_time = -1.0;
  REQUIRE_THROWS_WITH(f.validate(), Catch::Matchers::Contains("fluid.averaging_time"));
}

TEST_CASE("the coupled fluid gives the same forces and sums for any thread count", "[fluid][coupled][determinism]") {
  sed::BedOptions b;
  b.domain.length_x = 30;
  b.domain.height_z = 40;
  b.thickness = 4;
  const auto bed = sed::prepare_bed(b);
  sed::Grains grains = bed.grains;
  for (std::size_t i = 0; i < grains.size(); ++i) {  // a moving top: varied drag
    grains.vx[i] = 0.3 * std::sin(0.7 * i);
    grains.vz[i] = 0.1 * std::cos(1.3 * i);
  }
  sed::fluid::FluidOptions f;
  f.height = 30.0;
  f.update_interval = 2;
  f.drag.hindrance_exponent = 2.0;
  sed::fluid::CoupledFluid one(f, bed.domain.area()), two(f, bed.domain.area());
  one.set_threads(1);
  two.set_threads(2);
  for (int call = 0; call < 5; ++call) {
    sed::Grains a = grains, c = grains;
    one.add(a, 0.1 * call);
    two.add(c, 0.1 * call);
    REQUIRE(a.drag_k == c.drag_k);
    REQUIRE(a.fx == c.fx);
    REQUIRE(one.phi() == two.phi());
    REQUIRE(one.conductance() == two.conductance());
    REQUIRE(one.grain_velocity() == two.grain_velocity());
    REQUIRE(one.u() == two.u());
  }
  grains.z[3] = 35.0;  // above the fluid: refused with the grain named, on either path
  for (auto* fluid : {&one, &two}) {
    sed::Grains a = grains;
    CHECK_THROWS_WITH(fluid->add(a, 1.0), Catch::Matchers::Contains("grain 3 at z = 35"));
  }
}

TEST_CASE("the coupling spreads each grain by its exact slab volumes: volume, drag and Archimedes conserved",
          "[fluid][coupled][conservation]") {
  // Grains straddling faces, centred on a face, smaller and larger than a layer: the layer
  // volumes are the exact sphere-slab volumes, they add up to each grain's volume, the layers'
  // drag conductance adds up to the grains', and the Archimedes shear is V dtau/dz.
  sed::Grains g;
  const double area = 10.0;
  g.add(0.5, 0.5, 3.37, 1.1);
  g.add(1.5, 0.5, 5.0, 0.8);    // centre on a face (dz = 0.25)
  g.add(2.5, 0.5, 7.01, 0.2);   // inside one layer
  g.add(3.5, 0.5, 9.3, 2.3, true);
  for (std::size_t i = 0; i < g.size(); ++i) g.vx[i] = 0.1 * (i + 1);
  fluid::FluidOptions f;
  f.height = 20.0;
  f.update_interval = 1;
  for (int threads : {1, 2}) {
    fluid::CoupledFluid fluid(f, area);
    fluid.set_threads(threads);
    sed::Grains a = g;
    fluid.add(a, 0.0);  // the first call updates at once: phi, K, u_p of this window
    const auto& phi = fluid.phi();
    const auto& K = fluid.conductance();
    const auto& up = fluid.grain_velocity();
    const double dz = f.dz;
    std::vector<double> expected(phi.size(), 0.0);
    double volume = 0.0, conductance = 0.0, momentum = 0.0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double r = 0.5 * g.diameter[i];
      for (std::size_t q = 0; q < expected.size(); ++q)
        expected[q] += sphere_slab_volume(r, g.z[i], q * dz, (q + 1) * dz);
      volume += pi / 6.0 * std::pow(g.diameter[i], 3);
      conductance += a.drag_k[i];
      momentum += a.drag_k[i] * g.vx[i];
    }
    double layers_volume = 0.0, layers_conductance = 0.0, layers_momentum = 0.0;
    for (std::size_t q = 0; q < phi.size(); ++q) {
      REQUIRE(phi[q] * area * dz == Approx(expected[q]).epsilon(1e-12).margin(1e-15));
      const double porosity = std::max(1.0 - phi[q], 0.1);
      layers_volume += phi[q] * area * dz;
      layers_conductance += K[q] * porosity * area * dz;
      layers_momentum += K[q] * up[q] * porosity * area * dz;
    }
    CHECK(layers_volume == Approx(volume).epsilon(1e-12));
    CHECK(layers_conductance == Approx(conductance).epsilon(1e-12));
    CHECK(layers_momentum == Approx(momentum).epsilon(1e-12));
  }
  // Archimedes: with the fluid's stress gradient of the last update (the column with these
  // grains), each mobile grain gets sum over its layers of V_q dtau/dz; the fixed one nothing.
  fluid::CoupledFluid fluid(f, area);
  sed::Grains a = g;
  fluid.add(a, 0.0);
  const std::vector<double> tau = fluid.fluid_stress();  // what the next call's grains feel
  sed::Grains b = g;
  fluid.add(b, 0.0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    double expected = 0.0;
    const double r = 0.5 * g.diameter[i];
    for (std::size_t q = 0; q + 1 < tau.size(); ++q)
      expected += sphere_slab_volume(r, g.z[i], q * f.dz, (q + 1) * f.dz) * (tau[q + 1] - tau[q]) / f.dz;
    if (g.fixed[i]) expected = 0.0;
    CHECK(b.fx[i] == Approx(expected).epsilon(1e-10).margin(1e-14));
  }
}

TEST_CASE("sleeping grains' shares, taken once per window, give the sums of every grain at every step",
          "[fluid][coupled][sleep]") {
  // The grains of a bed fall asleep and wake over three windows (a sleeping grain has v = 0 and does
  // not move; a woken one moves from the call after it woke, as in Simulation). A fluid that sees
  // the sleep states keeps the sleepers' shares in its frozen sums; one that does not (no sleep
  // states) spreads every grain at every call: the same phi, K, u_p and fluid, to rounding, the
  // same drag, and the same Archimedes force on the awake grains; and for any thread count.
  sed::BedOptions b;
  b.domain.length_x = 20;
  b.domain.height_z = 40;
  b.thickness = 4;
  const auto bed = sed::prepare_bed(b);
  const std::size_t n = bed.grains.size();
  sed::fluid::FluidOptions f;
  f.height = 30.0;
  f.update_interval = 4;
  sed::fluid::CoupledFluid frozen(f, bed.domain.area()), every(f, bed.domain.area()), two(f, bed.domain.area());
  two.set_threads(2);
  sed::Grains g = bed.grains;
  g.sleep_state.assign(n, 0.0);
  g.sleep_clock.assign(n, 0.0);
  std::vector<int> woke(n, -10);
  std::size_t asleep_calls = 0, woken = 0;
  for (int call = 0; call < 14; ++call) {
    for (std::size_t i = 0; i < n; ++i) {
      if (g.fixed[i]) {
        g.sleep_state[i] = 1.0;
        continue;
      }
      const bool was_asleep = g.sleep_state[i] > 0.0;
      const int phase = static_cast<int>((i * 7 + call * 3) % 11);
      if (!was_asleep && phase < 3 && call - woke[i] > 1) {  // falls asleep: stops where it is
        g.sleep_state[i] = 1.0;
      } else if (was_asleep && phase == 5) {  // wakes: at rest this call, moves from the next
        g.sleep_state[i] = 0.0;
        woke[i] = call;
        ++woken;
      } else if (!was_asleep && call > woke[i]) {  // awake: moves
        g.vx[i] = 0.2 * std::sin(0.7 * i + call);
        g.vz[i] = 0.05 * std::cos(1.3 * i + call);
        g.z[i] += 1e-3 * g.vz[i];
        g.x[i] += 1e-3 * g.vx[i];
      }
      if (g.sleep_state[i] > 0.0 || woke[i] == call) g.vx[i] = g.vy[i] = g.vz[i] = 0.0;
      asleep_calls += g.sleep_state[i] > 0.0;
    }
    sed::Grains a = g, c = g, e = g;
    e.sleep_state.clear();
    e.sleep_clock.clear();
    a.clear_loads(), c.clear_loads(), e.clear_loads();
    frozen.add(a, 0.1 * call);
    two.add(c, 0.1 * call);
    every.add(e, 0.1 * call);
    REQUIRE(a.drag_k == c.drag_k);
    REQUIRE(a.fx == c.fx);
    for (std::size_t i = 0; i < n; ++i) {  // the fluids differ by rounding after the first update
      REQUIRE(a.drag_k[i] == Approx(e.drag_k[i]).epsilon(1e-9));
      if (g.sleep_state[i] == 0.0) REQUIRE(a.fx[i] == Approx(e.fx[i]).epsilon(1e-9).margin(1e-12));
    }
    const auto sa = frozen.state(), sc = two.state(), se = every.state();
    REQUIRE(sa.sum_volume == sc.sum_volume);
    REQUIRE(sa.frozen_volume == sc.frozen_volume);
    for (std::size_t q = 0; q < sa.sum_volume.size(); ++q) {
      REQUIRE(sa.sum_volume[q] == Approx(se.sum_volume[q]).epsilon(1e-12).margin(1e-12));
      REQUIRE(sa.sum_conductance[q] == Approx(se.sum_conductance[q]).epsilon(1e-12).margin(1e-12));
      REQUIRE(sa.sum_conductance_velocity[q] == Approx(se.sum_conductance_velocity[q]).epsilon(1e-12).margin(1e-12));
      REQUIRE(frozen.phi()[q] == Approx(every.phi()[q]).epsilon(1e-12).margin(1e-15));
      REQUIRE(frozen.conductance()[q] == Approx(every.conductance()[q]).epsilon(1e-12).margin(1e-15));
      REQUIRE(frozen.grain_velocity()[q] == Approx(every.grain_velocity()[q]).epsilon(1e-9).margin(1e-15));
    }
    REQUIRE(frozen.phi() == two.phi());
    REQUIRE(frozen.u() == two.u());
    for (std::size_t k = 0; k < frozen.u().size(); ++k) REQUIRE(frozen.u()[k] == Approx(every.u()[k]).epsilon(1e-9).margin(1e-12));
  }
  CHECK(asleep_calls > 3 * n);  // the test exercised sleeping, waking and new windows
  CHECK(woken > n / 4);
  CHECK(frozen.updates() >= 4);
  // A restored fluid continues with the same frozen sums, bit for bit.
  sed::fluid::CoupledFluid copy(f, bed.domain.area());
  copy.restore(frozen.state());
  for (int call = 14; call < 17; ++call) {
    sed::Grains a = g, c = g;
    frozen.add(a, 0.1 * call);
    copy.add(c, 0.1 * call);
    REQUIRE(frozen.state().sum_volume == copy.state().sum_volume);
    REQUIRE(frozen.state().sum_conductance == copy.state().sum_conductance);
    REQUIRE(frozen.u() == copy.u());
  }
}
