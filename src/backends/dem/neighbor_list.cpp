#include "backends/dem/neighbor_list.h"

#include <algorithm>
#include <cmath>

namespace drumsim::dem {

void NeighborList::bin(int n, const double* pos, double r_max, double skin) {
  // Grid over the bounding box; cell >= 2 r_max + skin. Cap the cell count at ~2n + 64 so one
  // stray tablet far away cannot blow up memory (cells just grow larger).
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], pos[3 * i + d]);
      hi[d] = std::max(hi[d], pos[3 * i + d]);
    }
  double cell = 2 * r_max + skin;
  int* dims = grid_dims_;
  for (;;) {
    long long total = 1;
    for (int d = 0; d < 3; ++d) {
      dims[d] = n > 0 ? std::max(1, static_cast<int>((hi[d] - lo[d]) / cell) + 1) : 1;
      total *= dims[d];
    }
    if (total <= 2LL * n + 64) break;
    cell *= 1.5;
  }
  for (int d = 0; d < 3; ++d) grid_lo_[d] = n > 0 ? lo[d] : 0;
  grid_cell_ = cell;
  const int n_cells = dims[0] * dims[1] * dims[2];

  // Counting sort of tablets into cells.
  cell_of_.resize(n);
  cell_start_.assign(n_cells + 1, 0);
  for (int i = 0; i < n; ++i) {
    const int c = (cell_coord(pos, i, 2) * dims[1] + cell_coord(pos, i, 1)) * dims[0] +
                  cell_coord(pos, i, 0);
    cell_of_[i] = c;
    ++cell_start_[c + 1];
  }
  for (int c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  cell_cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) cell_items_[cell_cursor_[cell_of_[i]]++] = i;
}

void NeighborList::cell_order(int n, const double* pos, double r_max, double skin,
                              PageVector<int>& order) {
  bin(n, pos, r_max, skin);
  order.assign(cell_items_.begin(), cell_items_.end());
}

void NeighborList::build_begin(int n, const double* pos, double r_max, double skin, int threads,
                               bool in_cell_order) {
  skin_ = skin;
  ++builds_;
  // Keep the old list for the history carry-over.
  old_start_.swap(start_);
  old_partner_.swap(partner_);
  old_history_.swap(history_);
  have_old_ = static_cast<int>(old_start_.size()) == n + 1;
  if (in_cell_order && static_cast<int>(cell_items_.size()) == n) {
    // Renumbered by the last bin's cell order: binning again would give the same grid and
    // cells, with every tablet listed at its own index.
    for (int k = 0; k < n; ++k) cell_items_[k] = k;
  } else {
    bin(n, pos, r_max, skin);
  }
  // When the tablets are numbered in cell order (the DEM backend renumbers them with
  // cell_order() just before), i < j exactly when j's cell comes after i's or j follows i in
  // the same cell, so each pair is found once by scanning i's own cell past i and the 13
  // neighbour cells that come after it. Otherwise all 27 cells, keeping j > i.
  sorted_ = true;
  for (int k = 0; k < n && sorted_; ++k) sorted_ = cell_items_[k] == k;
  start_.resize(n + 1);
  start_[0] = 0;
  pos_at_build_.resize(3 * static_cast<std::size_t>(n));
  thread_partners_.resize(threads);
}

void NeighborList::build_search(int t, int first, int last, const double* pos,
                                const double* radius) {
  // Pairs within r_i + r_j + skin of thread t's tablets, in cell-scan order; start_[i + 1]
  // holds i's count until build_assemble.
  const int* dims = grid_dims_;
  Partners& mine = thread_partners_[t];
  if (sorted_) {
    mine.used = search_sorted(first, last, pos, radius, mine.v);
    return;
  }
  PageVector<int>& out = mine.v;
  out.clear();
  // Not in cell order: all 27 cells, keeping j > i.
  for (int i = first; i < last; ++i) {
    const std::size_t before = out.size();
    const double xi = pos[3 * i], yi = pos[3 * i + 1], zi = pos[3 * i + 2];
    const double ri = radius[i];
    const int cx = cell_coord(pos, i, 0), cy = cell_coord(pos, i, 1), cz = cell_coord(pos, i, 2);
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = cz + dz;
      if (z < 0 || z >= dims[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = cy + dy;
        if (y < 0 || y >= dims[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx;
          if (x < 0 || x >= dims[0]) continue;
          const int c = (z * dims[1] + y) * dims[0] + x;
          for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const int j = cell_items_[k];
            if (j <= i) continue;
            const double cut = ri + radius[j] + skin_;
            const double ddx = pos[3 * j] - xi, ddy = pos[3 * j + 1] - yi,
                         ddz = pos[3 * j + 2] - zi;
            if (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut) out.push_back(j);
          }
        }
      }
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(before), out.end());  // rows ascend
    start_[i + 1] = static_cast<int>(out.size() - before);
  }
  mine.used = out.size();
}

std::size_t NeighborList::search_sorted(int first, int last, const double* pos,
                                        const double* radius, PageVector<int>& out) {
  // Tablets numbered in cell order (cell_items_ is the identity) and cells numbered x fastest:
  // the cells x-1, x, x+1 of one (y, z) row hold consecutive tablets. The half stencil is then
  // five runs of tablets: i's own cell after i and cell x+1; row (y+1, z); rows (y-1..y+1, z+1).
  // Same pairs, in the same order, as scanning the 14 cells one by one, with far fewer loop
  // exits (each a likely branch miss).
  const int* dims = grid_dims_;
  const int* cell_start = cell_start_.data();
  const double skin = skin_;
  // out's size is its capacity here: every candidate is stored and the count advances only for
  // those within reach, without a branch (about one candidate in seven is kept, a branch on it
  // mispredicts often).
  std::size_t used = 0;
  for (int i = first; i < last; ++i) {
    const std::size_t before = used;
    const double xi = pos[3 * i], yi = pos[3 * i + 1], zi = pos[3 * i + 2];
    const double ri = radius[i];
    const int cx = cell_coord(pos, i, 0), cy = cell_coord(pos, i, 1), cz = cell_coord(pos, i, 2);
    const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, dims[0] - 1);
    int from[5], to[5], runs = 0;
    auto run = [&](int a, int b) {
      from[runs] = a;
      to[runs++] = b;
    };
    auto row = [&](int y, int z) {  // cells x0..x1 of row (y, z)
      if (y < 0 || y >= dims[1] || z >= dims[2]) return;
      const int c = (z * dims[1] + y) * dims[0];
      run(cell_start[c + x0], cell_start[c + x1 + 1]);
    };
    const int own = (cz * dims[1] + cy) * dims[0];
    run(i + 1, cell_start[own + x1 + 1]);
    row(cy + 1, cz);
    for (int dy = -1; dy <= 1; ++dy) row(cy + dy, cz + 1);
    std::size_t candidates = 0;
    for (int r = 0; r < runs; ++r)
      candidates += static_cast<std::size_t>(std::max(0, to[r] - from[r]));
    if (used + candidates > out.size())
      out.resize(std::max(2 * out.size(), used + candidates + 64));
    int* o = out.data();
    for (int r = 0; r < runs; ++r) {
      for (int j = from[r]; j < to[r]; ++j) {
        const double cut = ri + radius[j] + skin;
        const double ddx = pos[3 * j] - xi, ddy = pos[3 * j + 1] - yi, ddz = pos[3 * j + 2] - zi;
        o[used] = j;
        used += ddx * ddx + ddy * ddy + ddz * ddz < cut * cut;
      }
    }
    start_[i + 1] = static_cast<int>(used - before);
  }
  return used;
}

void NeighborList::build_assemble(int n) {
  for (int i = 0; i < n; ++i) start_[i + 1] += start_[i];
  partner_.resize(start_[n]);
  history_.resize(3 * static_cast<std::size_t>(start_[n]));
  first_.resize(start_[n]);
}

void NeighborList::build_fill(int t, int first, int last, const int* old_index) {
  if (first == last) return;
  const Partners& mine = thread_partners_[t];
  std::copy(mine.v.begin(), mine.v.begin() + static_cast<std::ptrdiff_t>(mine.used),
            partner_.begin() + start_[first]);
  for (int i = first; i < last; ++i)
    for (int b = start_[i]; b < start_[i + 1]; ++b) first_[b] = i;
  // Carry history over: find each new pair (i, j) in the old list, in the row of whichever of
  // the two owned it then (rows are short: a tablet has a handful of neighbours).
  std::fill(history_.begin() + 3 * static_cast<std::size_t>(start_[first]),
            history_.begin() + 3 * static_cast<std::size_t>(start_[last]), 0.0);
  if (!have_old_) return;
  for (int i = first; i < last; ++i) {
    const int oi = old_index ? old_index[i] : i;
    for (int b = start_[i]; b < start_[i + 1]; ++b) {
      const int oj = old_index ? old_index[partner_[b]] : partner_[b];
      const int owner = std::min(oi, oj), other = std::max(oi, oj);
      const double sign = owner == oi ? 1.0 : -1.0;  // the spring acts on the owner
      for (int a = old_start_[owner]; a < old_start_[owner + 1]; ++a) {
        if (old_partner_[a] != other) continue;
        for (int d = 0; d < 3; ++d) history_[3 * b + d] = sign * old_history_[3 * a + d];
        break;
      }
    }
  }
}

void NeighborList::build_finish(int first, int last, const double* pos) {
  std::copy(pos + 3 * static_cast<std::size_t>(first), pos + 3 * static_cast<std::size_t>(last),
            pos_at_build_.begin() + 3 * static_cast<std::size_t>(first));
}

void NeighborList::save(BlobWriter& w) const {
  w.put(skin_);
  w.put(builds_);
  w.put_vector(start_);
  w.put_vector(partner_);
  w.put_vector(history_);
  w.put_vector(first_);
  // Two vectors once held a transposed list; kept (empty) so checkpoint format 2 is unchanged.
  const std::vector<int> none;
  w.put_vector(none);
  w.put_vector(none);
  w.put_vector(pos_at_build_);
}

void NeighborList::load(BlobReader& r) {
  skin_ = r.get<double>();
  builds_ = r.get<std::int64_t>();
  r.get_vector(start_);
  r.get_vector(partner_);
  r.get_vector(history_);
  r.get_vector(first_);
  std::vector<int> unused;  // the former transposed list (see save)
  r.get_vector(unused);
  r.get_vector(unused);
  r.get_vector(pos_at_build_);
}

}  // namespace drumsim::dem
