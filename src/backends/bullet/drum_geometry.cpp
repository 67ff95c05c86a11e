#include "backends/bullet/drum_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace drumsim::bullet {

double drum_wall_thickness(const Model& model) { return std::max(2.0 * model.r_max, 0.002); }

namespace {

// N boxes, box k centred on the facet direction theta_k = 2 pi k / N, inner face at distance
// R_d from the axis. Each box is as wide as the facet at its *outer* face, so neighbours meet
// without a gap; the parts past the polygon vertices lie inside the neighbour, not in the drum.
void add_wall_boxes(DrumShapes& d, btCompoundShape& compound, const Model& m, int segments,
                    double thickness) {
  const double a = m.drum_radius, half_angle = std::numbers::pi / segments;
  const double half_width = (a + thickness) * std::tan(half_angle);
  auto box = std::make_unique<btBoxShape>(
      btVector3(0.5 * thickness, half_width, m.drum_half_length + thickness));
  for (int k = 0; k < segments; ++k) {
    const double theta = 2.0 * half_angle * k;
    btTransform tr;
    tr.setRotation(btQuaternion(btVector3(0, 0, 1), theta));
    tr.setOrigin(btVector3((a + 0.5 * thickness) * std::cos(theta),
                           (a + 0.5 * thickness) * std::sin(theta), 0));
    compound.addChildShape(tr, box.get());
  }
  d.owned.push_back(std::move(box));
}

// Square plates closing the drum at z = +-L/2 (inner faces exactly there).
void add_end_plates(DrumShapes& d, btCompoundShape& compound, const Model& m, double thickness) {
  const double half = m.drum_radius + thickness;
  auto plate = std::make_unique<btBoxShape>(btVector3(half, half, 0.5 * thickness));
  for (double side : {-1.0, 1.0}) {
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(btVector3(0, 0, side * (m.drum_half_length + 0.5 * thickness)));
    compound.addChildShape(tr, plate.get());
  }
  d.owned.push_back(std::move(plate));
}

// Triangle mesh: the same polygon (vertices at R_d / cos(pi/N), facets centred on theta_k), two
// triangles per facet, triangle fans for the end caps. Zero thickness.
void build_mesh(DrumShapes& d, const Model& m, int segments, bool with_end_plates) {
  const double half_angle = std::numbers::pi / segments;
  const double rv = m.drum_radius / std::cos(half_angle);
  const double h = m.drum_half_length;
  auto vertex = [&](int j, double z) {
    const double phi = (2 * j - 1) * half_angle;
    return btVector3(rv * std::cos(phi), rv * std::sin(phi), z);
  };
  d.mesh = std::make_unique<btTriangleMesh>(/*use32bitIndices=*/true, /*use4componentVertices=*/false);
  for (int j = 0; j < segments; ++j) {
    const btVector3 a0 = vertex(j, -h), a1 = vertex(j + 1, -h);
    const btVector3 b0 = vertex(j, h), b1 = vertex(j + 1, h);
    d.mesh->addTriangle(a0, a1, b1);
    d.mesh->addTriangle(a0, b1, b0);
    if (with_end_plates) {
      d.mesh->addTriangle(btVector3(0, 0, -h), a1, a0);
      d.mesh->addTriangle(btVector3(0, 0, h), b0, b1);
    }
  }
  auto shape = std::make_unique<btBvhTriangleMeshShape>(d.mesh.get(), /*quantized=*/true);
  shape->setMargin(0);
  d.shape = shape.get();
  d.owned.push_back(std::move(shape));
}

}  // namespace

DrumShapes make_drum_shapes(const Model& model, BulletDrumShape kind, int segments,
                            bool with_end_plates) {
  DrumShapes d;
  if (kind == BulletDrumShape::kMesh) {
    build_mesh(d, model, segments, with_end_plates);
    return d;
  }
  const double thickness = drum_wall_thickness(model);
  auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/true);
  add_wall_boxes(d, *compound, model, segments, thickness);
  if (with_end_plates) add_end_plates(d, *compound, model, thickness);
  d.shape = compound.get();
  d.owned.push_back(std::move(compound));
  return d;
}

}  // namespace drumsim::bullet
