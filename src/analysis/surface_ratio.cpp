#include "analysis/surface_ratio.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace drumsim {
namespace {
// A tablet whose visible fraction is below this does not occlude (its sliver changes a later
// tablet's alpha by at most this much).
constexpr double kVisibleEps = 1e-12;
}  // namespace

void perpendicular_basis(const Vec3& d, Vec3& e1, Vec3& e2) {
  // Cross with the coordinate axis least aligned with d.
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  const Vec3 a =
      (ax <= ay && ax <= az) ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  e1 = normalized(cross(d, a));
  e2 = cross(d, e1);
}

void SurfaceRatio::compute(const FrameView& f, const SprayZone& zone, std::vector<double>& alpha) {
  alpha.assign(f.n, 0.0);
  candidates_ = visible_ = 0;
  cand_.clear();
  if (!zone.valid || f.n == 0) return;

  // Project every tablet; keep those whose disk reaches the spray circle.
  Vec3 e1, e2;
  perpendicular_basis(zone.direction, e1, e2);
  const double rs = zone.radius;
  double r_max = 0;
  for (int i = 0; i < f.n; ++i) {
    const Vec3 p = Vec3::load(&f.pos[3 * i]) - zone.center;
    const double r = f.radius[i];
    const double u = dot(p, e1), v = dot(p, e2);
    if (u * u + v * v >= (rs + r) * (rs + r)) continue;
    cand_.push_back({u, v, dot(p, zone.direction), r, i});
    r_max = std::max(r_max, r);
  }
  candidates_ = static_cast<int>(cand_.size());
  if (cand_.empty()) return;

  // Nearest the nozzle first; ties by index so the order is deterministic.
  std::sort(cand_.begin(), cand_.end(), [](const Projected& a, const Projected& b) {
    return a.depth != b.depth ? a.depth < b.depth : a.index < b.index;
  });

  // Grid over the square [-(rs + r_max), rs + r_max]^2, cells one largest diameter wide.
  const double cell = 2 * r_max, lo = -(rs + r_max);
  const int nc = std::max(1, static_cast<int>(std::ceil(2 * (rs + r_max) / cell)));
  if (cells_.size() < static_cast<std::size_t>(nc * nc)) cells_.resize(nc * nc);
  for (int k = 0; k < nc * nc; ++k) cells_[k].clear();
  auto cell_of = [&](double x) {
    return std::clamp(static_cast<int>(std::floor((x - lo) / cell)), 0, nc - 1);
  };

  // Each candidate against the visible nearer ones around it.
  const Disk circle{0, 0, rs};
  for (int k = 0; k < candidates_; ++k) {
    const Projected& c = cand_[k];
    const int cx = cell_of(c.u), cy = cell_of(c.v);
    occluders_.clear();
    for (int gy = std::max(0, cy - 1); gy <= std::min(nc - 1, cy + 1); ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(nc - 1, cx + 1); ++gx)
        for (int j : cells_[gy * nc + gx]) {
          const Projected& o = cand_[j];
          const double du = o.u - c.u, dv = o.v - c.v, rr = o.r + c.r;
          if (du * du + dv * dv < rr * rr) occluders_.push_back({o.u, o.v, o.r});
        }
    const double a1 = visible_area({c.u, c.v, c.r}, circle, occluders_, scratch_);
    const double a = std::min(1.0, a1 / (std::numbers::pi * c.r * c.r));
    alpha[c.index] = a;
    if (a > kVisibleEps) {
      cells_[cy * nc + cx].push_back(k);
      ++visible_;
    }
  }
}

}  // namespace drumsim
