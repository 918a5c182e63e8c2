#pragma once
// Neighbour search: a column grid (cells in x and y only, grains sorted by height inside each
// column, found by binary search), feeding a Verlet pair list with a skin. Memory and time scale
// with the number of grains, not with the empty height of the box (tall saltation domains).
//
// Periodic images: each pair stores the image shift (sx, sy) applied to j, so that
// r_j + (sx L_x, sy W_y, 0) is the image in contact. A grain may touch several images of another
// grain (W_y ~ d): each (j, shift) is a separate contact with its own history. A grain overlapping
// its own image (d_i > W_y) is NOT a contact: it is the same grain, and the pair is never listed.
//
// Ownership: the x axis is cut into an even number of strips (fixed by the box, never by the thread
// count), each strip at least one cutoff wide. A pair is stored once, by the grain whose strip is
// the left one (or the lower index within one strip), so a pair's grains lie in its owner's strip
// or the next. Accumulating strips 0,2,4.. in parallel, then 1,3,5.., needs no atomics and gives
// the same summation order for every thread count.
//
// Contact history (tangential and rolling springs) lives with the pairs and is carried over every
// rebuild, through periodic re-wrapping of positions and changes of ownership.
//
// Reference positions: pairs are listed from the positions each grain had when it was last
// searched (its reference), a pair when the references are closer than r_i + r_j + skin. While
// every grain stays within skin/2 of its own reference, a pair not listed cannot touch. refresh()
// searches again only the grains that moved further (in saltation, a few hundred fast grains of
// 15000): their references are renewed, their pairs replaced, every other pair kept.
#include <array>
#include <cstdint>
#include <vector>

#include "libsed/array.hpp"

#include "libsed/domain.hpp"
#include "libsed/grains.hpp"

namespace sed {

class NeighbourList {
 public:
  /// skin [d] > 0; the list is rebuilt when a grain has moved more than skin/2 since the last build.
  explicit NeighbourList(double skin = 0.3) : skin_(skin) {}

  /// Wraps positions into the box (x in [0, L_x), y in [0, W_y)), rebuilds the pairs, carries the
  /// history over. max_strips caps the number of ownership strips (even). threads (OpenMP) share
  /// the strips; the list is the same for any thread count.
  /// spare: free slots left at the end of each strip for refresh() to fill, as a fraction of the
  /// strip's pairs (0: none; refresh() then makes room by copying the list).
  void build(Grains& grains, const DomainOptions& domain, int max_strips = 16, int threads = 1, double spare = 0.0);
  // The rebuild criterion (a grain moved more than skin/2 since the last build) is evaluated by
  // Simulation inside its drift pass, against reference_x/y/z below.

  /// The grains that moved more than `fraction` skin/2 from their reference (ascending indices).
  std::vector<std::int32_t> moved(const Grains& grains, double fraction = 1.0) const;
  /// Searches again the grains `moved` (ascending, from moved()): wraps them into the box, renews
  /// their references, replaces their pairs (history carried over) and keeps every other pair in
  /// its slot. The pairs that left free their slots, which new pairs of the same strip take; a
  /// strip without room makes the list be copied with new spare slots. The same box as the last
  /// build(); the list is the same for any thread count.
  void refresh(Grains& grains, const std::vector<std::int32_t>& moved);
  /// A free slot holds no pair: its offset_x is this (no grain touches across 1e100 d), its
  /// shift_x is free_slot_shift (which the offset tables map to the same offset), and it has no
  /// history.
  static constexpr double free_slot_offset = 1e100;
  static constexpr std::int8_t free_slot_shift = 127;
  /// The offsets [d] of the image shifts, indexed by the shift itself (-128 to 127):
  /// offset_table_x()[shift_x[p]] == offset_x[p] for every slot, free ones included. The pair
  /// loops read these instead of offset_x/offset_y: two bytes a pair instead of two doubles.
  const double* offset_table_x() const { return offset_table_x_.data() + 128; }
  const double* offset_table_y() const { return offset_table_y_.data() + 128; }

  double skin() const { return skin_; }
  /// Slots of the pair arrays (pairs and free slots).
  std::size_t size() const { return pair_i.size(); }
  /// Pairs listed (slots less the free ones).
  std::size_t pairs() const;
  int strips() const { return static_cast<int>(strip_begin.size()) - 1; }
  std::size_t builds() const { return builds_; }
  /// Partial rebuilds (refresh) since construction, and the grains they searched.
  std::size_t refreshes() const { return refreshes_; }
  std::size_t refreshed_grains() const { return refreshed_grains_; }
  /// Each grain's position when it was last searched (the reference of the displacement criterion).
  const Array<double>& reference_x() const { return x0_; }
  const Array<double>& reference_y() const { return y0_; }
  const Array<double>& reference_z() const { return z0_; }
  /// Bytes held by the search structures (independent of H_z by construction).
  std::size_t memory_bytes() const;
  /// Number of pairs with an active contact history.
  std::size_t active_contacts() const;

  // Pair data (one entry per listed pair), grouped by strip: pairs of strip k are
  // [strip_begin[k], strip_begin[k+1]).
  Array<std::int32_t> pair_i, pair_j;
  Array<std::int8_t> shift_x, shift_y;
  Array<double> offset_x, offset_y;  ///< shift * box length [d]
  Array<double> hist_tx, hist_ty, hist_tz;  ///< tangential spring displacement [d]
  Array<double> hist_rx, hist_ry, hist_rz;  ///< rolling spring displacement [d]
  Array<std::size_t> strip_begin;

 private:
  // The column grid of the reference positions (grains sorted by height inside each column).
  void build_grid(const Grains& grains);
  // Calls emit(j, sx, sy) for every grain j (image shift sx, sy) whose reference lies within
  // r_i + r_j + skin of grain i's, j != i.
  template <class Emit>
  void search(const Grains& grains, std::int32_t i, Emit&& emit) const;

  double skin_;
  std::size_t builds_ = 0, refreshes_ = 0, refreshed_grains_ = 0;
  Array<double> x0_, y0_, z0_;  // references
  std::array<double, 256> offset_table_x_{}, offset_table_y_{};  // see offset_table_x(); set by build()
  // The geometry of the last build: box, column grid, ownership strips.
  double length_x_ = 0, width_y_ = 0, cutoff_ = 0, cell_x_ = 0, cell_y_ = 0, strip_width_ = 0;
  int ncx_ = 1, ncy_ = 1, kx_ = 1, ky_ = 1, strip_count_ = 1;
  struct Image {  // a column within reach along y of a column row, and its periodic image
    int cy, sy;
  };
  std::vector<Image> row_images_;  // per column row cy: 2 ky + 1 images, grouped by column
  Array<std::int32_t> column_start_, sorted_, strip_;
  Array<double> sorted_z_;
  Array<int> wrap_x_, wrap_y_;
  double spare_ = 0.0;
  std::vector<std::vector<std::size_t>> free_;  // per strip: its free slots (taken from the back)
  // Copies the list with `added[s]` appended to strip s, without the pairs of grains flagged in
  // `drop`, and with spare slots; returns where each strip's new pairs begin.
  std::vector<std::size_t> relayout(const std::vector<std::uint8_t>* drop,
                                    const std::vector<std::vector<std::array<std::int32_t, 4>>>& added);
};

}  // namespace sed
