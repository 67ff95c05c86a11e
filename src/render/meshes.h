// Triangle meshes of the scenery, as flat interleaved arrays (x y z nx ny nz per vertex, three
// vertices per triangle, counter-clockwise seen from the side the normal points to, so back-face
// culling removes whatever faces away from the camera: the near half of the drum wall drops out
// and the camera looks into the drum).
#pragma once
#include <vector>

namespace drumsim {

struct Mesh {
  std::vector<float> data;  // (vertices x 6)
  int vertices() const { return static_cast<int>(data.size() / 6); }
};

// Inside of the cylinder wall r = radius, z in [-half_length, half_length], normals inward.
Mesh drum_wall_mesh(double radius, double half_length, int segments);
// Disk of `radius` at height z with normal (0, 0, normal_z) (normal_z = +1 or -1).
Mesh disk_mesh(double radius, double z, double normal_z, int segments);
// Torus about the z axis: ring radius `ring`, tube radius `tube`, at height z.
Mesh torus_mesh(double ring, double tube, double z, int segments, int tube_segments);
// Annulus r in [inner, 1] in the plane z = 0, normal +z (unit size, placed by a model matrix).
Mesh annulus_mesh(double inner, int segments);
// Open tube of unit radius along +z from z = 0 to z = 1, normals outward (unit size).
Mesh tube_mesh(int segments);
// Arrow along +z from z = 0 to z = 1: shaft radius `shaft`, head of length `head` and radius
// `head_radius` ending at z = 1 (unit size, placed by a model matrix).
Mesh arrow_mesh(double shaft, double head, double head_radius, int segments);

}  // namespace drumsim
