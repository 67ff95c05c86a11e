// The Verlet list against brute force: every pair within r_i + r_j + skin, each once as (i, j)
// with i < j, whether the tablets are in cell order (the half-stencil search over runs of
// consecutive tablets) or not (the 27-cell search), for monodisperse and polydisperse tablets.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "backends/dem/neighbor_list.h"

namespace drumsim::dem {
namespace {

using PairSet = std::set<std::pair<int, int>>;

struct Cloud {
  std::vector<double> pos, radius;
};

// n tablets in a box of side `box` (dense enough for ~10 neighbours each).
Cloud random_cloud(int n, double box, double r_lo, double r_hi, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> at(0, box), size(r_lo, r_hi);
  Cloud c;
  for (int i = 0; i < 3 * n; ++i) c.pos.push_back(at(gen));
  for (int i = 0; i < n; ++i) c.radius.push_back(size(gen));
  return c;
}

PairSet brute_force(const Cloud& c, double skin) {
  PairSet pairs;
  const int n = static_cast<int>(c.radius.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double d = c.pos[3 * j + a] - c.pos[3 * i + a];
        d2 += d * d;
      }
      const double cut = c.radius[i] + c.radius[j] + skin;
      if (d2 < cut * cut) pairs.insert({i, j});
    }
  return pairs;
}

// Builds the list (one thread: the phases in order) and returns its pairs; every row's partners
// must come after the row.
PairSet listed(NeighborList& list, const Cloud& c, double skin, bool in_cell_order) {
  const int n = static_cast<int>(c.radius.size());
  const double r_max = *std::max_element(c.radius.begin(), c.radius.end());
  list.build_begin(n, c.pos.data(), r_max, skin, 1, in_cell_order);
  list.build_search(0, 0, n, c.pos.data(), c.radius.data());
  list.build_assemble(n);
  list.build_fill(0, 0, n, nullptr);
  list.build_finish(0, n, c.pos.data());
  PairSet pairs;
  for (int i = 0; i < n; ++i)
    for (int k = list.pair_begin(i); k < list.pair_end(i); ++k) {
      EXPECT_GT(list.partner(k), i);
      EXPECT_EQ(list.first_of(k), i);
      EXPECT_TRUE(pairs.insert({i, list.partner(k)}).second) << "listed twice";
    }
  return pairs;
}

// The cloud renumbered in the list's cell order.
Cloud in_cell_order(NeighborList& list, const Cloud& c, double skin) {
  const int n = static_cast<int>(c.radius.size());
  PageVector<int> order;
  list.cell_order(n, c.pos.data(), *std::max_element(c.radius.begin(), c.radius.end()), skin,
                  order);
  Cloud sorted;
  for (int k = 0; k < n; ++k) {
    for (int a = 0; a < 3; ++a) sorted.pos.push_back(c.pos[3 * order[k] + a]);
    sorted.radius.push_back(c.radius[order[k]]);
  }
  return sorted;
}

class NeighborListCase : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(NeighborListCase, FindsExactlyThePairsWithinTheCutoff) {
  const auto [r_lo, r_hi] = GetParam();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Cloud c = random_cloud(600, 0.03, r_lo, r_hi, seed);
    const double skin = 0.5 * r_hi;
    NeighborList unsorted_list;
    EXPECT_EQ(listed(unsorted_list, c, skin, false), brute_force(c, skin)) << "seed " << seed;
    NeighborList sorted_list;
    const Cloud s = in_cell_order(sorted_list, c, skin);
    EXPECT_EQ(listed(sorted_list, s, skin, true), brute_force(s, skin)) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, NeighborListCase,
                         ::testing::Values(std::make_pair(0.002, 0.002),
                                           std::make_pair(0.001, 0.003)));

}  // namespace
}  // namespace drumsim::dem
