# The Bullet rigid-body backend: the only folder that includes Bullet headers.
# Double precision through pkg-config (bullet-float64 adds -DBT_USE_DOUBLE_PRECISION).
add_library(drumsim_bullet bullet_backend.cpp bullet_world.cpp drum_geometry.cpp)
target_link_libraries(drumsim_bullet PUBLIC drumsim_core PRIVATE PkgConfig::BULLET64)
