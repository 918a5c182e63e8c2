// The Verlet list equals brute force (periodic images included), keeps contact history through
// rebuilds, refreshes of the moved grains and periodic wrapping, and costs nothing for empty height.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <set>
#include <tuple>
#include <vector>

#include "catch_compat.hpp"
#include "libsed/neighbours.hpp"
#include "libsed/simulation.hpp"
#include "libsed/bed.hpp"
#include "libsed/error.hpp"
#include "libsed/rng.hpp"

using Key = std::tuple<int, int, int, int>;  // lower index, higher index, shift x, shift y (lower -> higher)

namespace {

sed::Grains random_grains(std::size_t n, const sed::DomainOptions& dom, std::uint64_t seed, double zmax) {
  sed::Rng rng(seed);
  sed::Grains g;
  for (std::size_t i = 0; i < n; ++i)
    g.add(rng.uniform(0, dom.length_x), rng.uniform(0, dom.width_y), rng.uniform(0, zmax), rng.uniform(0.5, 1.5),
          rng.uniform() < 0.1);
  return g;
}

std::set<Key> listed(const sed::NeighbourList& L) {
  std::set<Key> s;
  for (std::size_t p = 0; p < L.size(); ++p) {
    if (L.offset_x[p] == sed::NeighbourList::free_slot_offset) continue;  // a free slot (refresh)
    const int i = L.pair_i[p], j = L.pair_j[p];
    const bool fwd = i < j;
    const Key k{std::min(i, j), std::max(i, j), fwd ? L.shift_x[p] : -L.shift_x[p], fwd ? L.shift_y[p] : -L.shift_y[p]};
    REQUIRE(s.count(k) == 0);  // each contact listed once
    s.insert(k);
  }
  return s;
}

std::set<Key> brute_force(const sed::Grains& g, const sed::DomainOptions& dom, double skin) {
  std::set<Key> s;
  for (int i = 0; i < (int)g.size(); ++i)
    for (int j = i + 1; j < (int)g.size(); ++j) {
      if (g.fixed[i] && g.fixed[j]) continue;
      for (int sx = -4; sx <= 4; ++sx)
        for (int sy = -4; sy <= 4; ++sy) {
          const double dx = g.x[j] + sx * dom.length_x - g.x[i], dy = g.y[j] + sy * dom.width_y - g.y[i],
                       dz = g.z[j] - g.z[i];
          const double reach = 0.5 * (g.diameter[i] + g.diameter[j]) + skin;
          if (dx * dx + dy * dy + dz * dz < reach * reach) s.insert(Key{i, j, sx, sy});
        }
    }
  return s;
}

// The paper's kind of box: L_x long, 1 d wide, 10 d tall.
sed::DomainOptions narrow_box(double length) {
  sed::DomainOptions dom;
  dom.length_x = length;
  dom.width_y = 1.0;
  dom.height_z = 10;
  return dom;
}

}  // namespace

TEST_CASE("neighbour list equals brute force on random polydisperse configurations", "[neighbours]") {
  for (double width : {1.0, 2.5, 9.0}) {
    for (double length : {3.0, 13.0, 40.0}) {
      sed::DomainOptions dom;
      dom.length_x = length;
      dom.width_y = width;
      dom.height_z = 10;
      for (int threads : {1, 2}) {
        auto g = random_grains(static_cast<std::size_t>(length * width * 2), dom, 7, 6.0);
        sed::NeighbourList L(0.3);
        L.build(g, dom, 16, threads);
        INFO("L_x " << length << " W_y " << width << " strips " << L.strips() << " threads " << threads);
        CHECK(listed(L) == brute_force(g, dom, 0.3));
      }
    }
  }
}

TEST_CASE("the list, its order and its carried history are the same for any thread count", "[neighbours][determinism]") {
  const sed::DomainOptions dom = narrow_box(60);
  auto g = random_grains(120, dom, 11, 6.0);
  std::vector<sed::NeighbourList> lists(4, sed::NeighbourList(0.3));
  for (int t = 1; t <= 4; ++t) {
    sed::Grains a = g;
    auto& L = lists[t - 1];
    L.build(a, dom, 16, t);
    for (std::size_t p = 0; p < L.size(); ++p) L.hist_tx[p] = 1.0 + p;  // a history to carry
    for (std::size_t i = 0; i < a.size(); ++i) a.x[i] += 0.05 * std::sin(1.0 * i);
    L.build(a, dom, 16, t);
  }
  REQUIRE(lists[0].strips() > 2);
  for (int t = 2; t <= 4; ++t) {
    INFO("threads " << t);
    const auto &A = lists[0], &B = lists[t - 1];
    CHECK(A.pair_i == B.pair_i);
    CHECK(A.pair_j == B.pair_j);
    CHECK(A.shift_x == B.shift_x);
    CHECK(A.shift_y == B.shift_y);
    CHECK(A.strip_begin == B.strip_begin);
    CHECK(A.hist_tx == B.hist_tx);
  }
}

TEST_CASE("a grain wider than the box is never in contact with its own image", "[neighbours]") {
  sed::DomainOptions dom;
  dom.length_x = 10;
  dom.width_y = 1.0;
  sed::Grains g;
  g.add(5, 0.5, 2, 1.2);
  sed::NeighbourList L(0.3);
  L.build(g, dom);
  CHECK(L.size() == 0);
  // ... but two grains in a 1 d wide box touch through several images, each listed on its own.
  g.add(5.9, 0.5, 2, 1.2);
  L.build(g, dom);
  std::set<int> shifts_y;
  for (std::size_t p = 0; p < L.size(); ++p) shifts_y.insert(L.shift_y[p] * (L.pair_i[p] < L.pair_j[p] ? 1 : -1));
  CHECK(shifts_y == std::set<int>{-1, 0, 1});
}

TEST_CASE("contact history survives rebuilds, periodic wrapping and changes of ownership", "[neighbours]") {
  const sed::DomainOptions dom = narrow_box(24);
  auto g = random_grains(60, dom, 3, 4.0);
  sed::NeighbourList L(0.3);
  L.build(g, dom);
  REQUIRE(L.strips() >= 4);
  auto key_of = [&](std::size_t p) {
    const int i = L.pair_i[p], j = L.pair_j[p];
    const bool f = i < j;
    return Key{std::min(i, j), std::max(i, j), f ? L.shift_x[p] : -L.shift_x[p], f ? L.shift_y[p] : -L.shift_y[p]};
  };
  auto tag = [](const Key& k, bool with_shift) {
    return 1.0 + std::get<0>(k) * 1e-2 + std::get<1>(k) * 1e-5 +
           (with_shift ? std::get<2>(k) * 0.1 + std::get<3>(k) * 0.3 : 0.0);
  };
  // History tagged with the canonical key. The tangential spring follows the pair's orientation
  // (swapping i and j flips n and the relative velocity); the rolling spring R* (w_i - w_j) x n
  // does not change sign.
  auto sign = [&](std::size_t p) { return L.pair_i[p] < L.pair_j[p] ? 1.0 : -1.0; };
  for (std::size_t p = 0; p < L.size(); ++p) {
    L.hist_tx[p] = sign(p) * tag(key_of(p), true);
    L.hist_rz[p] = -tag(key_of(p), true);
  }
  const std::size_t tagged = L.size();

  // Between rebuilds positions are unwrapped, so any motion must be one that could happen
  // continuously: here, translations of the whole packing.
  SECTION("moving grains by whole box lengths: same contacts, same images, same history") {
    for (std::size_t i = 0; i < g.size(); ++i) {
      g.x[i] += 2 * dom.length_x;
      g.y[i] -= 3 * dom.width_y;
    }
    L.build(g, dom);
    REQUIRE(L.size() == tagged);
    for (std::size_t p = 0; p < L.size(); ++p) {
      CHECK(L.hist_tx[p] == Approx(sign(p) * tag(key_of(p), true)).epsilon(1e-14));
      CHECK(L.hist_rz[p] == Approx(-tag(key_of(p), true)).epsilon(1e-14));
    }
  }
  SECTION("a translation by (6, 0.5) d: wrapping shifts change and ownership moves between strips") {
    std::vector<int> wrapped(g.size()), wrapped_y(g.size());
    for (std::size_t i = 0; i < g.size(); ++i) {
      wrapped[i] = g.x[i] + 6.0 >= dom.length_x ? 1 : 0;
      wrapped_y[i] = g.y[i] + 0.5 >= dom.width_y ? 1 : 0;
      g.x[i] += 6.0;
      g.y[i] += 0.5;
    }
    L.build(g, dom);
    std::size_t found = 0;
    for (std::size_t p = 0; p < L.size(); ++p) {
      if (L.hist_tx[p] == 0) continue;
      ++found;
      auto k = key_of(p);
      // The same image before the move had shift (new shift - wraps of the higher + wraps of the lower).
      std::get<2>(k) -= wrapped[std::get<1>(k)] - wrapped[std::get<0>(k)];
      std::get<3>(k) -= wrapped_y[std::get<1>(k)] - wrapped_y[std::get<0>(k)];
      CHECK(L.hist_tx[p] == Approx(sign(p) * tag(k, true)).epsilon(1e-14));
      CHECK(L.hist_rz[p] == Approx(-tag(k, true)).epsilon(1e-14));
    }
    CHECK(found == tagged);
  }
}

TEST_CASE("tall sparse domains cost no memory for empty height", "[neighbours]") {
  sed::DomainOptions dom;
  dom.length_x = 100;
  dom.width_y = 1;
  dom.height_z = 20;
  auto g = random_grains(300, dom, 5, 10.0);
  sed::NeighbourList a(0.3);
  a.build(g, dom);
  dom.height_z = 1e7;
  g.z[0] = 5e6;  // one grain far above the bed
  sed::NeighbourList b(0.3);
  b.build(g, dom);
  CHECK(b.memory_bytes() <= a.memory_bytes() * 1.1);
}

TEST_CASE("during a sheared run the list never misses a contact", "[neighbours]") {
  // Brute force over all images after each block of steps: every touching pair must be listed
  // (the skin criterion is what guarantees it between rebuilds and refreshes).
  for (const char* rebuild : {"moved", "all"}) {
    INFO("neighbour_rebuild = " << rebuild);
    sed::SimulationOptions o;
    o.domain.length_x = 16;
    o.domain.width_y = 1;
    o.domain.height_z = 40;
    o.domain.bottom = "flat";
    o.neighbour_rebuild = rebuild;
    sed::Rng rng(21);
    sed::Grains g;
    for (int k = 0; k < 120; ++k)
      g.add((k % 12 + 0.5) * 16.0 / 12 + rng.uniform(-0.05, 0.05), rng.uniform(0, 1), 0.7 + 1.25 * (k / 12),
            rng.uniform(0.8, 1.2));
    sed::Simulation sim(o, g);
    sim.add_force_term(std::make_shared<sed::HorizontalBodyForce>(4.0, 0.8));
    std::size_t checked = 0;
    for (int block = 0; block < 20; ++block) {
      sim.step(150);
      sed::Grains s = sim.grains();
      const auto listed_pairs = listed(sim.neighbours());
      const double Lx = o.domain.length_x, Wy = o.domain.width_y;
      for (int i = 0; i < (int)s.size(); ++i)
        for (int j = i + 1; j < (int)s.size(); ++j)
          for (int sx = -2; sx <= 2; ++sx)
            for (int sy = -3; sy <= 3; ++sy) {
              const double dx = s.x[j] + sx * Lx - s.x[i], dy = s.y[j] + sy * Wy - s.y[i], dz = s.z[j] - s.z[i];
              const double rs = 0.5 * (s.diameter[i] + s.diameter[j]);
              if (dx * dx + dy * dy + dz * dz >= rs * rs) continue;
              ++checked;
              // Positions are unwrapped between rebuilds: compare shifts relative to the list's frame.
              CHECK(listed_pairs.count(Key{i, j, sx, sy}) == 1);
            }
    }
    CHECK(checked > 100);
    CHECK(sim.neighbours().builds() + sim.neighbours().refreshes() > 2);
    // (here the whole packing shears: more than 1/8 of the grains move at once, and "moved"
    // rebuilds the whole list too)
    if (std::string(rebuild) == "all") CHECK(sim.neighbours().refreshes() == 0);
  }
}

TEST_CASE("a refresh lists exactly the pairs whose references are within reach, history carried", "[neighbours]") {
  // Rounds of random moves (some grains beyond skin/2, some across the periodic sides), each
  // followed by a refresh of the grains that moved (or that moved half as far): the list must be
  // the brute-force list of the reference positions, each contact once, and every pair that was
  // listed before keeps its history through the wrap of its grains.
  const double skin = 0.3;
  for (double width : {1.0, 2.5, 9.0}) {
    for (double length : {3.0, 13.0, 40.0}) {
      for (double spare : {0.0, 0.1, 1.0}) {
        sed::DomainOptions dom;
        dom.length_x = length;
        dom.width_y = width;
        dom.height_z = 10;
        auto g = random_grains(static_cast<std::size_t>(length * width * 2), dom, 9, 6.0);
        sed::NeighbourList L(skin);
        L.build(g, dom, 16, 1, spare);
        INFO("L_x " << length << " W_y " << width << " spare " << spare << " strips " << L.strips());
        auto key_of = [&](std::size_t p) {
          const int i = L.pair_i[p], j = L.pair_j[p];
          const bool f = i < j;
          return Key{std::min(i, j), std::max(i, j), f ? L.shift_x[p] : -L.shift_x[p], f ? L.shift_y[p] : -L.shift_y[p]};
        };
        auto tag = [](const Key& k) {
          return 1.0 + std::get<0>(k) * 1e-2 + std::get<1>(k) * 1e-5 + std::get<2>(k) * 0.1 + std::get<3>(k) * 0.3;
        };
        auto live = [&](std::size_t p) { return L.offset_x[p] != sed::NeighbourList::free_slot_offset; };
        sed::Rng rng(17);
        std::size_t refreshed = 0;
        for (int round = 0; round < 8; ++round) {
          std::set<Key> before;
          for (std::size_t p = 0; p < L.size(); ++p) {
            if (!live(p)) continue;
            const Key k = key_of(p);
            before.insert(k);
            L.hist_tx[p] = (L.pair_i[p] < L.pair_j[p] ? 1.0 : -1.0) * tag(k);
            L.hist_rz[p] = -tag(k);
          }
          for (std::size_t i = 0; i < g.size(); ++i) {
            if (g.fixed[i] || rng.uniform() > 0.3) continue;
            const double step = rng.uniform() < 0.5 ? 0.1 : 1.5;  // within skin/2, or far beyond
            g.x[i] += step * rng.uniform(-1, 1);
            g.y[i] += step * rng.uniform(-1, 1);
            g.z[i] += 0.3 * step * rng.uniform(-1, 1);
          }
          const auto moved = L.moved(g, round % 2 ? 0.5 : 1.0);
          refreshed += moved.size();
          const sed::Grains unwrapped = g;
          L.refresh(g, moved);
          // Wraps of the refresh (moved grains only), in box lengths.
          std::vector<int> wx(g.size()), wy(g.size());
          for (std::size_t i = 0; i < g.size(); ++i) {
            wx[i] = static_cast<int>(std::lround((unwrapped.x[i] - g.x[i]) / length));
            wy[i] = static_cast<int>(std::lround((unwrapped.y[i] - g.y[i]) / width));
            if (wx[i] != 0 || wy[i] != 0) CHECK(std::binary_search(moved.begin(), moved.end(), (std::int32_t)i));
          }
          sed::Grains reference = g;
          reference.x = L.reference_x();
          reference.y = L.reference_y();
          reference.z = L.reference_z();
          REQUIRE(listed(L) == brute_force(reference, dom, skin));
          CHECK(L.pairs() == listed(L).size());
          // The pair loops read each slot's offset through its shift: the same value, free slots
          // (offset 1e100: never touching) included.
          std::size_t mismatched = 0;
          for (std::size_t p = 0; p < L.size(); ++p)
            mismatched += L.offset_table_x()[L.shift_x[p]] != L.offset_x[p] ||
                          L.offset_table_y()[L.shift_y[p]] != L.offset_y[p];
          CHECK(mismatched == 0);
          std::size_t carried = 0;
          for (std::size_t p = 0; p < L.size(); ++p) {
            if (!live(p)) continue;
            Key k = key_of(p);
            std::get<2>(k) -= wx[std::get<1>(k)] - wx[std::get<0>(k)];  // the same image before the wrap
            std::get<3>(k) -= wy[std::get<1>(k)] - wy[std::get<0>(k)];
            const double sign = L.pair_i[p] < L.pair_j[p] ? 1.0 : -1.0;
            if (before.count(k)) {
              ++carried;
              CHECK(L.hist_tx[p] == Approx(sign * tag(k)).epsilon(1e-14));
              CHECK(L.hist_rz[p] == Approx(-tag(k)).epsilon(1e-14));
            } else {
              CHECK(L.hist_tx[p] == 0.0);
            }
          }
          CHECK(carried > 0);
        }
        CHECK(refreshed > 0);
        CHECK(L.builds() == 1);
      }
    }
  }
}

TEST_CASE("searching only the moved grains gives the contacts and forces of whole rebuilds", "[neighbours]") {
  // A sheared bed with grains thrown through the air: the fast ones are searched again many times
  // between full rebuilds. The trajectories agree with whole rebuilds to rounding (the pairs are
  // summed in another order), which they would not if a contact or its springs were lost.
  sed::BedOptions b;
  b.domain.length_x = 30;
  b.domain.height_z = 50;
  b.thickness = 4;
  b.max_time = 3;
  const auto bed = sed::prepare_bed(b);
  auto run = [&](const char* rebuild, int threads) {
    sed::SimulationOptions o;
    o.domain = bed.domain;
    o.neighbour_rebuild = rebuild;
    o.threads = threads;
    sed::Grains g = bed.grains;
    for (std::size_t i = 0; i < g.size(); i += 23)
      if (!g.fixed[i] && g.z[i] > bed.surface_height - 1.0) g.vx[i] = 6.0, g.vz[i] = 3.0;  // thrown
    sed::Simulation sim(o, g);
    sim.add_force_term(std::make_shared<sed::HorizontalBodyForce>(bed.surface_height - 1.5, 0.3));
    sim.step(600);
    return std::make_tuple(sim.grains(), sim.neighbours().builds(), sim.neighbours().refreshes(),
                           sim.neighbours().active_contacts());
  };
  const auto [all, all_builds, all_refreshes, all_contacts] = run("all", 1);
  const auto [moved, moved_builds, moved_refreshes, moved_contacts] = run("moved", 1);
  CHECK(all_refreshes == 0);
  CHECK(moved_refreshes > 10);
  CHECK(moved_builds < all_builds);
  CHECK(moved_contacts == all_contacts);
  double dx = 0, dv = 0, v = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const double Lx = b.domain.length_x;
    const double ddx = all.x[i] - moved.x[i];
    dx = std::max(dx, std::abs(ddx - Lx * std::round(ddx / Lx)) + std::abs(all.z[i] - moved.z[i]));
    dv = std::max(dv, std::abs(all.vx[i] - moved.vx[i]) + std::abs(all.vz[i] - moved.vz[i]) +
                          std::abs(all.wy[i] - moved.wy[i]));
    v = std::max(v, std::abs(all.vx[i]));
  }
  CHECK(v > 1.0);
  CHECK(dx < 1e-9);
  CHECK(dv < 1e-7);
  // The refreshed list, like the built one, does not depend on the thread count.
  const auto [two, two_builds, two_refreshes, two_contacts] = run("moved", 2);
  CHECK(two_refreshes == moved_refreshes);
  CHECK(std::memcmp(two.x.data(), moved.x.data(), moved.x.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(two.vz.data(), moved.vz.data(), moved.vz.size() * sizeof(double)) == 0);
}

TEST_CASE("neighbour_rebuild is validated with the parameter's name and choices", "[neighbours]") {
  sed::SimulationOptions o;
  o.neighbour_rebuild = "some";
  try {
    o.validate(1.0, 1.0);
    FAIL("no error");
  } catch (const sed::ParameterError& e) {
    const std::string m = e.what();
    CHECK(m.find("neighbour_rebuild") != std::string::npos);
    CHECK(m.find("'some'") != std::string::npos);
    CHECK(m.find("moved") != std::string::npos);
    CHECK(m.find("all") != std::string::npos);
  }
}
