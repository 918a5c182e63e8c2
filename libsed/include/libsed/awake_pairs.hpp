#pragma once
// With grain sleeping, the listed pairs that can need contact work: those with at least one awake
// grain (sleep state 0). A pair of two sleeping or fixed grains has no loads to evaluate (nothing
// moves there, its springs keep their state), yet the touching test used to read every listed
// pair: in a developed paper-water bed about half of the grains sleep and most listed pairs lie
// between two of them.
//
// The candidates are kept block by block of each ownership strip's slots (kBlockSlots slots a
// block), in slot order, with copies of their grains and image shifts, so that the touching test
// streams them contiguously. Only a few grains fall asleep or wake in a step (about 5 of 14848 in
// developed paper-water at Shields 0.3): update() looks at the pairs of those alone, through a
// grain -> slots index, and rebuilds only the blocks whose candidates changed. rebuild() redoes
// everything after the list was built or refreshed (its slots renumbered).
//
// The touching pairs found from the candidates are exactly those found from every slot, in the
// same order: results are the same bits.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "libsed/array.hpp"
#include "libsed/neighbours.hpp"

namespace sed {

class AwakePairs {
 public:
  /// Slots per block: small enough that a wake or a fall rebuilds little, large enough that the
  /// touching test's vector loop runs long.
  static constexpr std::size_t kBlockSlots = 256;

  /// Everything from `list` and the grains' sleep states (Grains::sleep_state, one per grain).
  void rebuild(const NeighbourList& list, const double* sleep_state, std::size_t grains);
  /// The candidates brought up to date with the sleep states. The list must be the one of the last
  /// rebuild() (current() says so); returns the number of grains whose awake state changed.
  std::size_t update(const NeighbourList& list, const double* sleep_state);
  /// Whether `list` is still the one of the last rebuild() for `grains` grains (no build or refresh
  /// since).
  bool current(const NeighbourList& list, std::size_t grains) const;

  /// Blocks of strip s: [strip_block[s], strip_block[s + 1]).
  const std::vector<std::size_t>& strip_block() const { return strip_block_; }
  /// Block b's candidates are at [block_slot[b], block_slot[b] + block_count[b]) of the arrays below.
  const std::vector<std::size_t>& block_slot() const { return block_slot_; }
  const std::vector<std::size_t>& block_count() const { return block_count_; }
  /// Per candidate: its slot in the list, its grains and its image shifts (NeighbourList::shift_x/y).
  const Array<std::int32_t>& slot() const { return slot_; }
  const Array<std::int32_t>& grain_i() const { return grain_i_; }
  const Array<std::int32_t>& grain_j() const { return grain_j_; }
  const Array<std::int8_t>& shift_x() const { return shift_x_; }
  const Array<std::int8_t>& shift_y() const { return shift_y_; }
  /// Candidates in all (for tests and diagnostics).
  std::size_t size() const;

 private:
  void fill_block(const NeighbourList& list, std::size_t b);
  std::size_t block_of(std::size_t slot) const;

  std::size_t builds_ = 0, refreshes_ = 0, slots_ = 0, grains_ = 0;
  bool valid_ = false;
  Array<std::uint8_t> grain_awake_, pair_active_;  // per grain: state 0; per slot: an awake grain
  Array<std::int32_t> grain_first_, grain_slots_;  // grain -> its slots: [grain_first_[g], grain_first_[g + 1])
  std::vector<std::size_t> strip_begin_;  // the list's, at the last rebuild()
  std::vector<std::size_t> strip_block_, block_slot_, block_end_, block_count_;
  std::vector<std::uint8_t> block_dirty_;
  std::vector<std::size_t> dirty_;
  Array<std::int32_t> slot_, grain_i_, grain_j_;
  Array<std::int8_t> shift_x_, shift_y_;
};

}  // namespace sed
