// Bullet settings study: one scene, one shared settled packing, several backend variants run
// side by side in one process (so they share the machine's load), each reported with its cost
// and what it did to the bed and the walls.
//
//   bench_bullet [SCENE] [--seconds S] [--set key=value]... --variant "k=v k=v" ...
//
// A variant is a space-separated list of scene overrides (e.g. "backend.bullet.dt=1e-3
// backend.bullet.drum_shape=\"mesh\""); the token "dem" runs the DEM kernel instead. Per variant:
// CPU seconds per simulated second, particle-steps per CPU second (the backend's own steps), the
// bed's centroid and surface angles over the second half (mean +- std over 10 ms samples), the
// worst tablet excursion beyond the drum walls / r, centres that left the drum, and the largest
// overlap the backend saw. Prints a Markdown table and one JSON line per variant.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "backends/backend.h"
#include "core/error.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

namespace drumsim {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Column tops (highest y + r per 2r column across +-0.6 R_d, median over 4r axial slices one
// diameter off the end walls), least-squares line: angle [deg], + = lifted on the +x side.
double surface_angle(const Model& m, const State& s) {
  const double r = m.r_max, rd = m.drum_radius, hl = m.drum_half_length;
  const double usable = 2 * hl - 4 * r;
  const int slices = usable > 0 ? std::max(1, static_cast<int>(usable / (4 * r))) : 1;
  const double z0 = usable > 0 ? -hl + 2 * r : -hl, len = (usable > 0 ? usable : 2 * hl) / slices;
  const int cols = static_cast<int>(1.2 * rd / (2 * r));
  std::vector<double> top(static_cast<std::size_t>(cols) * slices, -1e300);
  for (int i = 0; i < s.n; ++i) {
    const int c = static_cast<int>(std::floor((s.pos[3 * i] + 0.6 * rd) / (2 * r)));
    const int k = static_cast<int>(std::floor((s.pos[3 * i + 2] - z0) / len));
    if (c < 0 || c >= cols || k < 0 || k >= slices) continue;
    double& t = top[static_cast<std::size_t>(c) * slices + k];
    t = std::max(t, s.pos[3 * i + 1] + m.radius[i]);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (int c = 0; c < cols; ++c) {
    std::vector<double> v;
    for (int k = 0; k < slices; ++k)
      if (top[static_cast<std::size_t>(c) * slices + k] > -1e299)
        v.push_back(top[static_cast<std::size_t>(c) * slices + k]);
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    const double x = -0.6 * rd + (c + 0.5) * 2 * r, y = v[v.size() / 2];
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  return n >= 3 ? std::atan((n * sxy - sx * sy) / (n * sxx - sx * sx)) * kDeg : NAN;
}

double centroid_angle(const State& s) {
  double x = 0, y = 0;
  for (int i = 0; i < s.n; ++i) x += s.pos[3 * i], y += s.pos[3 * i + 1];
  return std::atan2(x, -y) * kDeg;
}

struct Stats {
  double mean = 0, sd = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x / v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean) / v.size();
  s.sd = std::sqrt(s.sd);
  return s;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string w; ss >> w;) out.push_back(w);
  return out;
}

}  // namespace
}  // namespace drumsim

int main(int argc, char** argv) {
  using namespace drumsim;
  std::string scene_path = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml";
  double seconds = 2.0;
  std::vector<std::string> sets, variants;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--seconds" && k + 1 < argc)
      seconds = std::atof(argv[++k]);
    else if (a == "--set" && k + 1 < argc)
      sets.push_back(argv[++k]);
    else if (a == "--variant" && k + 1 < argc)
      variants.push_back(argv[++k]);
    else if (a[0] != '-')
      scene_path = a;
    else {
      std::fprintf(stderr, "usage: bench_bullet [SCENE] [--seconds S] [--set k=v]... "
                           "--variant \"k=v ...\"...\n");
      return 2;
    }
  }
  if (variants.empty()) variants = {"dem", ""};
  try {
    const Scene base = load_scene(scene_path, sets);
    const Prepared p = prepare(base);
    const int chunk = std::max(1, static_cast<int>(std::lround(0.01 / p.model.dt)));
    const int chunks = std::max(1, static_cast<int>(std::lround(seconds / (chunk * p.model.dt))));
    std::printf("scene %s: %d tablets, %.2f s of rotation from one settled packing (seed %llu)\n\n",
                base.name.c_str(), p.model.n, chunks * chunk * p.model.dt,
                static_cast<unsigned long long>(base.simulation.seed));
    std::printf("| variant | CPU s / sim s | particle-steps / CPU s | centroid deg | surface deg "
                "| wall excursion / r | centres out | max overlap / r |\n"
                "|---|---|---|---|---|---|---|---|\n");
    std::string json;
    for (const std::string& v : variants) {
      std::vector<std::string> vs = sets;
      bool dem = false;
      for (const std::string& w : split(v)) (w == "dem" ? dem = true : (vs.push_back(w), false));
      const Scene scene = load_scene(scene_path, vs);
      const Model model = compile_model(scene, p.model.radius, p.model.dt);
      State s = p.state;
      BackendOptions o;
      o.bullet = scene.bullet;
      auto backend = make_backend(dem ? "dem" : "bullet", o);
      std::vector<double> cen, sur;
      double excursion = -1;
      int out = 0;
      std::string error;
      const std::clock_t c0 = std::clock();
      try {
        backend->init(model, s);
        for (int c = 0; c < chunks; ++c) {
          backend->step(model, s, chunk);
          for (int i = 0; i < s.n; ++i) {
            const double x = s.pos[3 * i], y = s.pos[3 * i + 1], z = s.pos[3 * i + 2];
            const double r = model.radius[i], rho = std::hypot(x, y);
            excursion = std::max({excursion, (rho + r - model.drum_radius) / r,
                                  (std::abs(z) + r - model.drum_half_length) / r});
            if (rho > model.drum_radius) ++out;
          }
          if (2 * c >= chunks) cen.push_back(centroid_angle(s)), sur.push_back(surface_angle(model, s));
        }
      } catch (const std::exception& e) {
        error = e.what();
      }
      const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      const double sim = s.time, step = dem ? model.dt : scene.bullet.dt;
      const Stats ce = stats(cen), su = stats(sur);
      const std::string name = dem ? "dem" : (v.empty() ? "bullet (scene)" : v);
      std::printf("| %s | %.2f | %.3g | %.1f ± %.1f | %.1f ± %.1f | %.3f | %d | %.3f |%s\n",
                  name.c_str(), cpu / sim, model.n * (sim / step) / cpu, ce.mean, ce.sd, su.mean,
                  su.sd, excursion, out, backend->max_overlap_ratio(),
                  error.empty() ? "" : (" FAILED: " + error).c_str());
      std::fflush(stdout);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "{\"variant\":\"%s\",\"cpu_per_sim\":%.4g,\"centroid\":%.3f,\"surface\":%.3f,"
                    "\"excursion\":%.4f,\"out\":%d,\"max_overlap\":%.4f,\"ok\":%s}\n",
                    name.c_str(), cpu / sim, ce.mean, su.mean, excursion, out,
                    backend->max_overlap_ratio(), error.empty() ? "true" : "false");
      json += buf;
    }
    std::printf("\n%s", json.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_bullet: %s\n", e.what());
    return 1;
  }
  return 0;
}
