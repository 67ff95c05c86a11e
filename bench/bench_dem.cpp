// DEM kernel throughput: particle-steps per second of the rotation phase of a scene, at several
// thread counts measured side by side in one process, from one shared settled packing.
//
//   drumsim_bench [SCENE] [--seconds S] [--threads 1,2,i2] [--set key=value]...
//
// Prints one line per thread count and the speed-up against the first, plus a JSON line.
// A thread count written "iN" (e.g. --threads 1,2,i2) runs N independent 1-thread simulations
// of the scene at the same time, one per std::thread, and reports their summed rate: what the
// machine gives N threads that never wait for each other, the ceiling for an N-thread run (on a
// VM whose vCPUs run at different speeds it is below N times the 1-thread figure).
// With more than one thread it also prints the cross-core round trip of a cache line before and
// after the runs (see cross_core_round_trip_ns).
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "backends/backend.h"
#include "core/error.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

namespace {

// Round trip of one cache line between two threads (two spinning std::threads, so on two
// vCPUs), in ns, median of 5 rounds of 20,000. What a boundary tablet's data costs to change
// cores; on a VM it moves with where the host puts the vCPUs, and with it the 2-thread figure.
// Negative (not measured) when the process may run on fewer than two CPUs (taskset, OpenMP
// binding): two spinning threads on one CPU would only progress by time slices.
double cross_core_round_trip_ns() {
  cpu_set_t cpus;
  if (sched_getaffinity(0, sizeof cpus, &cpus) != 0 || CPU_COUNT(&cpus) < 2) return -1;
  constexpr int kTrips = 20000;
  std::vector<double> rounds;
  for (int r = 0; r < 5; ++r) {
    alignas(64) std::atomic<int> line{0};
    std::thread other([&line] {
      for (int k = 0; k < kTrips; ++k) {
        while (line.load(std::memory_order_acquire) != 2 * k + 1) {}
        line.store(2 * k + 2, std::memory_order_release);
      }
    });
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kTrips; ++k) {
      line.store(2 * k + 1, std::memory_order_release);
      while (line.load(std::memory_order_acquire) != 2 * k + 2) {}
    }
    rounds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                     kTrips * 1e9);
    other.join();
  }
  std::sort(rounds.begin(), rounds.end());
  return rounds[rounds.size() / 2];
}

}  // namespace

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
      for (std::string t; std::getline(ss, t, ',');)  // "iN" -> -N: N independent runs
        threads.push_back(t[0] == 'i' ? -std::atoi(t.c_str() + 1) : std::atoi(t.c_str()));
    } else if (a == "--set" && k + 1 < argc) {
      sets.push_back(argv[++k]);
    } else if (a[0] != '-') {
      scene_path = a;
    } else {
      std::fprintf(stderr,
                   "usage: drumsim_bench [SCENE] [--seconds S] [--threads 1,2,i2] [--set k=v]\n");
      return 2;
    }
  }
  try {
    const Scene scene = load_scene(scene_path, sets);
    const Prepared p = prepare(scene);
    const int steps = static_cast<int>(seconds / p.model.dt);
    std::printf("scene %s: %d tablets, dt = %.3g s, %d steps (%.2f s simulated) per run\n",
                scene.name.c_str(), p.model.n, p.model.dt, steps, steps * p.model.dt);
    const bool threaded = std::any_of(threads.begin(), threads.end(), [](int t) { return t != 1; });
    auto print_round_trip = [](const char* when) {
      const double ns = cross_core_round_trip_ns();
      if (ns < 0) {
        std::printf("cross-core round trip %s: not measured (fewer than two CPUs allowed)\n", when);
      } else {
        std::printf("cross-core round trip %s: %.0f ns\n", when, ns);
      }
    };
    if (threaded) print_round_trip("before");
    double base = 0;
    std::string json = "{\"scene\":\"" + scene.name + "\",\"n\":" + std::to_string(p.model.n) +
                       ",\"dt\":" + std::to_string(p.model.dt) + ",\"runs\":[";
    // Runs `copies` simulations at once, each on its own backend with `threads` threads; returns
    // the summed rate (particle-steps/s) and each copy's wall time.
    auto timed_runs = [&](int threads, int copies) {
      std::vector<double> wall(copies);
      auto run = [&](int c) {
        BackendOptions o;
        o.threads = threads;
        auto dem = make_backend("dem", o);
        State s = p.state;
        dem->init(p.model, s);
        const auto t0 = std::chrono::steady_clock::now();
        dem->step(p.model, s, steps);
        wall[c] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      };
      std::vector<std::thread> team;
      for (int c = 1; c < copies; ++c) team.emplace_back(run, c);
      run(0);
      for (std::thread& t : team) t.join();
      double rate = 0;
      for (double w : wall) rate += p.model.n * static_cast<double>(steps) / w;
      return std::make_pair(rate, wall);
    };
    for (std::size_t k = 0; k < threads.size(); ++k) {
      const bool independent = threads[k] < 0;
      const int count = independent ? -threads[k] : threads[k];
      const auto [rate, walls] = independent ? timed_runs(1, count) : timed_runs(count, 1);
      const double wall = *std::max_element(walls.begin(), walls.end());
      if (k == 0) base = rate;
      std::string each;  // independent runs: each copy's own rate
      for (std::size_t c = 0; independent && c < walls.size(); ++c) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%s%.2f", c ? ", " : "  (each: ",
                      p.model.n * steps / walls[c] * 1e-6);
        each += buf;
      }
      if (!each.empty()) each += ")";
      std::printf("dem %s=%d  wall %.3f s  %.3f M particle-steps/s  speed-up x%.2f%s\n",
                  independent ? "independent" : "threads", count, wall, rate * 1e-6, rate / base,
                  each.c_str());
      json += std::string(k ? "," : "") + "{\"" + (independent ? "independent" : "threads") +
              "\":" + std::to_string(count) + ",\"wall_s\":" + std::to_string(wall) +
              ",\"particle_steps_per_s\":" + std::to_string(rate) + "}";
    }
    if (threaded) print_round_trip("after");
    std::printf("%s]}\n", json.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drumsim_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
