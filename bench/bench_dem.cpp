// DEM kernel throughput: particle-steps per second of the rotation phase of a scene, at several
// thread counts measured side by side in one process, from one shared settled packing.
//
//   drumsim_bench [SCENE] [--seconds S] [--threads 1,2] [--set key=value]...
//
// Prints one line per thread count and the speed-up against the first, plus a JSON line.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "backends/backend.h"
#include "core/error.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

int main(int argc, char** argv) {
  using namespace drumsim;
  std::string scene_path = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml";
  double seconds = 0.5;
  std::vector<int> threads{1, 2};
  std::vector<std::string> sets{"simulation.settle=0.5"};
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--seconds" && k + 1 < argc) {
      seconds = std::atof(argv[++k]);
    } else if (a == "--threads" && k + 1 < argc) {
      threads.clear();
      std::stringstream ss(argv[++k]);
      for (std::string t; std::getline(ss, t, ',');) threads.push_back(std::atoi(t.c_str()));
    } else if (a == "--set" && k + 1 < argc) {
      sets.push_back(argv[++k]);
    } else if (a[0] != '-') {
      scene_path = a;
    } else {
      std::fprintf(stderr, "usage: drumsim_bench [SCENE] [--seconds S] [--threads 1,2] [--set k=v]\n");
      return 2;
    }
  }
  try {
    const Scene scene = load_scene(scene_path, sets);
    const Prepared p = prepare(scene);
    const int steps = static_cast<int>(seconds / p.model.dt);
    std::printf("scene %s: %d tablets, dt = %.3g s, %d steps (%.2f s simulated) per run\n",
                scene.name.c_str(), p.model.n, p.model.dt, steps, steps * p.model.dt);
    double base = 0;
    std::string json = "{\"scene\":\"" + scene.name + "\",\"n\":" + std::to_string(p.model.n) +
                       ",\"dt\":" + std::to_string(p.model.dt) + ",\"runs\":[";
    for (std::size_t k = 0; k < threads.size(); ++k) {
      BackendOptions o;
      o.threads = threads[k];
      auto dem = make_backend("dem", o);
      State s = p.state;
      dem->init(p.model, s);
      const auto t0 = std::chrono::steady_clock::now();
      dem->step(p.model, s, steps);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = p.model.n * static_cast<double>(steps) / wall;
      if (k == 0) base = rate;
      std::printf("dem threads=%d  wall %.3f s  %.3f M particle-steps/s  speed-up x%.2f\n",
                  threads[k], wall, rate * 1e-6, rate / base);
      json += std::string(k ? "," : "") + "{\"threads\":" + std::to_string(threads[k]) +
              ",\"wall_s\":" + std::to_string(wall) +
              ",\"particle_steps_per_s\":" + std::to_string(rate) + "}";
    }
    std::printf("%s]}\n", json.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drumsim_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
