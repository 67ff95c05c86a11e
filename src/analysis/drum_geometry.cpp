#include "analysis/drum_geometry.h"

#include <numbers>

namespace drumsim {

DrumGeometry drum_geometry(const Scene& scene) {
  DrumGeometry g;
  g.enabled = scene.drum.enabled;
  g.radius = 0.5 * scene.drum.diameter;
  g.half_length = 0.5 * scene.drum.length;
  g.omega = scene.drum.rpm * 2.0 * std::numbers::pi / 60.0;
  g.gravity = scene.world.gravity;
  // "Up" is the part of -g in the cross-section; a gravity along the axis leaves +y.
  const Vec3 in_plane = -(g.gravity - g.axis * dot(g.gravity, g.axis));
  if (norm(in_plane) > 1e-9 * (norm(g.gravity) + 1e-300)) g.up = normalized(in_plane);
  g.horizontal = cross(g.up, g.axis);
  return g;
}

}  // namespace drumsim
