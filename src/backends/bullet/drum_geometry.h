// Collision shapes of the drum for Bullet: the cylinder wall as a compound of boxes or as a
// triangle mesh, plus end plates when they turn with the drum. Both are regular polygons whose
// inner faces lie at the drum radius (apothem = R_d), so a tablet never sits farther out than
// the analytic cylinder of the DEM kernel by more than R_d (1/cos(pi/N) - 1).
#pragma once
#include <memory>
#include <vector>

#include <btBulletCollisionCommon.h>

#include "core/model.h"

namespace drumsim::bullet {

// Shapes own their children through `owned`; `shape` is the one to give the drum body.
struct DrumShapes {
  btCollisionShape* shape = nullptr;
  std::vector<std::unique_ptr<btCollisionShape>> owned;
  std::unique_ptr<btTriangleMesh> mesh;  // vertex storage of the mesh variant
};

// Wall thickness of the box variant and of the end plates [m]: one tablet diameter, at least
// 2 mm, so a tablet that overshoots one step still meets the box interior.
double drum_wall_thickness(const Model& model);

// with_end_plates: the flat ends at z = +-L/2 belong to the turning drum body.
DrumShapes make_drum_shapes(const Model& model, BulletDrumShape kind, int segments,
                            bool with_end_plates);

}  // namespace drumsim::bullet
