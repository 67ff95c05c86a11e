// The tangential springs of a bed's contacts (Cundall-Strack history), backend-neutral: what
// one backend leaves and the next continues from, so that a settled bed starts rotating with
// the friction forces that hold it (a fresh backend would start every spring at zero and the
// bed slumps; docs/dem.md, "Settling and the random fill").
#pragma once
#include <vector>

namespace drumsim {

struct ContactHistory {
  struct Pair {
    int i = 0, j = 0;       // tablet indices, i < j
    double spring[3] = {};  // on i's side (j's is its negative), world frame [m]
  };
  std::vector<Pair> pairs;           // touching pairs with a spring, in increasing (i, j)
  int walls = 0;                     // walls per tablet in wall_springs (Model::wall_count())
  std::vector<double> wall_springs;  // tablet i, wall w: [3 (walls i + w)], 3 values each
  bool empty() const { return pairs.empty() && wall_springs.empty(); }
};

// The order of ContactHistory::pairs: by i, then j.
inline bool pair_before(const ContactHistory::Pair& a, const ContactHistory::Pair& b) {
  return a.i != b.i ? a.i < b.i : a.j < b.j;
}

}  // namespace drumsim
