// The Verlet list equals brute force (periodic images included), keeps contact history through
// rebuilds and periodic wrapping, and costs nothing for empty height.
#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <vector>

#include "catch_compat.hpp"
#include "libsed/neighbours.hpp"
#include "libsed/simulation.hpp"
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
  // (the skin criterion is what guarantees it between rebuilds).
  sed::SimulationOptions o;
  o.domain.length_x = 16;
  o.domain.width_y = 1;
  o.domain.height_z = 40;
  o.domain.bottom = "flat";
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
  CHECK(sim.neighbours().builds() > 2);
}
