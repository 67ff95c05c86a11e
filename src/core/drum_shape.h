// Distances to the drum's solid cylinder (axis z, centred on the origin): used to check that a
// spray beam given as a point and a direction reaches the drum at all.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/vec3.h"

namespace drumsim {

// Distance from point p to the cylinder x^2 + y^2 <= radius^2, |z| <= half_length (0 inside).
inline double distance_to_drum(const Vec3& p, double radius, double half_length) {
  const double dr = std::max(std::hypot(p.x, p.y) - radius, 0.0);
  const double dz = std::max(std::abs(p.z) - half_length, 0.0);
  return std::hypot(dr, dz);
}

// Smallest distance from the line through `point` along unit `direction` to that cylinder. The
// distance along the line is convex (the distance to a convex set of an affine function), and
// the closest point lies within the drum's bounding radius of the line's point nearest the
// origin, so a ternary search over that span finds it (to ~1e-12 of the span).
inline double line_distance_to_drum(const Vec3& point, const Vec3& direction, double radius,
                                    double half_length) {
  const double s0 = -dot(point, direction);
  const double span = std::hypot(radius, half_length) + 1.0 + norm(point + direction * s0);
  auto f = [&](double s) { return distance_to_drum(point + direction * s, radius, half_length); };
  double lo = s0 - span, hi = s0 + span;
  for (int it = 0; it < 200; ++it) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return f(0.5 * (lo + hi));
}

}  // namespace drumsim
