// The drum as the analysis sees it: geometry plus the cross-section frame in which the free
// surface is fitted. Built from the Scene alone, so online (during a run) and offline (from a
// trajectory) analyses use bit-identical numbers.
#pragma once
#include "core/scene.h"
#include "core/vec3.h"

namespace drumsim {

struct DrumGeometry {
  bool enabled = true;
  double radius = 0.03;       // inner radius [m]
  double half_length = 0.03;  // the drum spans z in [-half_length, half_length] [m]
  double omega = 0;           // rotation about +z [rad/s]; its sign says which side rises
  Vec3 gravity{0, -9.81, 0};  // [m/s^2]
  // Cross-section frame (unit vectors): axis = +z; up = against gravity projected onto the
  // cross-section (+y when gravity has no such component); horizontal = up x axis, the side a
  // positive rotation lifts the bed towards.
  Vec3 axis{0, 0, 1}, up{0, 1, 0}, horizontal{1, 0, 0};
};

DrumGeometry drum_geometry(const Scene& scene);

}  // namespace drumsim
