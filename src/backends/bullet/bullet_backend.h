// The Bullet rigid-body backend (double-precision Bullet 3, SI units): tablets are spheres, the
// drum a kinematic body turned every internal step, the scene's e and mu applied per pair.
// Mapping and settings: docs/bullet.md. Only this folder includes Bullet headers.
#pragma once
#include <memory>

#include "backends/backend.h"

namespace drumsim {

std::unique_ptr<Backend> make_bullet_backend(const BackendOptions& options);

}  // namespace drumsim
