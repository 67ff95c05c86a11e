#include "render/meshes.h"

#include <cmath>

#include "core/vec3.h"

namespace drumsim {
namespace {

struct Vertex {
  Vec3 p, n;
};

// Appends a triangle, flipping its winding if needed so it is counter-clockwise seen from the
// side its vertex normals point to.
void tri(Mesh& m, Vertex a, Vertex b, Vertex c) {
  const Vec3 g = cross(b.p - a.p, c.p - a.p);
  if (dot(g, a.n + b.n + c.n) < 0) std::swap(b, c);
  for (const Vertex& v : {a, b, c})
    m.data.insert(m.data.end(), {float(v.p.x), float(v.p.y), float(v.p.z), float(v.n.x),
                                 float(v.n.y), float(v.n.z)});
}

void quad(Mesh& m, Vertex a, Vertex b, Vertex c, Vertex d) {
  tri(m, a, b, c);
  tri(m, a, c, d);
}

double angle(int k, int n) { return 2 * M_PI * k / n; }

}  // namespace

Mesh drum_wall_mesh(double r, double h, int n) {
  Mesh m;
  for (int k = 0; k < n; ++k) {
    const double a0 = angle(k, n), a1 = angle(k + 1, n);
    const Vec3 n0{-std::cos(a0), -std::sin(a0), 0}, n1{-std::cos(a1), -std::sin(a1), 0};
    const Vec3 p0 = -r * n0, p1 = -r * n1;
    quad(m, {p0 + Vec3{0, 0, -h}, n0}, {p1 + Vec3{0, 0, -h}, n1}, {p1 + Vec3{0, 0, h}, n1},
         {p0 + Vec3{0, 0, h}, n0});
  }
  return m;
}

Mesh disk_mesh(double r, double z, double nz, int n) {
  Mesh m;
  const Vec3 nrm{0, 0, nz};
  for (int k = 0; k < n; ++k) {
    const double a0 = angle(k, n), a1 = angle(k + 1, n);
    tri(m, {{0, 0, z}, nrm}, {{r * std::cos(a0), r * std::sin(a0), z}, nrm},
        {{r * std::cos(a1), r * std::sin(a1), z}, nrm});
  }
  return m;
}

Mesh torus_mesh(double ring, double tube, double z, int n, int nt) {
  Mesh m;
  auto vertex = [&](int k, int j) {
    const double a = angle(k, n), b = angle(j, nt);
    const Vec3 radial{std::cos(a), std::sin(a), 0};
    const Vec3 nrm = radial * std::cos(b) + Vec3{0, 0, std::sin(b)};
    return Vertex{radial * ring + nrm * tube + Vec3{0, 0, z}, nrm};
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < nt; ++j)
      quad(m, vertex(k, j), vertex(k + 1, j), vertex(k + 1, j + 1), vertex(k, j + 1));
  return m;
}

Mesh annulus_mesh(double inner, int n) {
  Mesh m;
  const Vec3 nrm{0, 0, 1};
  for (int k = 0; k < n; ++k) {
    const Vec3 d0{std::cos(angle(k, n)), std::sin(angle(k, n)), 0};
    const Vec3 d1{std::cos(angle(k + 1, n)), std::sin(angle(k + 1, n)), 0};
    quad(m, {d0 * inner, nrm}, {d1 * inner, nrm}, {d1, nrm}, {d0, nrm});
  }
  return m;
}

Mesh tube_mesh(int n) {
  Mesh m;
  for (int k = 0; k < n; ++k) {
    const Vec3 d0{std::cos(angle(k, n)), std::sin(angle(k, n)), 0};
    const Vec3 d1{std::cos(angle(k + 1, n)), std::sin(angle(k + 1, n)), 0};
    quad(m, {d0, d0}, {d1, d1}, {d1 + Vec3{0, 0, 1}, d1}, {d0 + Vec3{0, 0, 1}, d0});
  }
  return m;
}

Mesh arrow_mesh(double shaft, double head, double head_r, int n) {
  Mesh m;
  const double zh = 1 - head;
  const double slope = head_r / head;  // cone normal tilt
  for (int k = 0; k < n; ++k) {
    const Vec3 d0{std::cos(angle(k, n)), std::sin(angle(k, n)), 0};
    const Vec3 d1{std::cos(angle(k + 1, n)), std::sin(angle(k + 1, n)), 0};
    // Shaft side, then the head's base ring and cone.
    quad(m, {d0 * shaft, d0}, {d1 * shaft, d1}, {d1 * shaft + Vec3{0, 0, zh}, d1},
         {d0 * shaft + Vec3{0, 0, zh}, d0});
    tri(m, {{0, 0, zh}, {0, 0, -1}}, {d0 * head_r + Vec3{0, 0, zh}, {0, 0, -1}},
        {d1 * head_r + Vec3{0, 0, zh}, {0, 0, -1}});
    const Vec3 c0 = normalized(d0 + Vec3{0, 0, slope}), c1 = normalized(d1 + Vec3{0, 0, slope});
    tri(m, {d0 * head_r + Vec3{0, 0, zh}, c0}, {d1 * head_r + Vec3{0, 0, zh}, c1},
        {{0, 0, 1}, normalized(c0 + c1)});
  }
  return m;
}

}  // namespace drumsim
