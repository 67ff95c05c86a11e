// Verlet neighbour list with a skin, built from a cell grid; stores the Cundall-Strack history
// of every listed pair next to the pair (LAMMPS style).
//
// Design: a half list in CSR form (pairs i < j, each i's partners in cell-scan order). A uniform
// grid with cells >= 2 r_max + skin over the tablets' bounding box sorts tablets into cells
// (counting sort, no allocation after warm-up); each tablet scans the 27 cells around it. The
// list is rebuilt when the two largest displacements since the last build add up to more than
// the skin, which guarantees no contact is missed: an unlisted pair was at least r_i + r_j + skin
// apart at the build, and comes closer by at most d_i + d_j (LAMMPS' rule, any displacement over
// skin/2, is the same bound with both taken as the largest). The same grid gives the cell order
// the DEM backend renumbers its tablets by (spatial sorting: neighbours in space are neighbours
// in memory, and each thread's contiguous share of tablets is a compact region). At a rebuild,
// the history of pairs present in both lists is carried over through that renumbering (a short
// search of the old owner's row; a pair whose owner changes gets its spring negated); pairs that
// drop out had separated (history zero anyway).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/blob.h"
#include "core/page_vector.h"

namespace drumsim::dem {

class NeighborList {
 public:
  // The tablets in cell order: order[k] = index of the tablet that comes k-th (a permutation).
  void cell_order(int n, const double* pos, double r_max, double skin, PageVector<int>& order);
  // Builds the list for positions pos (n x 3) and radii, carrying history over from the old list
  // (each row's partners ascend), in phases for `threads` threads that separate the phases by
  // barriers (one thread: call them in order): begin (one thread) | search (all) | assemble
  // (one) | fill (all) | finish (all).
  // Thread t handles tablets [first, last): the threads' ranges ascend in t and cover [0, n)
  // (e.g. chunk(n, t, threads)); the list is the same for any split. old_index[i] = the index
  // tablet i had when the old list was built (nullptr: unchanged).
  // in_cell_order: the tablets were renumbered by cell_order() on these positions just before
  // (the grid is then reused instead of binning again).
  void build_begin(int n, const double* pos, double r_max, double skin, int threads,
                   bool in_cell_order);
  void build_search(int t, int first, int last, const double* pos, const double* radius);
  void build_assemble(int n);
  void build_fill(int t, int first, int last, const int* old_index);
  void build_finish(int first, int last, const double* pos);  // rows' build positions

  // Thread t's contiguous share [first, last) of n items, ascending in t.
  static std::pair<int, int> chunk(int n, int t, int threads) {
    const long long b = static_cast<long long>(n) * t / threads;
    const long long e = static_cast<long long>(n) * (t + 1) / threads;
    return {static_cast<int>(b), static_cast<int>(e)};
  }
  // The squared distance tablet i (now at x) has moved since the last build.
  double moved2(int i, const double* x) const {
    const double* x0 = &pos_at_build_[3 * i];
    const double dx = x[0] - x0[0], dy = x[1] - x0[1], dz = x[2] - x0[2];
    return dx * dx + dy * dy + dz * dz;
  }
  // Whether the list may miss a contact, given the two largest squared displacements since the
  // last build (largest first; 0 for none): when they add up to more than the skin.
  bool needs_rebuild(double far1_2, double far2_2) const {
    return std::sqrt(far1_2) + std::sqrt(far2_2) > skin_;
  }
  // Keeps the two largest of the squared displacements fed to it (far1_2 >= far2_2).
  static void keep_largest(double d2, double& far1_2, double& far2_2) {
    if (d2 <= far2_2) return;
    if (d2 > far1_2) {
      far2_2 = far1_2;
      far1_2 = d2;
    } else {
      far2_2 = d2;
    }
  }

  int pair_begin(int i) const { return start_[i]; }
  int pair_end(int i) const { return start_[i + 1]; }
  int partner(int k) const { return partner_[k]; }
  double* history(int k) { return &history_[3 * k]; }
  const double* history(int k) const { return &history_[3 * k]; }
  int pair_count() const { return start_.empty() ? 0 : start_.back(); }
  int first_of(int k) const { return first_[k]; }
  std::int64_t builds() const { return builds_; }
  double skin() const { return skin_; }
  // Everything that decides future results: the lists, their history and the build positions.
  void save(BlobWriter& w) const;
  void load(BlobReader& r);

 private:
  double skin_ = 0;
  std::int64_t builds_ = 0;
  PageVector<int> start_;         // CSR offsets (n + 1)
  PageVector<int> partner_;       // j of each pair (pairs)
  PageVector<double> history_;    // tangential spring per pair (pairs x 3)
  PageVector<int> first_;         // i of each pair (pairs)
  PageVector<double> pos_at_build_;  // (n x 3)

  // build_search when the tablets are in cell order (sorted_).
  // Returns how many partners it wrote to out.
  std::size_t search_sorted(int first, int last, const double* pos, const double* radius,
                            PageVector<int>& out);
  // Sorts tablets into grid cells (cell_of_, cell_start_, cell_items_, grid_*).
  void bin(int n, const double* pos, double r_max, double skin);

  // Tablet i's cell coordinate along d in the grid of the last bin().
  int cell_coord(const double* pos, int i, int d) const {
    return std::min(grid_dims_[d] - 1,
                    static_cast<int>((pos[3 * i + d] - grid_lo_[d]) / grid_cell_));
  }

  // The grid of the last bin().
  double grid_lo_[3] = {0, 0, 0};
  double grid_cell_ = 1;
  int grid_dims_[3] = {1, 1, 1};

  // Scratch reused across builds.
  PageVector<int> old_start_, old_partner_;
  PageVector<double> old_history_;
  std::vector<int> cell_of_, cell_start_, cell_cursor_, cell_items_;
  // Per thread during a build, each on its own cache lines: when two threads' partner buffers
  // kept their bookkeeping (then push_back's end pointer) in one line, the search ran no faster
  // on two threads than on one.
  struct alignas(kLinePairBytes) Partners {
    PageVector<int> v;  // the partners of the thread's rows, in row order: v[0, used)
    std::size_t used = 0;
  };
  std::vector<Partners> thread_partners_;
  bool have_old_ = false, sorted_ = false;
};

}  // namespace drumsim::dem
