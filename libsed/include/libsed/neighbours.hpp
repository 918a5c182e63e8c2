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
  void build(Grains& grains, const DomainOptions& domain, int max_strips = 16, int threads = 1);
  // The rebuild criterion (a grain moved more than skin/2 since the last build) is evaluated by
  // Simulation inside its drift pass, against reference_x/y/z below.

  double skin() const { return skin_; }
  std::size_t size() const { return pair_i.size(); }
  int strips() const { return static_cast<int>(strip_begin.size()) - 1; }
  std::size_t builds() const { return builds_; }
  /// Positions at the last build (the reference of the displacement criterion).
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
  double skin_;
  std::size_t builds_ = 0;
  Array<double> x0_, y0_, z0_;  // positions at the last build
  // scratch for the column grid
  Array<std::int32_t> column_start_, sorted_;
  Array<double> sorted_z_;
  Array<int> wrap_x_, wrap_y_;
};

}  // namespace sed
