#include "render/render_input.h"

namespace drumsim {
namespace {
constexpr const char* kCameraNames[] = {"end", "oblique", "nozzle"};
constexpr const char* kColorNames[] = {"uniform", "id", "alpha", "coating", "speed"};
}  // namespace

const char* camera_name(RenderCamera c) { return kCameraNames[static_cast<int>(c)]; }
const char* color_name(RenderColor c) { return kColorNames[static_cast<int>(c)]; }

RenderDrum drum_from_scene(const Scene& sc) {
  return {sc.drum.enabled, sc.drum.diameter / 2, sc.drum.length / 2, 0.0, sc.drum.end_walls};
}

SprayZoneView spray_zone_from_scene(const Scene& sc) {
  SprayZoneView z;
  if (sc.spray.center_mode != SprayCenter::kPoint) return z;
  Vec3 d;
  if (sc.spray.direction_mode == SprayDirection::kVector)
    d = sc.spray.direction;
  else if (sc.spray.direction_mode == SprayDirection::kVertical)
    d = sc.world.gravity;
  else
    return z;
  if (!(norm(d) > 0)) return z;
  return {true, sc.spray.center, normalized(d), sc.spray.diameter};
}

bool parse_camera(const std::string& s, RenderCamera& out) {
  for (int k = 0; k < 3; ++k)
    if (s == kCameraNames[k]) return out = static_cast<RenderCamera>(k), true;
  return false;
}

bool parse_color(const std::string& s, RenderColor& out) {
  for (int k = 0; k < 5; ++k)
    if (s == kColorNames[k]) return out = static_cast<RenderColor>(k), true;
  return false;
}

}  // namespace drumsim
