// Triangle meshes of the drum for LIGGGHTS (`fix mesh/surface file ...` reads ASCII STL).
//
// The cylinder is a regular prism whose apothem is the area-equivalent radius of the drum, so
// the faceted drum holds exactly the analytic drum's cross-section; the facet count keeps the
// sagitta (largest gap between facet and circle) below kMaxSagittaFraction of the smallest tablet
// radius. End discs are fans from the axis that reach the prism's corners.
#pragma once
#include <string>
#include <vector>

#include "core/scene.h"
#include "core/vec3.h"

namespace drumsim::liggghts {

struct Triangle {
  Vec3 a, b, c;  // counter-clockwise seen from the side the normal points to
  Vec3 normal() const { return normalized(cross(b - a, c - a)); }
};

inline constexpr double kMaxSagittaFraction = 0.005;  // sagitta / smallest tablet radius
inline constexpr int kMinFacets = 48;

// Facets around the drum so that the sagitta is at most kMaxSagittaFraction * r_min.
int drum_facets(double drum_radius, double r_min);

// Apothem of a regular `facets`-gon with the area of a circle of `radius`.
double area_equivalent_apothem(double radius, int facets);

// Lateral surface of the drum, axis z, z in [-half_length, half_length], normals towards the
// axis. `rings` rows of facets along the axis (long thin triangles slow the mesh neighbour list).
std::vector<Triangle> cylinder_mesh(double apothem, double half_length, int facets, int rings);

// Disc at height z covering the prism of (apothem, facets); normal +z when `normal_up`.
std::vector<Triangle> disc_mesh(double apothem, double z, int facets, bool normal_up);

// The polygon where a plane cuts the box [lo, hi], as a fan; normal along plane.normal.
// Empty when the plane misses the box.
std::vector<Triangle> plane_mesh(const PlaneDef& plane, const Vec3& lo, const Vec3& hi);

// ASCII STL text.
std::string to_ascii_stl(const std::vector<Triangle>& triangles, const std::string& name);

}  // namespace drumsim::liggghts
