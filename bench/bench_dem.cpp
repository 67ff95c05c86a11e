// DEM kernel throughput: particle-steps per second of the rotation phase of a scene, at several
// thread counts measured side by side in one process, from one shared settled packing.
//
//   drumsim_bench [SCENE] [--seconds S] [--threads 1,2,i2,1@0,1@1] [--chunks C] [--set key=value]...
//
// Prints one line per thread count and the speed-up against the first, plus a JSON line.
// "1@C" runs one thread pinned to CPU C: on a VM whose vCPUs run at different speeds, the
// 1-thread figure depends on where it ran, and this names the place (a summary line then sets
// the 2-thread figure against the pinned runs' mean, the 1-thread speed of the CPUs it uses).
// A thread count written "iN" (e.g. --threads 1,2,i2) runs N independent 1-thread simulations
// of the scene at the same time, one per std::thread, and reports their summed rate: what the
// machine gives N threads that never wait for each other, the ceiling for an N-thread run (on a
// VM whose vCPUs run at different speeds it is below N times the 1-thread figure).
// With more than one thread it also prints the cross-core round trip of a cache line before and
// after the runs (see cross_core_round_trip_ns), and how much time the host takes from one and
// from two busy vCPUs (host_pauses).
//
// Host pauses. On some VMs the host takes a vCPU away for ~100 ms at a time when both vCPUs are
// busy (seen on this project's Firecracker VMs, 2026-12-17: two spinning threads lost 0-10 % of
// their time that way, one spinning thread ~0). A run of N threads that wait for each other
// every step stops whenever any one is paused, so it loses the union of its threads' pauses,
// which N independent runs do not. To tell this from the kernel's own scaling, each run is made
// of --chunks calls of equal length (default 100), each timed; a chunk that took more than the
// median chunk plus max(20 ms, half the median) held a pause (its excess over the median is the
// pause), and the line also gives the rate over the other chunks.
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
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

// Time the host takes from `threads` threads spinning at once, thread t pinned to the t-th CPU
// the process may use: per thread, the sum of the gaps >= 5 ms between two reads of the clock
// over `seconds`. A gap that long in a loop of clock reads is time the thread did not run.
// Empty (not measured) when the process may use fewer CPUs: threads sharing one would only
// progress by time slices, which are not the host's doing.
std::vector<double> host_pauses(int threads, double seconds) {
  cpu_set_t allowed;
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0 || CPU_COUNT(&allowed) < threads)
    return {};
  std::vector<double> lost(threads, 0.0);
  auto spin = [&](int t) {  // on a std::thread of its own: the caller's affinity stays as it is
    int cpu = -1;
    for (int c = 0, seen = 0; c < CPU_SETSIZE && cpu < 0; ++c)
      if (CPU_ISSET(c, &allowed) && seen++ == t) cpu = c;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    pthread_setaffinity_np(pthread_self(), sizeof one, &one);
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    auto last = t0;
    while (last - t0 < std::chrono::duration<double>(seconds)) {
      const auto now = Clock::now();
      const double gap = std::chrono::duration<double>(now - last).count();
      if (gap >= 5e-3) lost[t] += gap;
      last = now;
    }
  };
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t) team.emplace_back(spin, t);
  for (std::thread& t : team) t.join();
  return lost;
}

// A run's chunk wall times: the total, and the rate over the chunks without a host pause.
struct Chunks {
  std::vector<double> wall;
  std::vector<int> steps;
  double total() const {
    double w = 0;
    for (double x : wall) w += x;
    return w;
  }
  // (particle-steps/s over the chunks without a pause, chunks with one, the pauses' seconds:
  // those chunks' excess over the median). A pause: a chunk longer than the median by more than
  // max(20 ms, half the median), so a ~100 ms pause shows in chunks of any length up to ~200 ms
  // while a chunk's ordinary spread does not.
  std::tuple<double, int, double> unpaused(int n) const {
    std::vector<double> sorted = wall;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    double kept_wall = 0, kept_steps = 0, pause_s = 0;
    int paused = 0;
    for (std::size_t c = 0; c < wall.size(); ++c) {
      if (wall[c] - median > std::max(0.02, 0.5 * median)) {
        ++paused, pause_s += wall[c] - median;
      } else {
        kept_wall += wall[c], kept_steps += steps[c];
      }
    }
    return {n * kept_steps / kept_wall, paused, pause_s};
  }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace drumsim;
  std::string scene_path = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml";
  double seconds = 0.5;
  int chunks = 100;  // timed calls per run (host pauses)
  struct Run {
    int threads = 1;
    bool independent = false;  // "iN": N independent 1-thread runs at once
    int cpu = -1;              // "1@C": pinned to CPU C
  };
  std::vector<Run> runs{{1}, {2}};
  std::vector<std::string> sets{"simulation.settle=0.5"};
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--seconds" && k + 1 < argc) {
      char* end = nullptr;
      seconds = std::strtod(argv[++k], &end);
      if (end == argv[k] || *end != '\0' || !(seconds > 0 && seconds < 1e6)) {
        std::fprintf(stderr, "drumsim_bench: --seconds: '%s' is not a time in (0, 1e6) s\n",
                     argv[k]);
        return 2;
      }
    } else if (a == "--threads" && k + 1 < argc) {
      runs.clear();
      std::stringstream ss(argv[++k]);
      for (std::string t; std::getline(ss, t, ',');) {
        Run r;
        r.independent = !t.empty() && t[0] == 'i';
        r.threads = std::atoi(t.c_str() + (r.independent ? 1 : 0));
        const std::size_t at = t.find('@');
        if (at != std::string::npos) r.cpu = std::atoi(t.c_str() + at + 1);
        if (r.threads < 1 || (r.cpu >= 0 && (r.threads != 1 || r.independent))) {
          std::fprintf(stderr, "drumsim_bench: --threads: '%s' is not N, iN or 1@CPU\n",
                       t.c_str());
          return 2;
        }
        runs.push_back(r);
      }
    } else if (a == "--chunks" && k + 1 < argc) {
      char* end = nullptr;
      const long c = std::strtol(argv[++k], &end, 10);
      if (end == argv[k] || *end != '\0' || c < 1 || c > 1000000) {
        std::fprintf(stderr, "drumsim_bench: --chunks: '%s' is not a count from 1 to 1e6\n",
                     argv[k]);
        return 2;
      }
      chunks = static_cast<int>(c);
    } else if (a == "--set" && k + 1 < argc) {
      sets.push_back(argv[++k]);
    } else if (a[0] != '-') {
      scene_path = a;
    } else {
      std::fprintf(stderr,
                   "usage: drumsim_bench [SCENE] [--seconds S] [--threads 1,2,i2,1@0]"
                   " [--chunks C] [--set k=v]\n");
      return 2;
    }
  }
  try {
    const Scene scene = load_scene(scene_path, sets);
    const Prepared p = prepare(scene);
    const double step_count = seconds / p.model.dt;
    if (!(step_count >= 1 && step_count <= 1e9)) {
      std::fprintf(stderr, "drumsim_bench: --seconds %g is %.3g steps of dt = %.3g s (1 to 1e9)\n",
                   seconds, step_count, p.model.dt);
      return 2;
    }
    const int steps = static_cast<int>(step_count);
    std::printf("scene %s: %d tablets, dt = %.3g s, %d steps (%.2f s simulated) per run\n",
                scene.name.c_str(), p.model.n, p.model.dt, steps, steps * p.model.dt);
    const bool threaded = std::any_of(runs.begin(), runs.end(),
                                      [](const Run& r) { return r.threads != 1; });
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
    // Each copy's steps are taken in `chunks` timed calls.
    auto timed_runs = [&](int threads, int copies) {
      std::vector<Chunks> timed(copies);
      auto run = [&](int c) {
        BackendOptions o;
        o.threads = threads;
        auto dem = make_backend("dem", o);
        State s = p.state;
        dem->init(p.model, s);
        dem->set_contact_history(p.contacts);
        const int calls = std::min(chunks, std::max(1, steps));
        for (int k = 0; k < calls; ++k) {
          const int n = steps / calls + (k < steps % calls ? 1 : 0);
          const auto t0 = std::chrono::steady_clock::now();
          dem->step(p.model, s, n);
          timed[c].wall.push_back(
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          timed[c].steps.push_back(n);
        }
      };
      std::vector<std::thread> team;
      for (int c = 1; c < copies; ++c) team.emplace_back(run, c);
      run(0);
      for (std::thread& t : team) t.join();
      return timed;
    };
    double pinned_best[CPU_SETSIZE] = {}, best_two = 0;  // fastest per CPU; fastest 2-thread
    double pinned_unpaused[CPU_SETSIZE] = {}, best_two_unpaused = 0;  // the same without pauses
    double best_pair = 0, best_pair_unpaused = 0;  // fastest "i2": what two busy vCPUs give
    bool any_paused = false;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const bool independent = runs[k].independent;
      const int count = runs[k].threads, cpu = runs[k].cpu;
      cpu_set_t before;
      const bool pin =
          cpu >= 0 && cpu < CPU_SETSIZE && sched_getaffinity(0, sizeof before, &before) == 0;
      if (pin) {
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(cpu, &one);
        if (sched_setaffinity(0, sizeof one, &one) != 0)
          throw InputError("cannot run on CPU " + std::to_string(cpu));
      }
      const std::vector<Chunks> timed = independent ? timed_runs(1, count) : timed_runs(count, 1);
      if (pin) sched_setaffinity(0, sizeof before, &before);
      std::vector<double> walls;
      double rate = 0, rate_unpaused = 0, paused_s = 0;
      int paused = 0;
      for (const Chunks& c : timed) {
        walls.push_back(c.total());
        rate += p.model.n * static_cast<double>(steps) / c.total();
        const auto [r, np, ps] = c.unpaused(p.model.n);
        rate_unpaused += r, paused += np, paused_s += ps;
      }
      if (pin) {
        pinned_best[cpu] = std::max(pinned_best[cpu], rate);
        pinned_unpaused[cpu] = std::max(pinned_unpaused[cpu], rate_unpaused);
      }
      if (count == 2) {
        double& best = independent ? best_pair : best_two;
        double& best_unpaused = independent ? best_pair_unpaused : best_two_unpaused;
        best = std::max(best, rate);
        best_unpaused = std::max(best_unpaused, rate_unpaused);
      }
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
      const std::string where = pin ? " cpu=" + std::to_string(cpu) : "";
      std::printf("dem %s=%d%s  wall %.3f s  %.3f M particle-steps/s  speed-up x%.2f%s\n",
                  independent ? "independent" : "threads", count, where.c_str(), wall,
                  rate * 1e-6, rate / base, each.c_str());
      if (paused > 0)
        std::printf("    host paused it: %d of %zu chunks held a pause, %.3f s in all; without"
                    " those chunks %.3f M particle-steps/s\n",
                    paused, timed.size() * timed[0].wall.size(), paused_s, rate_unpaused * 1e-6);
      any_paused = any_paused || paused > 0;
      json += std::string(k ? "," : "") + "{\"" + (independent ? "independent" : "threads") +
              "\":" + std::to_string(count) + (pin ? ",\"cpu\":" + std::to_string(cpu) : "") +
              ",\"wall_s\":" + std::to_string(wall) +
              ",\"particle_steps_per_s\":" + std::to_string(rate) +
              ",\"paused_chunks\":" + std::to_string(paused) +
              ",\"pause_s\":" + std::to_string(paused_s) +
              ",\"unpaused_particle_steps_per_s\":" + std::to_string(rate_unpaused) + "}";
    }
    // The fastest 2-thread run against the 1-thread speed of the CPUs it runs on: the mean of
    // each CPU's fastest pinned run; and, with an "i2" run, against two independent runs at
    // once (the host's own ceiling for two busy vCPUs, which the threads' coupling is below).
    auto against_pinned = [&](const double* per_cpu_best, double two, double pair,
                              const char* what) {
      double mean = 0;
      int cpus = 0;
      std::string per_cpu;
      for (int c = 0; c < CPU_SETSIZE; ++c) {
        if (per_cpu_best[c] <= 0) continue;
        char buf[48];
        std::snprintf(buf, sizeof buf, " cpu%d %.3f M,", c, per_cpu_best[c] * 1e-6);
        per_cpu += buf;
        mean += per_cpu_best[c], ++cpus;
      }
      if (cpus < 2 || two <= 0) return;
      mean /= cpus;
      std::printf("%sfastest pinned 1-thread run per CPU:%s mean %.3f M; fastest 2-thread run"
                  " %.3f M = x%.2f that mean\n",
                  what, per_cpu.c_str(), mean * 1e-6, two * 1e-6, two / mean);
      if (pair > 0)
        std::printf("%stwo independent 1-thread runs at once: %.3f M = x%.2f that mean; the"
                    " 2-thread run made %.0f %% of it\n",
                    what, pair * 1e-6, pair / mean, 100 * two / pair);
    };
    against_pinned(pinned_best, best_two, best_pair, "");
    if (any_paused)
      against_pinned(pinned_unpaused, best_two_unpaused, best_pair_unpaused,
                     "without host pauses: ");
    if (threaded) {
      print_round_trip("after");
      const std::vector<double> one = host_pauses(1, 2.0), two = host_pauses(2, 2.0);
      if (two.empty()) {
        std::printf("host pauses: not measured (fewer than two CPUs allowed)\n");
      } else {
        std::printf("host pauses (>= 5 ms) in 2 s of spinning: one thread %.0f ms; two threads"
                    " %.0f and %.0f ms\n",
                    one[0] * 1e3, two[0] * 1e3, two[1] * 1e3);
      }
    }
    std::printf("%s]}\n", json.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drumsim_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
