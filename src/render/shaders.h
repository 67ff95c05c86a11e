// GLSL programs (330 core) and the small helpers that compile them.
//   sphere   instanced impostors: a camera-facing quad per tablet, ray-cast in the fragment
//            shader to an exact sphere with its true depth (gl_FragDepth); the silhouette is
//            smoothed through alpha-to-coverage; the spray zone tints what faces the nozzle
//   surface  lit triangle meshes (drum wall, end wall, rims) and translucent spray-zone marks
// Lighting for both: one key light and one fill light fixed in view space, Blinn-Phong.
#pragma once

namespace drumsim {

unsigned build_sphere_program();  // throws RunError with the compiler log
unsigned build_surface_program();

}  // namespace drumsim
