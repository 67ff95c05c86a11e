// Shared pieces of the LIGGGHTS tests: the settled default scene (prepared once per process),
// temporary directories, the skip when LIGGGHTS is not installed.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "backends/liggghts/liggghts_backend.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

namespace drumsim::test {

// The default scene (911 tablets, settled by the DEM kernel), with extra --set overrides.
inline const Prepared& default_prepared() {
  static const Prepared p =
      prepare(load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml"));
  return p;
}

inline Scene default_scene(const std::vector<std::string>& sets = {}) {
  return load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml", sets);
}

// Three tablets at rest near the bottom of the default drum, unsettled: for tests that only
// write or refuse a deck.
struct Tiny {
  Model model;
  State state;
};
inline Tiny tiny_bed() {
  const std::vector<double> radius = {0.002, 0.002, 0.002};
  Tiny t;
  t.model = compile_model(default_scene(), radius, 8.5e-5);
  TabletSet set;
  set.id = {0, 1, 2};
  set.radius = radius;
  set.pos = {0.0, -0.027, 0.0, 0.0045, -0.0265, 0.0, -0.0045, -0.0265, 0.0};
  set.vel.assign(9, 0.0);
  set.omega.assign(9, 0.0);
  t.state = make_state(set);
  return t;
}

// A fresh directory under the system temp dir, removed with its contents at scope exit.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("drumsim-liggghts-" + name + "-" + std::to_string(getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string str() const { return path.string(); }
};

}  // namespace drumsim::test

#define DRUMSIM_REQUIRE_LIGGGHTS()                                                       \
  do {                                                                                   \
    if (!drumsim::liggghts_available())                                                  \
      GTEST_SKIP() << "LIGGGHTS is not installed (no `liggghts` on PATH): apt-get "      \
                      "install liggghts, or tools/install-deps.sh";                      \
  } while (0)
