// The largest overlap among a set of tablets (pairs through a uniform cell grid, and the drum's
// walls and planes), relative to the smaller radius, as the DEM kernel's guard measures it: for
// each replayed LIGGGHTS frame, and for an initial CSV before a run starts from it.
#pragma once
#include <vector>

#include "core/model.h"

namespace drumsim {

struct OverlapScan {
  double ratio = 0;  // largest overlap / min(R_i, R_j) (wall: / R_i)
  int i = -1, j = -1;  // rows of the worst pair; j = -1 for a wall
};

class OverlapScanner {
 public:
  // pos: tablet centres (n x 3) in Model order.
  OverlapScan scan(const Model& model, const double* pos);

 private:
  std::vector<int> cell_start_, cell_of_, order_, fill_;  // counting-sort cell grid, reused
};

}  // namespace drumsim
