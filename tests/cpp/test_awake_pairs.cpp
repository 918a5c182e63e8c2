// AwakePairs (the listed pairs with an awake grain, for the touching test with sleeping on) equals
// brute force over every slot, block by block in slot order, through rounds of grains falling
// asleep and waking, list refreshes and rebuilds.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "catch_compat.hpp"
#include "libsed/awake_pairs.hpp"
#include "libsed/neighbours.hpp"
#include "libsed/rng.hpp"

namespace {

struct Candidate {
  std::int32_t slot, i, j;
  std::int8_t sx, sy;
  bool operator==(const Candidate& o) const {
    return slot == o.slot && i == o.i && j == o.j && sx == o.sx && sy == o.sy;
  }
};

// What every slot of each strip says, in slot order: listed, with a grain in sleep state 0.
std::vector<std::vector<Candidate>> brute_force(const sed::NeighbourList& L, const std::vector<double>& state) {
  std::vector<std::vector<Candidate>> out(L.strips());
  for (int s = 0; s < L.strips(); ++s)
    for (std::size_t p = L.strip_begin[s]; p < L.strip_begin[s + 1]; ++p) {
      if (L.shift_x[p] == sed::NeighbourList::free_slot_shift) continue;
      const std::int32_t i = L.pair_i[p], j = L.pair_j[p];
      if (state[i] > 0.0 && state[j] > 0.0) continue;
      out[s].push_back({static_cast<std::int32_t>(p), i, j, L.shift_x[p], L.shift_y[p]});
    }
  return out;
}

std::vector<std::vector<Candidate>> kept(const sed::AwakePairs& a, int strips) {
  std::vector<std::vector<Candidate>> out(strips);
  for (int s = 0; s < strips; ++s)
    for (std::size_t b = a.strip_block()[s]; b < a.strip_block()[s + 1]; ++b)
      for (std::size_t q = a.block_slot()[b]; q < a.block_slot()[b] + a.block_count()[b]; ++q)
        out[s].push_back({a.slot()[q], a.grain_i()[q], a.grain_j()[q], a.shift_x()[q], a.shift_y()[q]});
  return out;
}

}  // namespace

TEST_CASE("the awake pairs are every listed pair with an awake grain, kept through wakes, falls and refreshes",
          "[sleep][neighbours]") {
  // boxes of one strip to 16; with and without spare slots; the longest with grains in its first
  // third only (strips without a slot)
  for (double length : {6.0, 40.0, 300.0})
  for (double spare : {0.0, 0.1}) {
    const double filled = length > 100.0 ? length / 3.0 : length;
    sed::DomainOptions dom;
    dom.length_x = length;
    dom.width_y = 1.0;
    dom.height_z = 12;
    sed::Rng rng(23);
    sed::Grains g;
    const std::size_t n = static_cast<std::size_t>(filled * 12);
    for (std::size_t i = 0; i < n; ++i)
      g.add(rng.uniform(0, filled), rng.uniform(0, 1.0), rng.uniform(0, 10.0), rng.uniform(0.8, 1.2),
            rng.uniform() < 0.1);
    sed::NeighbourList L(0.3);
    L.build(g, dom, 16, 1, spare);
    std::size_t empty_strips = 0;
    for (int s = 0; s < L.strips(); ++s) empty_strips += L.strip_begin[s] == L.strip_begin[s + 1];
    if (length > 100.0 && spare == 0.0) CHECK(empty_strips > 0);  // (spare slots give every strip some)
    INFO("L_x " << length << ", spare " << spare << ", " << empty_strips << " empty strips, " << L.strips()
                << " strips, " << L.size() << " slots");
    // States as the run has them: 0 awake, 1 asleep (fixed grains too), 2 woken this step (still
    // asleep for the pairs).
    std::vector<double> state(n);
    for (std::size_t i = 0; i < n; ++i) state[i] = g.fixed[i] ? 1.0 : (rng.uniform() < 0.6 ? 1.0 : 0.0);
    sed::AwakePairs a;
    CHECK_FALSE(a.current(L, n));
    a.rebuild(L, state.data(), n);
    REQUIRE(a.current(L, n));
    REQUIRE(kept(a, L.strips()) == brute_force(L, state));
    std::size_t changes = 0;
    for (int round = 0; round < 30; ++round) {
      // a few grains change (as in a step), sometimes many (a bed waking)
      const double share = round % 7 == 6 ? 0.5 : 0.02;
      std::size_t flipped = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (g.fixed[i] || rng.uniform() > share) continue;
        const double before = state[i];
        state[i] = before > 0.0 ? (rng.uniform() < 0.5 ? 0.0 : 2.0) : 1.0;
        flipped += (before > 0.0) != (state[i] > 0.0);
      }
      if (round % 5 == 4) {
        // the list moves on: a refresh of some moved grains renumbers slots, then a rebuild
        for (std::size_t i = 0; i < n; ++i)
          if (!g.fixed[i] && rng.uniform() < 0.1) g.x[i] = std::min(std::max(g.x[i] + rng.uniform(-1.0, 1.0), 0.0), filled);
        if (round % 10 == 4) L.refresh(g, L.moved(g));
        else L.build(g, dom, 16, 1, spare);
        CHECK_FALSE(a.current(L, n));
        a.rebuild(L, state.data(), n);
      } else {
        REQUIRE(a.current(L, n));
        CHECK(a.update(L, state.data()) == flipped);
        changes += flipped;
      }
      REQUIRE(kept(a, L.strips()) == brute_force(L, state));
    }
    CHECK(changes > 0);
    // every slot a candidate when every grain is awake, none when all sleep
    std::fill(state.begin(), state.end(), 0.0);
    a.update(L, state.data());
    CHECK(a.size() == L.pairs());
    std::fill(state.begin(), state.end(), 1.0);
    a.update(L, state.data());
    CHECK(a.size() == 0);
  }
}
