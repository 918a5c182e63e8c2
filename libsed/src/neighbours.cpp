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

}  // namespace

std::size_t NeighbourList::active_contacts() const {
  std::size_t n = 0;
  for (std::size_t p = 0; p < size(); ++p)
    n += (hist_tx[p] != 0 || hist_ty[p] != 0 || hist_tz[p] != 0 || hist_rx[p] != 0 || hist_ry[p] != 0 ||
          hist_rz[p] != 0);
  return n;
}

std::size_t NeighbourList::memory_bytes() const {
  return pair_i.capacity() * (2 * sizeof(std::int32_t) + 2 * sizeof(std::int8_t) + 8 * sizeof(double)) +
         (column_start_.capacity() + sorted_.capacity()) * sizeof(std::int32_t) +
         (sorted_z_.capacity() + x0_.capacity() * 3) * sizeof(double) + wrap_x_.capacity() * 2 * sizeof(int);
}

void NeighbourList::build(Grains& g, const DomainOptions& dom, int max_strips, int threads) {
  check_range("skin", skin_, 0.0, 2.0, false, true, "d");
  const std::size_t n = g.size();
  const double Lx = dom.length_x, Wy = dom.width_y;

  // 1. Wrap positions into the periodic box, remembering by how many lengths each grain moved.
  wrap_x_.assign(n, 0);
  wrap_y_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    wrap_x_[i] = wrap(g.x[i], Lx);
    wrap_y_[i] = wrap(g.y[i], Wy);
  }

  // 2. The old history, shifts re-expressed for the wrapped positions, in canonical form.
  CanonicalHistory old;
  old.start.assign(n + 1, 0);
  std::vector<std::size_t> active;
  for (std::size_t p = 0; p < pair_i.size(); ++p)
    if (hist_tx[p] != 0 || hist_ty[p] != 0 || hist_tz[p] != 0 || hist_rx[p] != 0 || hist_ry[p] != 0 ||
        hist_rz[p] != 0)
      active.push_back(p);
  for (std::size_t p : active) old.start[std::min(pair_i[p], pair_j[p]) + 1]++;
  for (std::size_t i = 0; i < n; ++i) old.start[i + 1] += old.start[i];
  old.other.resize(active.size());
  old.sx.resize(active.size());
  old.sy.resize(active.size());
  for (auto& h : old.h) h.resize(active.size());
  {
    std::vector<std::size_t> fill(old.start.begin(), old.start.end() - 1);
    for (std::size_t p : active) {
      const std::int32_t i = pair_i[p], j = pair_j[p];
      int sx = shift_x[p] + wrap_x_[j] - wrap_x_[i];
      int sy = shift_y[p] + wrap_y_[j] - wrap_y_[i];
      // Swapping i and j flips n, the relative velocity and so the tangential spring; the rolling
      // displacement R* (w_i - w_j) x n is unchanged.
      const double sign = i < j ? 1.0 : -1.0;
      if (i > j) sx = -sx, sy = -sy;
      const std::size_t q = fill[std::min(i, j)]++;
      old.other[q] = std::max(i, j);
      old.sx[q] = sx;
      old.sy[q] = sy;
      const double* src[6] = {&hist_tx[p], &hist_ty[p], &hist_tz[p], &hist_rx[p], &hist_ry[p], &hist_rz[p]};
      for (int c = 0; c < 6; ++c) old.h[c][q] = (c < 3 ? sign : 1.0) * *src[c];
    }
  }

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
  const std::size_t ncol = static_cast<std::size_t>(ncx) * ncy;
  auto column_x = [&](double x) { return std::min(ncx - 1, static_cast<int>(x / cell_x)); };
  auto column_y = [&](double y) { return std::min(ncy - 1, static_cast<int>(y / cell_y)); };
  std::vector<std::int32_t> col(n);
  column_start_.assign(ncol + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    col[i] = column_x(g.x[i]) * ncy + column_y(g.y[i]);
    column_start_[col[i] + 1]++;
  }
  for (std::size_t c = 0; c < ncol; ++c) column_start_[c + 1] += column_start_[c];
  sorted_.resize(n);
  {
    std::vector<std::int32_t> fill(column_start_.begin(), column_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted_[fill[col[i]]++] = static_cast<std::int32_t>(i);
  }
  for (std::size_t c = 0; c < ncol; ++c)
    std::sort(sorted_.begin() + column_start_[c], sorted_.begin() + column_start_[c + 1],
              [&](std::int32_t a, std::int32_t b) { return g.z[a] < g.z[b] || (g.z[a] == g.z[b] && a < b); });
  sorted_z_.resize(n);
  for (std::size_t k = 0; k < n; ++k) sorted_z_[k] = g.z[sorted_[k]];

  // 4. Ownership strips along x.
  int ns = std::min(max_strips, static_cast<int>(std::floor(Lx / cutoff)));
  ns -= ns % 2;
  if (ns < 4) ns = 1;
  const double strip_w = Lx / ns;
  std::vector<int> strip(n);
  for (std::size_t i = 0; i < n; ++i) strip[i] = std::min(ns - 1, static_cast<int>(g.x[i] / strip_w));
  auto owns = [&](std::int32_t i, std::int32_t j) {
    const int si = strip[i], sj = strip[j];
    if (si == sj) return i < j;
    return sj == (si + 1) % ns;
  };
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
  struct Image {  // a column within reach along y of an owner's column, and its periodic image
    int cy, sy;
  };
  struct Found {
    Array<std::int32_t> i, j;
    Array<std::int8_t> sx, sy;
  };
  // The columns within reach along y of each column row cy, with their images, grouped by
  // column: in a box narrower than 2 ky + 1 columns (the paper's 1 d wide box has a single column)
  // one column is seen through several images, and its height window is searched once for all.
  const std::size_t row = static_cast<std::size_t>(2 * ky + 1);
  std::vector<Image> row_images(static_cast<std::size_t>(ncy) * row);
  for (int cyi = 0; cyi < ncy; ++cyi) {
    Image* images = &row_images[static_cast<std::size_t>(cyi) * row];
    for (int dcy = -ky; dcy <= ky; ++dcy) {
      const int uy = cyi + dcy;
      images[dcy + ky] = {uy - floor_div(uy, ncy) * ncy, floor_div(uy, ncy)};
    }
    std::stable_sort(images, images + row, [](const Image& a, const Image& b) { return a.cy < b.cy; });
  }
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
        const double xi = g.x[i], yi = g.y[i], zi = g.z[i], ri = 0.5 * g.diameter[i];
        const bool fixed_i = g.fixed[i] != 0;
        const int cxi = column_x(xi), cyi = column_y(yi);
        const Image* images = &row_images[static_cast<std::size_t>(cyi) * row];
        for (int dcx = -kx; dcx <= kx; ++dcx) {
          const int ux = cxi + dcx, cx = ux - floor_div(ux, ncx) * ncx, sx = floor_div(ux, ncx);
          const double dx_shift = sx * Lx - xi;
          for (std::size_t a = 0; a < row;) {
            std::size_t b = a + 1;
            while (b < row && images[b].cy == images[a].cy) ++b;
            const std::size_t c = static_cast<std::size_t>(cx) * ncy + images[a].cy;
            const auto first = sorted_z_.begin() + column_start_[c], last = sorted_z_.begin() + column_start_[c + 1];
            for (auto it = std::lower_bound(first, last, zi - cutoff); it != last && *it <= zi + cutoff; ++it) {
              const std::int32_t j = sorted_[it - sorted_z_.begin()];
              if (j == i || (fixed_i && g.fixed[j]) || !owns(i, j)) continue;
              const double dx = g.x[j] + dx_shift, dz = g.z[j] - zi;
              const double reach = ri + 0.5 * g.diameter[j] + skin_;
              const double left = reach * reach - dx * dx - dz * dz;
              if (left <= 0.0) continue;
              for (std::size_t m = a; m < b; ++m) {
                const int sy = images[m].sy;
                const double dy = g.y[j] + sy * Wy - yi;
                if (dy * dy >= left) continue;
                f.i.push_back(i);
                f.j.push_back(j);
                f.sx.push_back(static_cast<std::int8_t>(sx));
                f.sy.push_back(static_cast<std::int8_t>(sy));
              }
            }
            a = b;
          }
        }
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
  Array<double>* hist[6] = {&hist_tx, &hist_ty, &hist_tz, &hist_rx, &hist_ry, &hist_rz};
  for (auto* h : hist) h->assign(np, 0.0);
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(static)
  for (std::size_t p = 0; p < np; ++p) {
    offset_x[p] = shift_x[p] * Lx;
    offset_y[p] = shift_y[p] * Wy;
    const std::int32_t i = pair_i[p], j = pair_j[p];
    const std::int32_t a = std::min(i, j), b = std::max(i, j);
    const int sx = i < j ? shift_x[p] : -shift_x[p], sy = i < j ? shift_y[p] : -shift_y[p];
    for (std::size_t q = old.start[a]; q < old.start[a + 1]; ++q) {
      if (old.other[q] == b && old.sx[q] == sx && old.sy[q] == sy) {
        const double sign = i < j ? 1.0 : -1.0;
        for (int c = 0; c < 6; ++c) (*hist[c])[p] = (c < 3 ? sign : 1.0) * old.h[c][q];
        break;
      }
    }
  }

  x0_ = g.x;
  y0_ = g.y;
  z0_ = g.z;
  ++builds_;
}

}  // namespace sed
