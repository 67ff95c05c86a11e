#include "core/overlap_scan.h"

#include <algorithm>
#include <cmath>

namespace drumsim {

OverlapScan OverlapScanner::scan(const Model& m, const double* pos) {
  OverlapScan best;
  auto note = [&](double ratio, int i, int j) {
    if (ratio > best.ratio) best = {ratio, i, j};
  };
  const int n = m.n;

  // Walls: cylinder, end walls, planes.
  for (int i = 0; i < n; ++i)
    for (int w = 0; w < m.wall_count(); ++w)
      if (m.has_wall(w)) note(m.wall_overlap(w, &pos[3 * i], m.radius[i]) / m.radius[i], i, -1);

  // Pairs: cells of one largest diameter over the bounding box, sorted by counting.
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], pos[3 * i + d]);
      hi[d] = std::max(hi[d], pos[3 * i + d]);
    }
  // (Coarser cells when tablets are spread far apart, so the grid stays O(n).)
  double cell = 2 * m.r_max;
  int dim[3];
  std::size_t cells = 0;
  for (;;) {
    for (int d = 0; d < 3; ++d)
      dim[d] = static_cast<int>(std::min((hi[d] - lo[d]) / cell + 1, 1e6));
    cells = static_cast<std::size_t>(dim[0]) * dim[1] * dim[2];
    if (cells <= 8 * static_cast<std::size_t>(n) + 1024) break;
    cell *= 1.5;
  }
  auto coord = [&](int i, int d) {
    return std::min(dim[d] - 1, static_cast<int>((pos[3 * i + d] - lo[d]) / cell));
  };
  cell_start_.assign(cells + 1, 0);
  cell_of_.resize(n);
  order_.resize(n);
  for (int i = 0; i < n; ++i) {
    cell_of_[i] = (coord(i, 2) * dim[1] + coord(i, 1)) * dim[0] + coord(i, 0);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) order_[fill_[cell_of_[i]]++] = i;

  for (int i = 0; i < n; ++i) {
    const int ci[3] = {coord(i, 0), coord(i, 1), coord(i, 2)};
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int c[3] = {ci[0] + dx, ci[1] + dy, ci[2] + dz};
          if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= dim[0] || c[1] >= dim[1] ||
              c[2] >= dim[2])
            continue;
          const int id = (c[2] * dim[1] + c[1]) * dim[0] + c[0];
          for (int k = cell_start_[id]; k < cell_start_[id + 1]; ++k) {
            const int j = order_[k];
            if (j <= i) continue;
            const double ddx = pos[3 * j] - pos[3 * i], ddy = pos[3 * j + 1] - pos[3 * i + 1],
                         ddz = pos[3 * j + 2] - pos[3 * i + 2];
            const double cut = m.radius[i] + m.radius[j];
            const double d2 = ddx * ddx + ddy * ddy + ddz * ddz;
            if (d2 >= cut * cut) continue;
            note((cut - std::sqrt(d2)) / std::min(m.radius[i], m.radius[j]), i, j);
          }
        }
  }
  return best;
}

}  // namespace drumsim
