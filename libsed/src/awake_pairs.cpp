#include "libsed/awake_pairs.hpp"

#include <algorithm>

namespace sed {

namespace {
inline std::uint8_t is_awake(double state) { return state > 0.0 ? 0 : 1; }
}  // namespace

bool AwakePairs::current(const NeighbourList& list, std::size_t grains) const {
  return valid_ && builds_ == list.builds() && refreshes_ == list.refreshes() && slots_ == list.size() &&
         grains_ == grains;
}

std::size_t AwakePairs::size() const {
  std::size_t n = 0;
  for (std::size_t c : block_count_) n += c;
  return n;
}

std::size_t AwakePairs::block_of(std::size_t slot) const {
  // the strip holding the slot (few strips), then the block inside it
  const auto& sb = strip_begin_;
  const std::size_t s = static_cast<std::size_t>(std::upper_bound(sb.begin(), sb.end(), slot) - sb.begin()) - 1;
  return strip_block_[s] + (slot - sb[s]) / kBlockSlots;
}

void AwakePairs::fill_block(const NeighbourList& list, std::size_t b) {
  const std::uint8_t* active = pair_active_.data();
  const std::int32_t *pi = list.pair_i.data(), *pj = list.pair_j.data();
  const std::int8_t *sx = list.shift_x.data(), *sy = list.shift_y.data();
  std::size_t q = block_slot_[b];
  for (std::size_t p = block_slot_[b]; p < block_end_[b]; ++p) {
    slot_[q] = static_cast<std::int32_t>(p);
    grain_i_[q] = pi[p];
    grain_j_[q] = pj[p];
    shift_x_[q] = sx[p];
    shift_y_[q] = sy[p];
    q += active[p];
  }
  block_count_[b] = q - block_slot_[b];
}

void AwakePairs::rebuild(const NeighbourList& list, const double* sleep, std::size_t grains) {
  valid_ = false;  // until everything below is built
  const std::size_t np = list.size();
  const int ns = list.strips();
  builds_ = list.builds(), refreshes_ = list.refreshes(), slots_ = np, grains_ = grains;
  strip_begin_.assign(list.strip_begin.begin(), list.strip_begin.end());
  grain_awake_.resize(grains);
  for (std::size_t g = 0; g < grains; ++g) grain_awake_[g] = is_awake(sleep[g]);
  const std::int32_t *pi = list.pair_i.data(), *pj = list.pair_j.data();
  const std::int8_t* sx = list.shift_x.data();
  pair_active_.resize(np);
  // grain -> slots (a counting sort of both grains of every listed pair; free slots have none)
  grain_first_.assign(grains + 1, 0);
  for (std::size_t p = 0; p < np; ++p) {
    const bool listed = sx[p] != NeighbourList::free_slot_shift;
    pair_active_[p] = listed ? (grain_awake_[pi[p]] | grain_awake_[pj[p]]) : 0;
    if (!listed) continue;
    ++grain_first_[pi[p] + 1];
    ++grain_first_[pj[p] + 1];
  }
  for (std::size_t g = 0; g < grains; ++g) grain_first_[g + 1] += grain_first_[g];
  grain_slots_.resize(grain_first_[grains]);
  {
    Array<std::int32_t> fill(grain_first_.begin(), grain_first_.end() - 1);
    for (std::size_t p = 0; p < np; ++p) {
      if (sx[p] == NeighbourList::free_slot_shift) continue;
      grain_slots_[fill[pi[p]]++] = static_cast<std::int32_t>(p);
      grain_slots_[fill[pj[p]]++] = static_cast<std::int32_t>(p);
    }
  }
  // blocks of each strip
  strip_block_.assign(1, 0);
  block_slot_.clear(), block_end_.clear();
  for (int s = 0; s < ns; ++s) {
    for (std::size_t p = list.strip_begin[s]; p < list.strip_begin[s + 1]; p += kBlockSlots) {
      block_slot_.push_back(p);
      block_end_.push_back(std::min(p + kBlockSlots, list.strip_begin[s + 1]));
    }
    strip_block_.push_back(block_slot_.size());
  }
  block_count_.assign(block_slot_.size(), 0);
  block_dirty_.assign(block_slot_.size(), 0);
  for (auto* a : {&slot_, &grain_i_, &grain_j_}) a->resize(np);
  shift_x_.resize(np), shift_y_.resize(np);
  for (std::size_t b = 0; b < block_slot_.size(); ++b) fill_block(list, b);
  valid_ = true;
}

std::size_t AwakePairs::update(const NeighbourList& list, const double* sleep) {
  const std::int32_t *pi = list.pair_i.data(), *pj = list.pair_j.data();
  std::uint8_t* awake = grain_awake_.data();
  std::size_t changed = 0;
  dirty_.clear();
  for (std::size_t g = 0; g < grains_; ++g) {
    const std::uint8_t now = is_awake(sleep[g]);
    if (now == awake[g]) continue;  // a few grains a step
    awake[g] = now;
    ++changed;
    for (std::int32_t k = grain_first_[g]; k < grain_first_[g + 1]; ++k) {
      const std::size_t p = static_cast<std::size_t>(grain_slots_[k]);
      const std::uint8_t active = awake[pi[p]] | awake[pj[p]];
      if (active == pair_active_[p]) continue;
      pair_active_[p] = active;
      const std::size_t b = block_of(p);
      if (!block_dirty_[b]) block_dirty_[b] = 1, dirty_.push_back(b);
    }
  }
  for (std::size_t b : dirty_) {
    fill_block(list, b);
    block_dirty_[b] = 0;
  }
  return changed;
}

}  // namespace sed
