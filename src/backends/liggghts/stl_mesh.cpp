#include "backends/liggghts/stl_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace drumsim::liggghts {

int drum_facets(double drum_radius, double r_min) {
  // Corner-to-facet distance of a regular N-gon: a (1/cos(pi/N) - 1) ~ a pi^2 / (2 N^2).
  const double n = std::numbers::pi * std::sqrt(drum_radius / (2 * kMaxSagittaFraction * r_min));
  return std::max(kMinFacets, static_cast<int>(std::ceil(n)));
}

double area_equivalent_apothem(double radius, int facets) {
  // Area of the N-gon = N a^2 tan(pi/N) = pi R^2.
  const double t = std::numbers::pi / facets;
  return radius * std::sqrt(t / std::tan(t));
}

std::vector<Triangle> cylinder_mesh(double apothem, double half_length, int facets, int rings) {
  const double rv = apothem / std::cos(std::numbers::pi / facets);  // corner radius
  std::vector<Triangle> tris;
  tris.reserve(2 * static_cast<std::size_t>(facets) * rings);
  for (int k = 0; k < facets; ++k) {
    const double t0 = 2 * std::numbers::pi * k / facets;
    const double t1 = 2 * std::numbers::pi * (k + 1) / facets;
    for (int j = 0; j < rings; ++j) {
      const double z0 = -half_length + 2 * half_length * j / rings;
      const double z1 = -half_length + 2 * half_length * (j + 1) / rings;
      const Vec3 a{rv * std::cos(t0), rv * std::sin(t0), z0};
      const Vec3 b{rv * std::cos(t1), rv * std::sin(t1), z0};
      const Vec3 c{rv * std::cos(t1), rv * std::sin(t1), z1};
      const Vec3 d{rv * std::cos(t0), rv * std::sin(t0), z1};
      // Seen from the axis the quad a-b-c-d runs clockwise; reverse it for inward normals.
      tris.push_back({a, c, b});
      tris.push_back({a, d, c});
    }
  }
  return tris;
}

std::vector<Triangle> disc_mesh(double apothem, double z, int facets, bool normal_up) {
  const double rv = apothem / std::cos(std::numbers::pi / facets);
  std::vector<Triangle> tris;
  tris.reserve(facets);
  const Vec3 centre{0, 0, z};
  for (int k = 0; k < facets; ++k) {
    const double t0 = 2 * std::numbers::pi * k / facets;
    const double t1 = 2 * std::numbers::pi * (k + 1) / facets;
    const Vec3 p0{rv * std::cos(t0), rv * std::sin(t0), z};
    const Vec3 p1{rv * std::cos(t1), rv * std::sin(t1), z};
    if (normal_up)
      tris.push_back({centre, p0, p1});
    else
      tris.push_back({centre, p1, p0});
  }
  return tris;
}

std::vector<Triangle> plane_mesh(const PlaneDef& plane, const Vec3& lo, const Vec3& hi) {
  // Intersections of the plane with the 12 box edges.
  const Vec3 corner[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                          {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                          {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  const int edge[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                           {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const Vec3 n = normalized(plane.normal);
  std::vector<Vec3> pts;
  for (const auto& e : edge) {
    const double da = dot(corner[e[0]] - plane.point, n);
    const double db = dot(corner[e[1]] - plane.point, n);
    if ((da < 0) == (db < 0) || da == db) continue;
    const double s = da / (da - db);
    pts.push_back(corner[e[0]] + (corner[e[1]] - corner[e[0]]) * s);
  }
  if (pts.size() < 3) return {};
  // Order the points around their centroid, counter-clockwise about n; fan from the centroid.
  Vec3 c{};
  for (const Vec3& p : pts) c += p;
  c = c / static_cast<double>(pts.size());
  const Vec3 u = normalized(pts[0] - c);
  const Vec3 v = cross(n, u);
  std::sort(pts.begin(), pts.end(), [&](const Vec3& p, const Vec3& q) {
    return std::atan2(dot(p - c, v), dot(p - c, u)) < std::atan2(dot(q - c, v), dot(q - c, u));
  });
  pts.erase(std::unique(pts.begin(), pts.end(),
                        [](const Vec3& p, const Vec3& q) { return norm(p - q) < 1e-12; }),
            pts.end());
  std::vector<Triangle> tris;
  for (std::size_t k = 0; k < pts.size(); ++k) tris.push_back({c, pts[k], pts[(k + 1) % pts.size()]});
  return tris;
}

std::string to_ascii_stl(const std::vector<Triangle>& triangles, const std::string& name) {
  std::string out = "solid " + name + "\n";
  char buf[256];
  for (const Triangle& t : triangles) {
    const Vec3 n = t.normal();
    std::snprintf(buf, sizeof buf, "  facet normal %.9g %.9g %.9g\n    outer loop\n", n.x, n.y, n.z);
    out += buf;
    for (const Vec3* p : {&t.a, &t.b, &t.c}) {
      std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", p->x, p->y, p->z);
      out += buf;
    }
    out += "    endloop\n  endfacet\n";
  }
  out += "endsolid " + name + "\n";
  return out;
}

}  // namespace drumsim::liggghts
