#include "sim/fill.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>

#include "core/error.h"

namespace drumsim {
namespace {

// Lattice sites the random fill may scan (a few seconds' work; see make_random_fill).
constexpr double kMaxFillSites = 2e8;

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform() { return static_cast<double>(gen() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {  // Box-Muller
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.141592653589793 * u2);
  }
};

// The random fill's lattices, widest first (see make_random_fill): spacing and jitter (per
// axis, at most) in r_max; spacing - 2 jitter = 2.02, a gap of at least 0.02 r_max.
struct Lattice {
  double spacing, jitter;
};
constexpr Lattice kLattices[] = {{2.2, 0.09}, {2.1, 0.04}, {2.05, 0.015}, {2.03, 0.005}};

struct Site { double x, y, z, key; };
constexpr auto higher = [](const Site& p, const Site& q) { return p.key < q.key; };

// Lattice sites of spacing a inside the container, with one random offset for the whole
// lattice: the `count` lowest (along gravity; ties in random order) into `sites`, as a heap.
// Returns how many sites there are in all; -1, leaving `sites` as they are, when there would be
// too many to scan and `sites` holds an earlier (wider) lattice's.
std::int64_t scan_sites(const Scene& scene, int count, double a, double margin, Rng& rng,
                        std::vector<Site>& sites) {
  double lo[3], hi[3];
  if (scene.drum.enabled) {
    const double rd = 0.5 * scene.drum.diameter, hl = 0.5 * scene.drum.length;
    lo[0] = lo[1] = -rd; hi[0] = hi[1] = rd;
    lo[2] = -hl; hi[2] = hl;
  } else {
    // No drum: a cube of sites above the origin big enough for the count.
    const double side = a * std::ceil(std::cbrt(static_cast<double>(count)) + 1);
    lo[0] = lo[2] = -0.5 * side; hi[0] = hi[2] = 0.5 * side;
    lo[1] = margin; hi[1] = margin + side;
  }
  // The scan visits every lattice site of the box: a 10 m drum of 4 mm tablets has ~10^10
  // (it ran out of memory, holding them all, after minutes of ignoring Ctrl-C).
  double box_sites = 1;
  for (int d = 0; d < 3; ++d) box_sites *= (hi[d] - lo[d]) / a + 2;
  if (!(box_sites <= kMaxFillSites)) {
    if (!sites.empty()) return -1;  // a tighter lattice than one scanned before
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "drum: the random fill would scan %.2g lattice sites of %.3g m (a box "
                  "%.3g x %.3g x %.3g m; at most %.0e): give tablets.initial, or a smaller "
                  "drum or larger tablets",
                  box_sites, a, hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], kMaxFillSites);
    throw InputError(where_given(scene, {"drum.diameter", "drum.length", "tablets.diameter"}) +
                     buf);
  }
  double offset[3];
  for (double& o : offset) o = a * rng.uniform();
  // Lowest sites first (along gravity), ties in random order: the `count` lowest are kept in a
  // max-heap as the scan finds them (memory for count sites, not for all of them); the keys
  // take one random number per site in scan order, as when they were all kept and sorted.
  sites.clear();
  sites.reserve(static_cast<std::size_t>(count));
  std::int64_t found = 0;
  const Vec3 g = norm(scene.world.gravity) > 0 ? normalized(scene.world.gravity) : Vec3{0, -1, 0};
  const double rd_in = 0.5 * scene.drum.diameter - margin;
  const double hl_in = 0.5 * scene.drum.length - margin;
  for (double z = lo[2] + offset[2] - a; z <= hi[2]; z += a)
    for (double y = lo[1] + offset[1] - a; y <= hi[1]; y += a)
      for (double x = lo[0] + offset[0] - a; x <= hi[0]; x += a) {
        if (scene.drum.enabled) {
          if (std::hypot(x, y) > rd_in || std::abs(z) > hl_in) continue;
        } else if (x < lo[0] || x > hi[0] || y < lo[1] || y > hi[1] || z < lo[2] || z > hi[2]) {
          continue;
        }
        bool clear = true;  // and on the tablets' side of every plane (normals are unit)
        for (const PlaneDef& p : scene.planes)
          clear = clear && dot(Vec3{x, y, z} - p.point, p.normal) >= margin;
        if (!clear) continue;
        ++found;
        const Site site{x, y, z, dot(Vec3{x, y, z}, g) * -1.0 + 1e-9 * a * rng.uniform()};
        if (static_cast<int>(sites.size()) < count) {
          sites.push_back(site);
          std::push_heap(sites.begin(), sites.end(), higher);
        } else if (count > 0 && site.key < sites.front().key) {
          std::pop_heap(sites.begin(), sites.end(), higher);
          sites.back() = site;
          std::push_heap(sites.begin(), sites.end(), higher);
        }
      }
  return found;
}

// The fill for tablets of different sizes that no lattice holds (a lattice is spaced by the
// largest tablet, so it holds (r_mean / r_max)^3 as many): random sequential addition with each
// tablet's own radius. Tablets are placed largest first, each at uniformly random points of the
// drum below a height h_top (along gravity) until one keeps a gap of 0.02 r_max to every placed
// tablet and to the walls and planes; after kTries such points without a place h_top rises by
// r_max / 2. It starts where a bed of solid fraction 0.38 would end (`mixed`), or 2.5 r_max
// above the drum's lowest point.
// The bed so built is about as dense as random addition gets (~0.38 solid fraction below
// h_top), close to where it settles. Positions go to `pos` by tablet index; returns how many
// were placed (all, or fewer when even the whole drum holds no more).
int place_by_size(const Scene& scene, const std::vector<double>& radius, double r_max, Rng& rng,
                  bool mixed, std::vector<double>& pos) {
  constexpr int kTries = 400;
  const int n = static_cast<int>(radius.size());
  const double rd = 0.5 * scene.drum.diameter, hl = 0.5 * scene.drum.length;
  const double gap = 0.02 * r_max;
  const Vec3 g = norm(scene.world.gravity) > 0 ? normalized(scene.world.gravity) : Vec3{0, -1, 0};
  const double reach = rd * std::hypot(g.x, g.y) + hl * std::abs(g.z);  // heights in [-reach, reach]
  // Placed tablets by cell (cells >= 2 r_max + gap, so neighbours are in the 27 around).
  const double cell = 2 * r_max + gap;
  const int dims[3] = {static_cast<int>(2 * rd / cell) + 1, static_cast<int>(2 * rd / cell) + 1,
                       static_cast<int>(2 * hl / cell) + 1};
  const double lo[3] = {-rd, -rd, -hl};
  std::vector<int> head(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], -1), next(n, -1);
  auto cell_of = [&](const Vec3& x, int d) {
    const double c[3] = {x.x, x.y, x.z};
    return std::clamp(static_cast<int>((c[d] - lo[d]) / cell), 0, dims[d] - 1);
  };
  // Largest first: a random order jams sooner (a 10 % spread at fill 0.5 found no room) and
  // left a 25 % spread at fill 0.3 not at rest after 10 s of settling.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return radius[a] > radius[b]; });
  pos.assign(3 * static_cast<std::size_t>(n), 0.0);
  // `mixed`: the region starts as tall as a bed of solid fraction kStartFraction, so the
  // largest tablets, placed first, spread through all of it; grown from the bottom instead
  // (!mixed, which packs denser), they line the bottom and the bed starts sorted by size
  // (2026-12-17 review). The region's volume below a height, on a fixed grid of points.
  constexpr double kStartFraction = 0.38;
  double solid = 0;
  for (double r : radius) solid += 4.0 / 3.0 * 3.141592653589793 * r * r * r;
  constexpr int kGrid = 48;
  std::vector<double> heights;
  for (int a = 0; a < kGrid; ++a)
    for (int b = 0; b < kGrid; ++b)
      for (int c = 0; c < kGrid; ++c) {
        const Vec3 x{rd * (2 * (a + 0.5) / kGrid - 1), rd * (2 * (b + 0.5) / kGrid - 1),
                     hl * (2 * (c + 0.5) / kGrid - 1)};
        bool inside = std::hypot(x.x, x.y) <= rd;
        for (const PlaneDef& p : scene.planes) inside = inside && dot(x - p.point, p.normal) >= 0;
        if (inside) heights.push_back(-dot(x, g));
      }
  std::sort(heights.begin(), heights.end());
  const double point_volume = 8 * rd * rd * hl / (static_cast<double>(kGrid) * kGrid * kGrid);
  const std::size_t needed =
      std::min(heights.size(), static_cast<std::size_t>(solid / kStartFraction / point_volume));
  double h_top = -reach + 2.5 * r_max;
  if (mixed && needed) h_top = std::max(h_top, heights[needed - 1]);
  int placed = 0;
  for (const int i : order) {
    const double r = radius[i];
    bool done = false;
    while (!done) {
      for (int tries = 0, draws = 0; tries < kTries && draws < 1000 * kTries && !done; ++draws) {
        const Vec3 x{rd * (2 * rng.uniform() - 1), rd * (2 * rng.uniform() - 1),
                     hl * (2 * rng.uniform() - 1)};
        if (-dot(x, g) > h_top || std::hypot(x.x, x.y) > rd - r - gap ||
            std::abs(x.z) > hl - r - gap)
          continue;
        bool clear = true;
        for (const PlaneDef& p : scene.planes) clear = clear && dot(x - p.point, p.normal) >= r + gap;
        if (!clear) continue;
        ++tries;  // a point in the region: does it keep its gap?
        const int c[3] = {cell_of(x, 0), cell_of(x, 1), cell_of(x, 2)};
        for (int dz = -1; dz <= 1 && clear; ++dz)
          for (int dy = -1; dy <= 1 && clear; ++dy)
            for (int dx = -1; dx <= 1 && clear; ++dx) {
              const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
              if (cx < 0 || cy < 0 || cz < 0 || cx >= dims[0] || cy >= dims[1] || cz >= dims[2])
                continue;
              for (int j = head[(static_cast<std::size_t>(cz) * dims[1] + cy) * dims[0] + cx];
                   j >= 0 && clear; j = next[j]) {
                const Vec3 d = x - Vec3{pos[3 * j], pos[3 * j + 1], pos[3 * j + 2]};
                const double min = r + radius[j] + gap;
                clear = dot(d, d) >= min * min;
              }
            }
        if (!clear) continue;
        x.store(&pos[3 * static_cast<std::size_t>(i)]);
        const std::size_t k = (static_cast<std::size_t>(c[2]) * dims[1] + c[1]) * dims[0] + c[0];
        next[i] = head[k];
        head[k] = i;
        done = true;
      }
      if (done) break;
      if (h_top >= reach) return placed;  // the whole drum tried
      h_top += 0.5 * r_max;
    }
    ++placed;
  }
  return placed;
}

}  // namespace

TabletSet make_random_fill(const Scene& scene, int count, std::uint64_t seed) {
  // (every such run failed while settling: the lattice reaches to 1.2 r_max of the ends)
  if (scene.drum.enabled && scene.drum.end_walls == EndWalls::kNone)
    throw InputError(where_given(scene, {"drum.end_walls"}) +
                     "drum.end_walls = \"none\": the random fill reaches the drum's open ends, "
                     "and its tablets would fall out while the bed settles; give end walls, or "
                     "place the tablets with tablets.initial");
  Rng rng(seed);
  const double r_mean = 0.5 * scene.tablets.diameter;
  const double r_sd = 0.5 * scene.tablets.diameter_std;

  // Radii: normal, truncated at +-2 sigma and to [0.5, 1.5] x mean.
  std::vector<double> radius(count, r_mean);
  if (r_sd > 0)
    for (double& r : radius) {
      do {
        r = r_mean + r_sd * rng.normal();
      } while (std::abs(r - r_mean) > 2 * r_sd || r < 0.5 * r_mean || r > 1.5 * r_mean);
    }
  const double r_max = count ? *std::max_element(radius.begin(), radius.end()) : r_mean;

  // Lattice sites inside the container (scan_sites): 2.2 r_max apart unless the tablets do not
  // fit, then the first of kLattices that holds them (a fill of 0.6 in the default drum needs
  // 2.05); the jitter shrinks with the spacing.
  const double margin = 1.2 * r_max;  // > r_max + sqrt(3) jitter: clear of the walls
  std::vector<Site> sites;
  double jitter = 0, spacing = 0;
  std::int64_t found = 0;
  for (const Lattice& lattice : kLattices) {
    const std::int64_t n = scan_sites(scene, count, lattice.spacing * r_max, margin, rng, sites);
    if (n < 0) break;  // too many sites to scan: "do not fit" with the last lattice's count
    found = n;
    jitter = lattice.jitter * r_max;
    spacing = lattice.spacing;
    if (found >= count) break;
  }
  // Tablets of different sizes that no lattice holds: placed by their own sizes instead.
  std::vector<double> by_size;
  int placed_by_size = -1;
  if (found < count && scene.drum.enabled && r_sd > 0) {
    placed_by_size = place_by_size(scene, radius, r_max, rng, true, by_size);  // sizes mixed
    if (placed_by_size < count)  // jammed: from the bottom up, denser but sorted by size
      placed_by_size = place_by_size(scene, radius, r_max, rng, false, by_size);
  }
  char tightest[64];
  std::snprintf(tightest, sizeof tightest, "%.3g", spacing);
  const std::string by_size_note =
      placed_by_size < 0 ? ""
                         : ", and placing them by their own sizes found room for " +
                               std::to_string(placed_by_size);
  if (found < count && placed_by_size < count)
    throw InputError(
        where_given(scene, {"tablets.count", "tablets.fill"}) + "tablets: " +
        std::to_string(count) + " tablets do not fit " +
        (scene.drum.enabled
             ? "into the drum (" + std::to_string(found) +
                   " places inside the drum and its planes on the random fill's tightest "
                   "lattice, " + tightest + " r_max apart" + by_size_note +
                   "); lower tablets.count or "
                   "tablets.fill, or give tablets.initial"
             : "on the tablets' side of the planes (" + std::to_string(found) +
                   " places in the fill cube above the origin that the count sizes); move the "
                   "planes or give tablets.initial"));

  TabletSet t;
  t.id.resize(count);
  std::iota(t.id.begin(), t.id.end(), 0);
  t.radius = radius;
  t.vel.assign(3 * count, 0.0);
  t.omega.assign(3 * count, 0.0);
  if (placed_by_size == count) {
    t.pos = std::move(by_size);
    return t;
  }
  std::sort(sites.begin(), sites.end(), higher);
  t.pos.resize(3 * count);
  for (int i = 0; i < count; ++i) {
    t.pos[3 * i] = sites[i].x + jitter * (2 * rng.uniform() - 1);
    t.pos[3 * i + 1] = sites[i].y + jitter * (2 * rng.uniform() - 1);
    t.pos[3 * i + 2] = sites[i].z + jitter * (2 * rng.uniform() - 1);
  }
  return t;
}

}  // namespace drumsim
