#include "analysis/visible_area.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace drumsim {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// 1/2 ∫ (x dy - y dx) along the arc of circle c from angle a0 to a1 (counter-clockwise).
double arc_integral(const Disk& c, double a0, double a1) {
  return 0.5 * (c.r * c.r * (a1 - a0) + c.x * c.r * (std::sin(a1) - std::sin(a0)) -
                c.y * c.r * (std::cos(a1) - std::cos(a0)));
}

// Does point (px, py) satisfy every constraint except circle `skip`? Inside constraints need
// the point strictly inside, outside constraints strictly outside.
bool point_on_region(double px, double py, int skip, const std::vector<Disk>& circles,
                     const std::vector<int>& sense) {
  for (std::size_t m = 0; m < circles.size(); ++m) {
    if (static_cast<int>(m) == skip) continue;
    const double dx = px - circles[m].x, dy = py - circles[m].y;
    const double d2 = dx * dx + dy * dy, r2 = circles[m].r * circles[m].r;
    if (sense[m] > 0 ? !(d2 < r2) : !(d2 > r2)) return false;
  }
  return true;
}

// Angles where circle k meets circle m, including tangent points (extra cuts are harmless;
// a missing cut is not, since an arc midpoint could then sit on a tangent point).
void add_crossings(const Disk& k, const Disk& m, std::vector<double>& angles) {
  const double dx = m.x - k.x, dy = m.y - k.y;
  const double d = std::hypot(dx, dy);
  const double tol = 1e-12 * (k.r + m.r);
  if (d <= tol || d > k.r + m.r + tol || d < std::abs(k.r - m.r) - tol) return;
  const double a = (d * d + k.r * k.r - m.r * m.r) / (2 * d);
  const double beta = std::acos(std::clamp(a / k.r, -1.0, 1.0));
  const double gamma = std::atan2(dy, dx);
  for (double phi : {gamma - beta, gamma + beta}) {
    phi = std::fmod(phi, kTwoPi);
    if (phi < 0) phi += kTwoPi;
    angles.push_back(phi);
  }
}

}  // namespace

double lens_area(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0;
  const double rmin = std::min(r1, r2);
  if (d <= std::abs(r1 - r2)) return std::numbers::pi * rmin * rmin;
  const double a1 = std::acos(std::clamp((d * d + r1 * r1 - r2 * r2) / (2 * d * r1), -1.0, 1.0));
  const double a2 = std::acos(std::clamp((d * d + r2 * r2 - r1 * r1) / (2 * d * r2), -1.0, 1.0));
  const double k = (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
  return r1 * r1 * a1 + r2 * r2 * a2 - 0.5 * std::sqrt(std::max(0.0, k));
}

double visible_area(const Disk& tablet, const Disk& zone, std::span<const Disk> occluders) {
  VisibleAreaScratch scratch;
  return visible_area(tablet, zone, occluders, scratch);
}

double visible_area(const Disk& tablet, const Disk& zone, std::span<const Disk> occluders,
                    VisibleAreaScratch& s) {
  // Coordinates centred on the tablet keep the Green's-theorem terms small.
  const double rt = tablet.r;
  const Disk z{zone.x - tablet.x, zone.y - tablet.y, zone.r};
  const double dz = std::hypot(z.x, z.y);
  if (dz >= rt + z.r) return 0;

  // Inside constraints: a circle that contains the other one drops out.
  s.circles.clear();
  s.sense.clear();
  const bool zone_covers_tablet = z.r >= dz + rt;
  const bool tablet_covers_zone = !zone_covers_tablet && rt >= dz + z.r;
  if (!tablet_covers_zone) s.circles.push_back({0, 0, rt}), s.sense.push_back(1);
  if (!zone_covers_tablet) s.circles.push_back(z), s.sense.push_back(1);
  const std::size_t first_occluder = s.circles.size();

  // Outside constraints: occluders that reach into both the tablet and the zone.
  for (const Disk& o : occluders) {
    const Disk d{o.x - tablet.x, o.y - tablet.y, o.r};
    const double to_tablet = std::hypot(d.x, d.y);
    const double to_zone = std::hypot(d.x - z.x, d.y - z.y);
    if (to_tablet >= rt + d.r || to_zone >= z.r + d.r) continue;
    if (d.r >= to_tablet + rt || d.r >= to_zone + z.r) return 0;  // covers tablet or zone
    s.circles.push_back(d);
    s.sense.push_back(-1);
  }

  // An occluder inside another occluder (or a duplicate of an earlier one) changes nothing.
  for (std::size_t k = first_occluder; k < s.circles.size(); ++k) {
    for (std::size_t l = first_occluder; l < s.circles.size(); ++l) {
      if (l == k || s.sense[l] == 0) continue;
      const Disk &a = s.circles[k], &b = s.circles[l];
      const double d = std::hypot(a.x - b.x, a.y - b.y);
      if (b.r > d + a.r || (b.r == d + a.r && l < k)) {
        s.sense[k] = 0;
        break;
      }
    }
  }
  std::size_t kept = first_occluder;
  for (std::size_t k = first_occluder; k < s.circles.size(); ++k)
    if (s.sense[k] != 0) s.circles[kept] = s.circles[k], s.sense[kept] = s.sense[k], ++kept;
  s.circles.resize(kept);
  s.sense.resize(kept);

  // Green's theorem over the boundary arcs of every circle.
  double area = 0;
  const int nc = static_cast<int>(s.circles.size());
  for (int k = 0; k < nc; ++k) {
    const Disk& c = s.circles[k];
    s.angles.clear();
    for (int m = 0; m < nc; ++m)
      if (m != k) add_crossings(c, s.circles[m], s.angles);
    if (s.angles.empty()) {
      // No crossings: the whole circle is on the boundary or not at all.
      if (point_on_region(c.x + c.r, c.y, k, s.circles, s.sense))
        area += s.sense[k] * std::numbers::pi * c.r * c.r;
      continue;
    }
    std::sort(s.angles.begin(), s.angles.end());
    const std::size_t na = s.angles.size();
    for (std::size_t j = 0; j < na; ++j) {
      const double a0 = s.angles[j];
      const double a1 = j + 1 < na ? s.angles[j + 1] : s.angles[0] + kTwoPi;
      if (!(a1 > a0)) continue;
      const double mid = 0.5 * (a0 + a1);
      if (point_on_region(c.x + c.r * std::cos(mid), c.y + c.r * std::sin(mid), k, s.circles,
                          s.sense))
        area += s.sense[k] * arc_integral(c, a0, a1);
    }
  }
  return std::max(0.0, area);
}

}  // namespace drumsim
