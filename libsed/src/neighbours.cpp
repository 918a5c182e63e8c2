#include "libsed/neighbours.hpp"

#include <algorithm>
#include <cmath>

#include "libsed/error.hpp"

namespace sed {

namespace {

inline int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Wraps v into [0, L) and returns the number of box lengths removed.
inline int wrap(double& v, double L) {
  int w = static_cast<int>(std::floor(v / L));
  v -= w * L;
  if (v >= L) {
    v -= L;
    ++w;
  }
  if (v < 0) {
    v += L;
    --w;
  }
  return w;
}

// Old contact history in canonical form (lower index first), grouped by the lower index.
struct CanonicalHistory {
  std::vector<std::size_t> start;
  std::vector<std::int32_t> other;
  std::vector<int> sx, sy;
  std::vector<double> h[6];
};

bool has_history(const NeighbourList& l, std::size_t p) {
  return l.hist_tx[p] != 0 || l.hist_ty[p] != 0 || l.hist_tz[p] != 0 || l.hist_rx[p] != 0 || l.hist_ry[p] != 0 ||
         l.hist_rz[p] != 0;
}

}  // namespace

std::size_t NeighbourList::pairs() const {
  std::size_t free = 0;
  for (const auto& f : free_) free += f.size();
  return size() - free;
}

std::size_t NeighbourList::active_contacts() const {
  std::size_t n = 0;
  for (std::size_t p = 0; p < size(); ++p) n += has_history(*this, p) ? 1 : 0;
  return n;
}

std::size_t NeighbourList::memory_bytes() const {
  return pair_i.capacity() * (2 * sizeof(std::int32_t) + 2 * sizeof(std::int8_t) + 8 * sizeof(double)) +
         (column_start_.capacity() + sorted_.capacity()) * sizeof(std::int32_t) +
         (sorted_z_.capacity() + x0_.capacity() * 3) * sizeof(double) + wrap_x_.capacity() * 2 * sizeof(int);
}

namespace {

// Whether grain i owns the pair (i, j): the pair is stored by the grain whose ownership strip is
// the left one of the two (strips wrap around), or by the lower index within one strip.
inline bool owns(const std::int32_t* strip, int strips, std::int32_t i, std::int32_t j) {
  const int si = strip[i], sj = strip[j];
  if (si == sj) return i < j;
  return sj == (si + 1) % strips;
}

// The history of the pairs `pairs` of l, in canonical form, shifts re-expressed for positions
// wrapped by (wrap_x, wrap_y) box lengths since the pairs were listed.
CanonicalHistory canonical_history(const NeighbourList& l, const std::vector<std::size_t>& pairs, std::size_t n,
                                   const int* wrap_x, const int* wrap_y) {
  CanonicalHistory old;
  old.start.assign(n + 1, 0);
  for (std::size_t p : pairs) old.start[std::min(l.pair_i[p], l.pair_j[p]) + 1]++;
  for (std::size_t i = 0; i < n; ++i) old.start[i + 1] += old.start[i];
  old.other.resize(pairs.size());
  old.sx.resize(pairs.size());
  old.sy.resize(pairs.size());
  for (auto& h : old.h) h.resize(pairs.size());
  std::vector<std::size_t> fill(old.start.begin(), old.start.end() - 1);
  for (std::size_t p : pairs) {
    const std::int32_t i = l.pair_i[p], j = l.pair_j[p];
    int sx = l.shift_x[p] + wrap_x[j] - wrap_x[i];
    int sy = l.shift_y[p] + wrap_y[j] - wrap_y[i];
    // Swapping i and j flips n, the relative velocity and so the tangential spring; the rolling
    // displacement R* (w_i - w_j) x n is unchanged.
    const double sign = i < j ? 1.0 : -1.0;
    if (i > j) sx = -sx, sy = -sy;
    const std::size_t q = fill[std::min(i, j)]++;
    old.other[q] = std::max(i, j);
    old.sx[q] = sx;
    old.sy[q] = sy;
    const double* src[6] = {&l.hist_tx[p], &l.hist_ty[p], &l.hist_tz[p], &l.hist_rx[p], &l.hist_ry[p], &l.hist_rz[p]};
    for (int c = 0; c < 6; ++c) old.h[c][q] = (c < 3 ? sign : 1.0) * *src[c];
  }
  return old;
}

// Slot p of l gets its offset and the history `old` holds for its pair (else zero).
void take_history(NeighbourList& l, const CanonicalHistory& old, std::size_t p, double Lx, double Wy) {
  Array<double>* hist[6] = {&l.hist_tx, &l.hist_ty, &l.hist_tz, &l.hist_rx, &l.hist_ry, &l.hist_rz};
  l.offset_x[p] = l.shift_x[p] * Lx;
  l.offset_y[p] = l.shift_y[p] * Wy;
  for (auto* h : hist) (*h)[p] = 0.0;
  const std::int32_t i = l.pair_i[p], j = l.pair_j[p];
  const std::int32_t a = std::min(i, j), b = std::max(i, j);
  const int sx = i < j ? l.shift_x[p] : -l.shift_x[p], sy = i < j ? l.shift_y[p] : -l.shift_y[p];
  for (std::size_t q = old.start[a]; q < old.start[a + 1]; ++q) {
    if (old.other[q] == b && old.sx[q] == sx && old.sy[q] == sy) {
      const double sign = i < j ? 1.0 : -1.0;
      for (int c = 0; c < 6; ++c) (*hist[c])[p] = (c < 3 ? sign : 1.0) * old.h[c][q];
      break;
    }
  }
}

// Slots [begin, end) of l take their history.
void carry_history(NeighbourList& l, const CanonicalHistory& old, std::size_t begin, std::size_t end, double Lx,
                   double Wy, int threads) {
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(static)
  for (std::size_t p = begin; p < end; ++p) take_history(l, old, p, Lx, Wy);
}

}  // namespace

void NeighbourList::build_grid(const Grains& g) {
  const std::size_t n = g.size();
  const std::size_t ncol = static_cast<std::size_t>(ncx_) * ncy_;
  std::vector<std::int32_t> col(n);
  column_start_.assign(ncol + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::min(ncx_ - 1, static_cast<int>(x0_[i] / cell_x_));
    const int cy = std::min(ncy_ - 1, static_cast<int>(y0_[i] / cell_y_));
    col[i] = cx * ncy_ + cy;
    column_start_[col[i] + 1]++;
  }
  for (std::size_t c = 0; c < ncol; ++c) column_start_[c + 1] += column_start_[c];
  sorted_.resize(n);
  {
    std::vector<std::int32_t> fill(column_start_.begin(), column_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted_[fill[col[i]]++] = static_cast<std::int32_t>(i);
  }
  const double* z0 = z0_.data();
  for (std::size_t c = 0; c < ncol; ++c)
    std::sort(sorted_.begin() + column_start_[c], sorted_.begin() + column_start_[c + 1],
              [&](std::int32_t a, std::int32_t b) { return z0[a] < z0[b] || (z0[a] == z0[b] && a < b); });
  sorted_z_.resize(n);
  for (std::size_t k = 0; k < n; ++k) sorted_z_[k] = z0[sorted_[k]];
}

template <class Emit>
void NeighbourList::search(const Grains& g, std::int32_t i, Emit&& emit) const {
  const double Lx = length_x_, Wy = width_y_, cutoff = cutoff_;
  const double *x0 = x0_.data(), *y0 = y0_.data(), *z0 = z0_.data(), *dia = g.diameter.data();
  const double xi = x0[i], yi = y0[i], zi = z0[i], ri = 0.5 * dia[i];
  const int cxi = std::min(ncx_ - 1, static_cast<int>(xi / cell_x_));
  const int cyi = std::min(ncy_ - 1, static_cast<int>(yi / cell_y_));
  const std::size_t row = static_cast<std::size_t>(2 * ky_ + 1);
  const Image* images = &row_images_[static_cast<std::size_t>(cyi) * row];
  for (int dcx = -kx_; dcx <= kx_; ++dcx) {
    const int ux = cxi + dcx, cx = ux - floor_div(ux, ncx_) * ncx_, sx = floor_div(ux, ncx_);
    const double dx_shift = sx * Lx - xi;
    for (std::size_t a = 0; a < row;) {
      std::size_t b = a + 1;
      while (b < row && images[b].cy == images[a].cy) ++b;
      const std::size_t c = static_cast<std::size_t>(cx) * ncy_ + images[a].cy;
      const auto first = sorted_z_.begin() + column_start_[c], last = sorted_z_.begin() + column_start_[c + 1];
      for (auto it = std::lower_bound(first, last, zi - cutoff); it != last && *it <= zi + cutoff; ++it) {
        const std::int32_t j = sorted_[it - sorted_z_.begin()];
        if (j == i || !emit.candidate(j)) continue;
        const double dx = x0[j] + dx_shift, dz = z0[j] - zi;
        const double reach = ri + 0.5 * dia[j] + skin_;
        const double left = reach * reach - dx * dx - dz * dz;
        if (left <= 0.0) continue;
        for (std::size_t m = a; m < b; ++m) {
          const int sy = images[m].sy;
          const double dy = y0[j] + sy * Wy - yi;
          if (dy * dy >= left) continue;
          emit(j, sx, sy);
        }
      }
      a = b;
    }
  }
}

void NeighbourList::build(Grains& g, const DomainOptions& dom, int max_strips, int threads, double spare) {
  check_range("skin", skin_, 0.0, 2.0, false, true, "d");
  check_range("neighbour list spare", spare, 0.0, 10.0, true, true, "of a strip's pairs");
  spare_ = spare;
  const std::size_t n = g.size();
  const double Lx = dom.length_x, Wy = dom.width_y;

  // 1. Wrap positions into the periodic box, remembering by how many lengths each grain moved;
  // they become every grain's reference.
  wrap_x_.assign(n, 0);
  wrap_y_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    wrap_x_[i] = wrap(g.x[i], Lx);
    wrap_y_[i] = wrap(g.y[i], Wy);
  }
  x0_ = g.x;
  y0_ = g.y;
  z0_ = g.z;

  // 2. The old history, shifts re-expressed for the wrapped positions, in canonical form.
  std::vector<std::size_t> active;
  for (std::size_t p = 0; p < pair_i.size(); ++p)
    if (has_history(*this, p)) active.push_back(p);
  const CanonicalHistory old = canonical_history(*this, active, n, wrap_x_.data(), wrap_y_.data());

  // 3. Column grid in x, y; grains sorted by height inside each column.
  double dmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) dmax = std::max(dmax, g.diameter[i]);
  const double cutoff = dmax + skin_;
  const int ncx = std::max(1, static_cast<int>(std::floor(Lx / cutoff)));
  const int ncy = std::max(1, static_cast<int>(std::floor(Wy / cutoff)));
  const double cell_x = Lx / ncx, cell_y = Wy / ncy;
  const int kx = static_cast<int>(std::ceil(cutoff / cell_x - 1e-12));
  const int ky = static_cast<int>(std::ceil(cutoff / cell_y - 1e-12));
  if (kx > 100 || ky > 100)
    throw ParameterError("domain: the box (" + detail::format_value(Lx) + " x " + detail::format_value(Wy) +
                         " d) is too narrow for grains of diameter " + detail::format_value(dmax) +
                         ": each periodic side must be at least (largest diameter + skin) / 100");
  length_x_ = Lx, width_y_ = Wy, cutoff_ = cutoff, cell_x_ = cell_x, cell_y_ = cell_y;
  for (int s = -128; s < 128; ++s) {  // the same products as offset_x = shift_x * Lx below
    const std::int8_t shift = static_cast<std::int8_t>(s);
    offset_table_x_[s + 128] = shift * Lx;
    offset_table_y_[s + 128] = shift * Wy;
  }
  offset_table_x_[free_slot_shift + 128] = free_slot_offset;  // |shift| <= kx + 1 <= 101 for a pair
  offset_table_y_[free_slot_shift + 128] = 0.0;
  ncx_ = ncx, ncy_ = ncy, kx_ = kx, ky_ = ky;
  // The columns within reach along y of each column row cy, with their images, grouped by
  // column: in a box narrower than 2 ky + 1 columns (the paper's 1 d wide box has a single column)
  // one column is seen through several images, and its height window is searched once for all.
  const std::size_t row = static_cast<std::size_t>(2 * ky + 1);
  row_images_.assign(static_cast<std::size_t>(ncy) * row, Image{});
  for (int cyi = 0; cyi < ncy; ++cyi) {
    Image* images = &row_images_[static_cast<std::size_t>(cyi) * row];
    for (int dcy = -ky; dcy <= ky; ++dcy) {
      const int uy = cyi + dcy;
      images[dcy + ky] = {uy - floor_div(uy, ncy) * ncy, floor_div(uy, ncy)};
    }
    std::stable_sort(images, images + row, [](const Image& a, const Image& b) { return a.cy < b.cy; });
  }
  build_grid(g);

  // 4. Ownership strips along x.
  int ns = std::min(max_strips, static_cast<int>(std::floor(Lx / cutoff)));
  ns -= ns % 2;
  if (ns < 4) ns = 1;
  strip_count_ = ns;
  strip_width_ = Lx / ns;
  strip_.resize(n);
  for (std::size_t i = 0; i < n; ++i) strip_[i] = std::min(ns - 1, static_cast<int>(g.x[i] / strip_width_));
  const std::int32_t* strip = strip_.data();
  // Owners in strip order, storage order inside a strip: the pair loop then walks the grain
  // arrays forward, and a spatially sorted storage (prepare_bed sorts its beds) keeps every j close.
  std::vector<std::int32_t> order(n);
  std::vector<std::size_t> start(ns + 1, 0);  // the owners of strip s: order[start[s] .. start[s + 1])
  {
    for (std::size_t i = 0; i < n; ++i) start[strip[i] + 1]++;
    for (int s = 0; s < ns; ++s) start[s + 1] += start[s];
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[strip[i]]++] = static_cast<std::int32_t>(i);
  }

  // 5. Enumerate pairs, owner by owner in strip order. With threads, each takes a contiguous run
  // of strips and the runs are joined in strip order: the same list for any thread count.
  struct Found {
    Array<std::int32_t> i, j;
    Array<std::int8_t> sx, sy;
  };
  const int parts = std::max(1, std::min(threads, ns));
  std::vector<Found> found(parts);
  std::vector<std::size_t> strip_pairs(ns, 0);
  auto enumerate = [&](int part) {
    Found& f = found[part];
    const int s0 = ns * part / parts, s1 = ns * (part + 1) / parts;
    const std::size_t expect = (pair_i.size() + n) * (start[s1] - start[s0]) / std::max<std::size_t>(n, 1);
    for (auto* v : {&f.i, &f.j}) v->reserve(expect);
    for (auto* v : {&f.sx, &f.sy}) v->reserve(expect);
    for (int s = s0; s < s1; ++s) {
      const std::size_t before = f.i.size();
      for (std::size_t k = start[s]; k < start[s + 1]; ++k) {
        const std::int32_t i = order[k];
        const bool fixed_i = g.fixed[i] != 0;
        struct {
          const Grains& g;
          bool fixed_i;
          std::int32_t i;
          const std::int32_t* strip;
          int strips;
          Found& f;
          bool candidate(std::int32_t j) const { return !(fixed_i && g.fixed[j]) && owns(strip, strips, i, j); }
          void operator()(std::int32_t j, int sx, int sy) const {
            f.i.push_back(i);
            f.j.push_back(j);
            f.sx.push_back(static_cast<std::int8_t>(sx));
            f.sy.push_back(static_cast<std::int8_t>(sy));
          }
        } emit{g, fixed_i, i, strip, ns, f};
        search(g, i, emit);
      }
      strip_pairs[s] = f.i.size() - before;
    }
  };
  if (parts == 1) {
    enumerate(0);
  } else {
#pragma omp parallel for num_threads(parts) schedule(static, 1)
    for (int part = 0; part < parts; ++part) enumerate(part);
  }
  strip_begin.assign(ns + 1, 0);
  for (int s = 0; s < ns; ++s) strip_begin[s + 1] = strip_begin[s] + strip_pairs[s];
  Array<std::int32_t> ni, nj;
  Array<std::int8_t> nsx, nsy;
  if (parts == 1) {
    ni.swap(found[0].i), nj.swap(found[0].j), nsx.swap(found[0].sx), nsy.swap(found[0].sy);
  } else {
    ni.reserve(strip_begin[ns]), nj.reserve(strip_begin[ns]), nsx.reserve(strip_begin[ns]), nsy.reserve(strip_begin[ns]);
    for (const Found& f : found) {
      ni.insert(ni.end(), f.i.begin(), f.i.end());
      nj.insert(nj.end(), f.j.begin(), f.j.end());
      nsx.insert(nsx.end(), f.sx.begin(), f.sx.end());
      nsy.insert(nsy.end(), f.sy.begin(), f.sy.end());
    }
  }

  // 6. Carry the history over.
  const std::size_t np = ni.size();
  pair_i.swap(ni);
  pair_j.swap(nj);
  shift_x.swap(nsx);
  shift_y.swap(nsy);
  offset_x.resize(np);
  offset_y.resize(np);
  for (auto* h : {&hist_tx, &hist_ty, &hist_tz, &hist_rx, &hist_ry, &hist_rz}) h->resize(np);
  carry_history(*this, old, 0, np, Lx, Wy, threads);
  free_.assign(ns, {});
  if (spare_ > 0.0) relayout(nullptr, std::vector<std::vector<std::array<std::int32_t, 4>>>(ns));
  ++builds_;
}

std::vector<std::size_t> NeighbourList::relayout(const std::vector<std::uint8_t>* drop,
                                                 const std::vector<std::vector<std::array<std::int32_t, 4>>>& added) {
  const int ns = strip_count_;
  Array<std::int32_t> ni, nj;
  Array<std::int8_t> nsx, nsy;
  Array<double> nh[6];
  Array<double>* hist[6] = {&hist_tx, &hist_ty, &hist_tz, &hist_rx, &hist_ry, &hist_rz};
  std::size_t reserve = pair_i.size();
  for (const auto& a : added) reserve += a.size();
  reserve += static_cast<std::size_t>(spare_ * static_cast<double>(reserve)) + 8 * static_cast<std::size_t>(ns);
  ni.reserve(reserve), nj.reserve(reserve), nsx.reserve(reserve), nsy.reserve(reserve);
  for (auto& h : nh) h.reserve(reserve);
  std::vector<std::size_t> begin(ns + 1, 0), fresh(ns, 0);
  std::vector<std::vector<std::size_t>> free(ns);
  auto push = [&](std::int32_t i, std::int32_t j, int sx, int sy) {
    ni.push_back(i);
    nj.push_back(j);
    nsx.push_back(static_cast<std::int8_t>(sx));
    nsy.push_back(static_cast<std::int8_t>(sy));
  };
  for (int s = 0; s < ns; ++s) {
    begin[s] = ni.size();
    for (std::size_t p = strip_begin[s]; p < strip_begin[s + 1]; ++p) {
      if (offset_x[p] == free_slot_offset) continue;
      if (drop && ((*drop)[pair_i[p]] | (*drop)[pair_j[p]])) continue;
      push(pair_i[p], pair_j[p], shift_x[p], shift_y[p]);
      for (int c = 0; c < 6; ++c) nh[c].push_back((*hist[c])[p]);
    }
    fresh[s] = ni.size();
    for (const auto& q : added[s]) {
      push(q[0], q[1], q[2], q[3]);
      for (auto& h : nh) h.push_back(0.0);
    }
    if (spare_ > 0.0) {
      const std::size_t count = ni.size() - begin[s];
      const std::size_t extra = std::max<std::size_t>(8, static_cast<std::size_t>(std::ceil(spare_ * count)));
      for (std::size_t k = 0; k < extra; ++k) {
        free[s].push_back(ni.size());
        push(0, 0, free_slot_shift, 0);
        for (auto& h : nh) h.push_back(0.0);
      }
    }
  }
  begin[ns] = ni.size();
  pair_i.swap(ni);
  pair_j.swap(nj);
  shift_x.swap(nsx);
  shift_y.swap(nsy);
  for (int c = 0; c < 6; ++c) hist[c]->swap(nh[c]);
  strip_begin.assign(begin.begin(), begin.end());
  free_.swap(free);
  offset_x.resize(pair_i.size());
  offset_y.resize(pair_i.size());
  for (std::size_t p = 0; p < pair_i.size(); ++p) {
    offset_x[p] = shift_x[p] * length_x_;
    offset_y[p] = shift_y[p] * width_y_;
  }
  for (const auto& f : free_)
    for (std::size_t p : f) offset_x[p] = free_slot_offset;
  return fresh;
}

std::vector<std::int32_t> NeighbourList::moved(const Grains& g, double fraction) const {
  std::vector<std::int32_t> m;
  const double limit = 0.25 * skin_ * skin_ * fraction * fraction;
  if (x0_.size() != g.size()) {
    for (std::size_t i = 0; i < g.size(); ++i) m.push_back(static_cast<std::int32_t>(i));
    return m;
  }
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double dx = g.x[i] - x0_[i], dy = g.y[i] - y0_[i], dz = g.z[i] - z0_[i];
    if (!(dx * dx + dy * dy + dz * dz <= limit)) m.push_back(static_cast<std::int32_t>(i));
  }
  return m;
}

void NeighbourList::refresh(Grains& g, const std::vector<std::int32_t>& moved) {
  const std::size_t n = g.size();
  if (x0_.size() != n) throw ParameterError("neighbour list: refresh before the first build");
  if (moved.empty()) return;
  const double Lx = length_x_, Wy = width_y_;
  const int ns = strip_count_;
  std::vector<std::uint8_t> is_moved(n, 0);
  wrap_x_.assign(n, 0);
  wrap_y_.assign(n, 0);
  for (const std::int32_t m : moved) {
    is_moved[m] = 1;
    wrap_x_[m] = wrap(g.x[m], Lx);
    wrap_y_[m] = wrap(g.y[m], Wy);
    x0_[m] = g.x[m];
    y0_[m] = g.y[m];
    z0_[m] = g.z[m];
    strip_[m] = std::min(ns - 1, static_cast<int>(g.x[m] / strip_width_));
  }

  // 1. The pairs of the moved grains leave the list; their history is kept in canonical form.
  std::vector<std::vector<std::size_t>> leaving(ns);
  std::vector<std::size_t> with_history;
  for (int s = 0; s < ns; ++s)
    for (std::size_t p = strip_begin[s]; p < strip_begin[s + 1]; ++p) {
      if (!(is_moved[pair_i[p]] | is_moved[pair_j[p]]) || offset_x[p] == free_slot_offset) continue;
      leaving[s].push_back(p);
      if (has_history(*this, p)) with_history.push_back(p);
    }
  const CanonicalHistory old = canonical_history(*this, with_history, n, wrap_x_.data(), wrap_y_.data());

  // 2. Search the moved grains again, on the grid of the renewed references. A pair of two moved
  // grains is taken from the search of the lower index; its owner is the one build() would pick.
  build_grid(g);
  const std::int32_t* strip = strip_.data();
  std::vector<std::vector<std::array<std::int32_t, 4>>> added(ns);
  for (const std::int32_t m : moved) {
    struct {
      const Grains& g;
      const std::vector<std::uint8_t>& is_moved;
      bool fixed_m;
      std::int32_t m;
      const std::int32_t* strip;
      int strips;
      std::vector<std::vector<std::array<std::int32_t, 4>>>& added;
      bool candidate(std::int32_t j) const { return !(fixed_m && g.fixed[j]) && !(is_moved[j] && j < m); }
      void operator()(std::int32_t j, int sx, int sy) const {
        if (owns(strip, strips, m, j))
          added[strip[m]].push_back({m, j, sx, sy});
        else
          added[strip[j]].push_back({j, m, -sx, -sy});
      }
    } emit{g, is_moved, g.fixed[m] != 0, m, strip, ns, added};
    search(g, m, emit);
  }

  // 3. The new pairs take the free slots of their strip (those just left first, in order), or,
  // where a strip has too few, the list is laid out again.
  bool room = true;
  for (int s = 0; s < ns; ++s) room = room && added[s].size() <= free_[s].size() + leaving[s].size();
  if (room) {
    Array<double>* hist[6] = {&hist_tx, &hist_ty, &hist_tz, &hist_rx, &hist_ry, &hist_rz};
    for (int s = 0; s < ns; ++s) {
      for (auto it = leaving[s].rbegin(); it != leaving[s].rend(); ++it) {
        const std::size_t p = *it;
        shift_x[p] = free_slot_shift;
        shift_y[p] = 0;
        offset_x[p] = free_slot_offset;
        offset_y[p] = 0.0;
        for (auto* h : hist) (*h)[p] = 0.0;
        free_[s].push_back(p);
      }
      for (const auto& q : added[s]) {
        const std::size_t p = free_[s].back();
        free_[s].pop_back();
        pair_i[p] = q[0];
        pair_j[p] = q[1];
        shift_x[p] = static_cast<std::int8_t>(q[2]);
        shift_y[p] = static_cast<std::int8_t>(q[3]);
        take_history(*this, old, p, Lx, Wy);
      }
    }
  } else {
    const std::vector<std::size_t> fresh = relayout(&is_moved, added);
    for (int s = 0; s < ns; ++s)
      carry_history(*this, old, fresh[s], fresh[s] + added[s].size(), Lx, Wy, 1);
  }
  ++refreshes_;
  refreshed_grains_ += moved.size();
}

}  // namespace sed
