// PageVector: blocks of a page or more start on a page and end at a page boundary, so no two
// blocks share a page (the DEM threads' hardware prefetchers stop at page boundaries); smaller
// blocks get 128-byte lines of their own.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/page_vector.h"

namespace drumsim {
namespace {

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

// The pages [first, last] that the bytes of v's storage occupy.
template <class V>
std::pair<std::uintptr_t, std::uintptr_t> pages(const V& v) {
  const std::uintptr_t a = address(v.data());
  return {a / 4096, (a + v.capacity() * sizeof(v[0]) - 1) / 4096};
}

TEST(PageVector, LargeBlocksStartOnAPageAndShareNoPage) {
  // Sizes as in the DEM backend: 911 tablets x 3 doubles, x 4, x 1, one odd size, one page.
  std::vector<PageVector<double>> arrays;
  for (std::size_t n : {2733u, 3644u, 911u, 1000u, 512u, 2733u, 5000u})
    arrays.emplace_back(n, 1.0);
  for (const auto& a : arrays) EXPECT_EQ(address(a.data()) % 4096, 0u) << a.size();
  for (std::size_t x = 0; x < arrays.size(); ++x)
    for (std::size_t y = x + 1; y < arrays.size(); ++y) {
      const auto [x0, x1] = pages(arrays[x]);
      const auto [y0, y1] = pages(arrays[y]);
      EXPECT_TRUE(x1 < y0 || y1 < x0) << "blocks " << x << " and " << y << " share a page";
    }
}

TEST(PageVector, SmallBlocksGetLinesOfTheirOwn) {
  std::vector<PageVector<unsigned char>> small;
  for (int k = 0; k < 16; ++k) small.emplace_back(1 + 37 * k, 0);  // 1 .. 556 bytes
  for (const auto& s : small) EXPECT_EQ(address(s.data()) % 128, 0u) << s.size();
  for (std::size_t x = 0; x < small.size(); ++x)
    for (std::size_t y = x + 1; y < small.size(); ++y) {
      const std::uintptr_t x0 = address(small[x].data()), y0 = address(small[y].data());
      const std::uintptr_t x1 = x0 + PageAllocator<unsigned char>::rounded(small[x].capacity());
      const std::uintptr_t y1 = y0 + PageAllocator<unsigned char>::rounded(small[y].capacity());
      EXPECT_TRUE(x1 <= y0 || y1 <= x0) << "blocks " << x << " and " << y << " overlap";
    }
}

TEST(PageVector, BehavesAsAVector) {
  PageVector<int> v;
  for (int i = 0; i < 10000; ++i) v.push_back(i);  // grows through both size classes
  EXPECT_EQ(address(v.data()) % 4096, 0u);
  long long sum = 0;
  for (int x : v) sum += x;
  EXPECT_EQ(sum, 10000LL * 9999 / 2);
  PageVector<int> w(v.begin() + 10, v.begin() + 20);
  w.swap(v);
  EXPECT_EQ(v.size(), 10u);
  EXPECT_EQ(v.front(), 10);
  EXPECT_EQ(address(v.data()) % 128, 0u);
}

}  // namespace
}  // namespace drumsim
