// The Verlet list against brute force: every pair within r_i + r_j + skin, each once as (i, j)
// with i < j, whether the tablets are in cell order (the half-stencil search over runs of
// consecutive tablets) or not (the 27-cell search), for monodisperse and polydisperse tablets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// The rebuild rule: while the two largest displacements since the build add up to no more than
// the skin, every touching pair (distance < r_i + r_j) is listed. Random moves scaled to the
// bound, and the tightest case: an unlisted pair just outside the cutoff moved straight at each
// other by 0.69 and 0.3 skins (LAMMPS' rule, any move over skin/2, would rebuild there).
TEST_P(NeighborListCase, NoContactIsMissedUntilTheTwoLargestMovesExceedTheSkin) {
  const auto [r_lo, r_hi] = GetParam();
  const double skin = 0.5 * r_hi;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Cloud c = random_cloud(400, 0.03, r_lo, r_hi, seed);
    NeighborList list;
    const PairSet have = listed(list, c, skin, false);
    std::mt19937 gen(seed);
    std::normal_distribution<double> dir(0, 1);
    std::exponential_distribution<double> size(1);
    const int n = static_cast<int>(c.radius.size());
    std::vector<double> move(3 * n), len(n);
    for (int i = 0; i < n; ++i) {
      double l2 = 0;
      for (int a = 0; a < 3; ++a) l2 += (move[3 * i + a] = dir(gen)) * move[3 * i + a];
      len[i] = size(gen);
      for (int a = 0; a < 3; ++a) move[3 * i + a] *= len[i] / std::sqrt(l2);
    }
    std::vector<double> sorted = len;
    std::sort(sorted.rbegin(), sorted.rend());
    const double scale = skin / (sorted[0] + sorted[1]);  // the two largest add up to the skin
    Cloud moved = c;
    double far1_2 = 0, far2_2 = 0;
    for (int i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) moved.pos[3 * i + a] += scale * move[3 * i + a];
      NeighborList::keep_largest(list.moved2(i, &moved.pos[3 * i]), far1_2, far2_2);
    }
    EXPECT_NEAR(std::sqrt(far1_2) + std::sqrt(far2_2), skin, 1e-12 * skin);
    for (const auto& pair : brute_force(moved, 0.0))  // touching now
      EXPECT_TRUE(have.count(pair)) << "seed " << seed << ": missed " << pair.first << ", "
                                    << pair.second;
  }
  // Two tablets 1.0001 skins outside the cutoff, on the x axis.
  Cloud two;
  two.radius = {r_lo, r_hi};
  const double gap = r_lo + r_hi + 1.0001 * skin;
  two.pos = {0.01, 0.01, 0.01, 0.01 + gap, 0.01, 0.01};
  NeighborList list;
  EXPECT_TRUE(listed(list, two, skin, false).empty());
  two.pos[0] += 0.69 * skin;
  two.pos[3] -= 0.3 * skin;
  double far1_2 = 0, far2_2 = 0;
  for (int i = 0; i < 2; ++i)
    NeighborList::keep_largest(list.moved2(i, &two.pos[3 * i]), far1_2, far2_2);
  EXPECT_FALSE(list.needs_rebuild(far1_2, far2_2));
  EXPECT_GT(two.pos[3] - two.pos[0], r_lo + r_hi);  // and indeed not touching
  two.pos[0] += 0.02 * skin;  // 1.01 skins in all
  far1_2 = far2_2 = 0;
  for (int i = 0; i < 2; ++i)
    NeighborList::keep_largest(list.moved2(i, &two.pos[3 * i]), far1_2, far2_2);
  EXPECT_TRUE(list.needs_rebuild(far1_2, far2_2));
}

INSTANTIATE_TEST_SUITE_P(Sizes, NeighborListCase,
                         ::testing::Values(std::make_pair(0.002, 0.002),
                                           std::make_pair(0.001, 0.003)));

}  // namespace
}  // namespace drumsim::dem
