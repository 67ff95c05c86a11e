// Verlet neighbour list with a skin, built from a cell grid; stores the Cundall-Strack history
// of every listed pair next to the pair (LAMMPS style).
//
// Design: a half list in CSR form (pairs i < j, each i's partners sorted by j). A uniform grid
// with cells >= 2 r_max + skin over the tablets' bounding box sorts tablets into cells (counting
// sort, no allocation after warm-up); each tablet scans the 27 cells around it. The list is
// rebuilt when any tablet has moved more than skin/2 since the last build, which guarantees no
// contact is missed. At a rebuild, the history of pairs present in both lists is carried over by
// a merge of the sorted partner lists; pairs that drop out had separated (history zero anyway).
#pragma once
#include <cstdint>
#include <vector>

#include "core/blob.h"

namespace drumsim::dem {

class NeighborList {
 public:
  // Builds the list for positions pos (n x 3) and radii; carries history over from the old list.
  void build(int n, const double* pos, const double* radius, double r_max, double skin);
  // True when some tablet has moved more than skin/2 since the last build.
  bool needs_rebuild(int n, const double* pos) const;

  int pair_begin(int i) const { return start_[i]; }
  int pair_end(int i) const { return start_[i + 1]; }
  int partner(int k) const { return partner_[k]; }
  double* history(int k) { return &history_[3 * k]; }
  const double* history(int k) const { return &history_[3 * k]; }
  int pair_count() const { return start_.empty() ? 0 : start_.back(); }
  // Transposed list: the pairs in which tablet j is the second member, in increasing i.
  int reverse_begin(int j) const { return rev_start_[j]; }
  int reverse_end(int j) const { return rev_start_[j + 1]; }
  int reverse_pair(int r) const { return rev_pair_[r]; }
  int first_of(int k) const { return first_[k]; }
  std::int64_t builds() const { return builds_; }
  double skin() const { return skin_; }
  // Everything that decides future results: the lists, their history and the build positions.
  void save(BlobWriter& w) const;
  void load(BlobReader& r);

 private:
  double skin_ = 0;
  std::int64_t builds_ = 0;
  std::vector<int> start_;        // CSR offsets (n + 1)
  std::vector<int> partner_;      // j of each pair (pairs)
  std::vector<double> history_;   // tangential spring per pair (pairs x 3)
  std::vector<int> first_;        // i of each pair (pairs)
  std::vector<int> rev_start_;    // CSR offsets of the transposed list (n + 1)
  std::vector<int> rev_pair_;     // pair indices k with partner_[k] == j, grouped by j
  std::vector<double> pos_at_build_;  // (n x 3)

  // Scratch reused across builds.
  std::vector<int> old_start_, old_partner_;
  std::vector<double> old_history_;
  std::vector<int> cell_of_, cell_start_, cell_cursor_, cell_items_;
};

}  // namespace drumsim::dem
