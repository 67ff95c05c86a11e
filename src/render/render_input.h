// What the renderer draws, as plain data: one frame of tablets, the drum's geometry, the spray
// zone and optional per-tablet scalars. Nothing here depends on the analysis code: whoever has
// the spray zone and alpha / accumulated surface time (the coating analysis, or a file it wrote)
// fills these in; the uniform / id / speed colour modes need none of it.
#pragma once
#include <string>

#include "core/frame.h"
#include "core/scene.h"
#include "core/vec3.h"

namespace drumsim {

// The drum: a cylinder about z through the origin, z in [-half_length, half_length].
struct RenderDrum {
  bool enabled = true;
  double radius = 0.03;       // inner radius [m]
  double half_length = 0.03;  // [m]
  double angle = 0;           // rotation about +z [rad] (0 when unknown, e.g. from a trajectory)
  EndWalls end_walls = EndWalls::kRotating;
};

// The spray zone: a circle of `diameter` centred at `center`, normal to `direction` (the spray
// direction, pointing from the nozzle towards the bed).
struct SprayZoneView {
  bool valid = false;
  Vec3 center;               // [m]
  Vec3 direction{0, -1, 0};  // unit
  double diameter = 0;       // [m]
};

// Per-tablet scalars, indexed like the frame's tablets; null when not available.
struct TabletScalars {
  const double* alpha = nullptr;    // current surface ratio alpha in [0, 1] (n)
  const double* coating = nullptr;  // accumulated surface time so far [s] (n)
};

struct RenderInput {
  FrameView frame;
  RenderDrum drum;
  SprayZoneView spray;
  TabletScalars scalars;
};

// How to draw it.
struct RenderSettings {
  int width = 800;   // [px]
  int height = 600;  // [px]
  RenderCamera camera = RenderCamera::kEnd;
  RenderColor color = RenderColor::kId;
  // Top of the colour scale for the quantitative modes; <= 0 picks one from the data
  // (speed: the largest speed; coating: the largest accumulated time, rounded up).
  double speed_max = 0;    // [m/s]
  double coating_max = 0;  // [s]
  bool overlay = true;     // colour bar and time label
};

// Geometry of the drum of a Model.
inline RenderDrum drum_of(const Model& m, double angle = 0) {
  return {m.drum_enabled, m.drum_radius, m.drum_half_length, angle, m.end_walls};
}

// The same from a scene (for a saved run, where only the scene file describes the drum).
RenderDrum drum_from_scene(const Scene& scene);

// The spray zone when the scene fixes it without the analysis: centre given as a point and
// direction as a vector or "vertical". Invalid for "surface" / "surface-normal" (the default),
// which only the coating analysis can place.
SprayZoneView spray_zone_from_scene(const Scene& scene);

// Names used on the command line and in messages.
const char* camera_name(RenderCamera c);
const char* color_name(RenderColor c);
bool parse_camera(const std::string& s, RenderCamera& out);
bool parse_color(const std::string& s, RenderColor& out);

}  // namespace drumsim
