#include "analysis/visible_area.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace drumsim {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
// Arcs narrower than this (half-width, rad) count as absent: they bound slivers of relative
// area ~1e-27, while keeping them would let rounding swap their two ends.
constexpr double kMinHalfWidth = 1e-9;

double dist(double x, double y) { return std::sqrt(x * x + y * y); }

// A monotone stand-in for atan2 in [0, 4): orders directions without trigonometry.
double pseudo_angle(double x, double y) {
  const double p = y / (std::abs(x) + std::abs(y));
  if (x < 0) return 2 - p;
  if (y < 0) return 4 + p;
  return p;
}

// Angle of a unit direction in [0, 2 pi).
double angle_of(double x, double y) {
  const double a = std::atan2(y, x);
  return a < 0 ? a + kTwoPi : a;
}

// 1/2 ∫ (x dy - y dx) along circle c, counter-clockwise from angle a0 to a1 >= a0, whose unit
// directions are (c0, s0) and (c1, s1).
double arc_integral(const Disk& c, double a0, double a1, double c0, double s0, double c1,
                    double s1) {
  return 0.5 * (c.r * c.r * std::max(0.0, a1 - a0) + c.x * c.r * (s1 - s0) - c.y * c.r * (c1 - c0));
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
  const double dz = dist(z.x, z.y);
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
    const double to_tablet = dist(d.x, d.y);
    const double to_zone = dist(d.x - z.x, d.y - z.y);
    if (to_tablet >= rt + d.r || to_zone >= z.r + d.r) continue;
    if (d.r >= to_tablet + rt || d.r >= to_zone + z.r) return 0;  // covers tablet or zone
    s.circles.push_back(d);
    s.sense.push_back(-1);
  }

  // An occluder inside another occluder (or a duplicate of an earlier one) changes nothing.
  for (std::size_t k = first_occluder; k < s.circles.size(); ++k) {
    for (std::size_t l = first_occluder; l < s.circles.size(); ++l) {
      if (l == k || s.sense[l] == 0) continue;
      // b contains a when b.r - a.r >= their distance (ties: the earlier one is kept).
      const Disk &a = s.circles[k], &b = s.circles[l];
      const double gap = b.r - a.r;
      if (gap < 0) continue;
      const double d2 = (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y);
      if (gap * gap > d2 || (gap * gap == d2 && l < k)) {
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

  // Green's theorem: on each circle, the arcs inside every inside-constraint and outside every
  // occluder, found by an angular sweep over the arcs each other circle covers.
  double area = 0;
  const int nc = static_cast<int>(s.circles.size());
  for (int k = 0; k < nc; ++k) {
    const Disk& c = s.circles[k];
    s.events.clear();
    int need_inside = 0, in_count = 0, out_count = 0;
    bool dead = false;
    for (int m = 0; m < nc && !dead; ++m) {
      if (m == k) continue;
      const Disk& o = s.circles[m];
      const double dx = o.x - c.x, dy = o.y - c.y, d = dist(dx, dy);
      // Part of circle k inside circle m: none, all, or the arc |phi - gamma| < beta.
      bool all = false, none = false;
      double cb = 0, sb = 0;
      if (d == 0) {
        all = c.r < o.r, none = !all;
      } else {
        cb = (d * d + c.r * c.r - o.r * o.r) / (2 * d * c.r);
        sb = std::sqrt(std::max(0.0, 1 - cb * cb));
        if (cb >= 1 || (cb > 0 && sb < kMinHalfWidth))
          none = true;
        else if (cb <= -1 || (cb < 0 && sb < kMinHalfWidth))
          all = true;
      }
      const bool inside_constraint = s.sense[m] > 0;
      if (none) {
        dead = inside_constraint;
        continue;
      }
      if (all) {
        dead = !inside_constraint;
        continue;
      }
      // The covered arc runs counter-clockwise from gamma - beta to gamma + beta.
      const double ux = dx / d, uy = dy / d;
      const double x0 = ux * cb + uy * sb, y0 = -ux * sb + uy * cb;
      const double x1 = ux * cb - uy * sb, y1 = ux * sb + uy * cb;
      const double p0 = pseudo_angle(x0, y0), p1 = pseudo_angle(x1, y1);
      const int type = inside_constraint ? 1 : 2;
      if (inside_constraint) ++need_inside;
      if (p0 > p1) (inside_constraint ? in_count : out_count)++;  // covers direction 0
      s.events.push_back({p0, x0, y0, +type});
      s.events.push_back({p1, x1, y1, -type});
    }
    if (dead) continue;
    if (s.events.empty()) {
      area += s.sense[k] * std::numbers::pi * c.r * c.r;
      continue;
    }
    std::sort(s.events.begin(), s.events.end(),
              [](const ArcEvent& a, const ArcEvent& b) { return a.key < b.key; });

    // Sweep from direction 0 round to 2 pi; a piece counts while every inside-constraint
    // covers it and no occluder does.
    double px = 1, py = 0, pa = 0;
    bool good = in_count == need_inside && out_count == 0;
    for (const ArcEvent& e : s.events) {
      if (good) area += s.sense[k] * arc_integral(c, pa, angle_of(e.x, e.y), px, py, e.x, e.y);
      (std::abs(e.type) == 1 ? in_count : out_count) += e.type > 0 ? 1 : -1;
      good = in_count == need_inside && out_count == 0;
      px = e.x, py = e.y;
      if (good) pa = angle_of(px, py);
    }
    if (good) area += s.sense[k] * arc_integral(c, pa, kTwoPi, px, py, 1, 0);
  }
  return std::max(0.0, area);
}

}  // namespace drumsim
