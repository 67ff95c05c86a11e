// The report of `drumsim compare`: statistics over seeds per backend, relative differences
// against the first backend, bounce checks; rendered as compare.json, compare.csv, compare.md.
#include <cmath>
#include <cstdio>
#include <string>

#include "cli/compare.h"
#include "core/version.h"
#include "io/atomic_file.h"

namespace drumsim::compare {
namespace {

using nlohmann::json;

// The quantities compared, in table order. A metric is looked up in the run's compare
// diagnostics first, then in summary.json (top level, then any nested object), so analysis
// fields appear here as soon as the analysis writes them.
struct MetricDef {
  const char* key;
  const char* label;
  const char* unit;
  const char* format;  // printf format of one value
};
constexpr MetricDef kMetrics[] = {
    {"repose_angle_deg", "Repose angle (analysis)", "deg", "%.1f"},
    {"bed_surface_angle_deg", "Bed surface angle (compare diagnostic, line fit)", "deg", "%.1f"},
    {"bed_centroid_angle_deg", "Bed centroid angle (compare diagnostic)", "deg", "%.1f"},
    {"surface_time_mean_s", "Surface time T_s, mean over tablets", "s", "%.3g"},
    {"surface_time_std_s", "Surface time, sigma over tablets", "s", "%.3g"},
    {"circulation_time_mean_s", "Circulation time T_c", "s", "%.3g"},
    {"cov", "CoV of surface time (sigma / T_s)", "-", "%.3g"},
    {"fraction_never_sprayed", "Fraction never sprayed", "-", "%.3f"},
    {"wall_s", "Wall time of the rotation", "s", "%.1f"},
    {"wall_s_per_simulated_s", "Wall time per simulated second", "s/s", "%.2f"},
    {"particle_steps_per_s", "Particle-steps per wall second (backend's own steps)", "1/s",
     "%.3g"},
    {"cpu_s_per_simulated_s", "CPU time per simulated second (whole job, child processes too)",
     "s/s", "%.2f"},
    {"particle_steps_per_cpu_s", "Particle-steps per CPU second (backend's own steps)", "1/s",
     "%.3g"},
    {"step_s", "Time step the backend integrated with", "s", "%.3g"},
    {"max_overlap_ratio", "Largest overlap / radius (incl. inherited packing)", "-", "%.3f"},
    {"steady", "Seeds whose bed was steady (repose test; fraction)", "-", "%.2f"},
    {"steady_after_s", "Bed steady from (over the steady seeds)", "s", "%.2f"},
};

// Bounce-check quantities: key, label, unit, format, measured(checks), target(checks).
struct CheckDef {
  const char* key;
  const char* label;
  const char* target_label;
  const char* unit;
  const char* format;
  double (*measured)(const BounceChecks&);
  double (*target)(const BounceChecks&);
};
constexpr CheckDef kChecks[] = {
    {"drop_rebound_ratio", "Dropped tablet: rebound height / drop height", "e_wall^2", "-",
     "%.4f", [](const BounceChecks& c) { return c.drop.ratio; },
     [](const BounceChecks& c) { return c.drop.target; }},
    {"drop_restitution", "Dropped tablet: sqrt(height ratio)", "e_wall", "-", "%.4f",
     [](const BounceChecks& c) { return std::sqrt(c.drop.ratio); },
     [](const BounceChecks& c) { return std::sqrt(c.drop.target); }},
    {"head_on_restitution", "Head-on pair at 0.4 m/s: restitution", "e_tablet", "-", "%.4f",
     [](const BounceChecks& c) { return c.head_on.restitution; },
     [](const BounceChecks& c) { return c.head_on.target; }},
    {"head_on_contact_time_s", "Head-on pair: contact duration", "elastic Hertz", "s", "%.3g",
     [](const BounceChecks& c) { return c.head_on.contact_time; },
     [](const BounceChecks& c) { return c.head_on.hertz_contact_time; }},
    {"head_on_peak_overlap_ratio", "Head-on pair: peak overlap / radius", "elastic Hertz", "-",
     "%.3g", [](const BounceChecks& c) { return c.head_on.peak_overlap; },
     [](const BounceChecks& c) { return c.head_on.hertz_peak_overlap; }},
};

// A number found for `key` in a run record, or NaN: the shallowest level that has the key wins,
// even when it holds null (a NaN statistic), so a same-named nested field never stands in.
double find_number(const json& j, const std::string& key, int depth = 0) {
  if (!j.is_object() || depth > 3) return NAN;
  if (auto it = j.find(key); it != j.end()) {
    if (it->is_boolean()) return it->get<bool>() ? 1.0 : 0.0;  // (a fraction over seeds)
    return it->is_number() ? it->get<double>() : NAN;
  }
  for (const auto& [k, v] : j.items())
    if (v.is_object() && k != "compare") {
      const double x = find_number(v, key, depth + 1);
      if (std::isfinite(x)) return x;
    }
  return NAN;
}

double lookup(const RunRecord& r, const std::string& key) {
  if (r.summary.is_null()) return NAN;
  if (auto c = r.summary.find("compare"); c != r.summary.end()) {
    if (auto it = c->find(key); it != c->end() && it->is_number()) return it->get<double>();
  }
  return find_number(r.summary, key);
}

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// mean and sample standard deviation of the finite values.
json statistics(const std::vector<double>& values) {
  double sum = 0;
  int n = 0;
  json all = json::array();
  for (double v : values) {
    all.push_back(number_or_null(v));
    if (std::isfinite(v)) sum += v, ++n;
  }
  json s;
  s["n"] = n;
  s["values"] = all;
  s["mean"] = n ? json(sum / n) : json(nullptr);
  if (n >= 2) {
    double ss = 0;
    for (double v : values)
      if (std::isfinite(v)) ss += (v - sum / n) * (v - sum / n);
    s["spread"] = std::sqrt(ss / (n - 1));
  } else {
    s["spread"] = nullptr;
  }
  return s;
}

double get(const json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : NAN;
}

json relative(double value, double reference) {
  if (!std::isfinite(value) || !std::isfinite(reference) || reference == 0) return nullptr;
  return (value - reference) / std::abs(reference);
}

std::string fmt(const char* format, double v) {
  if (!std::isfinite(v)) return "missing";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A relative difference as a percentage, or as a factor once it exceeds +100 %.
std::string percent(const json& x) {
  if (!x.is_number()) return "—";
  char buf[32];
  const double r = x.get<double>();
  if (r > 1)
    std::snprintf(buf, sizeof buf, "×%.3g", 1 + r);
  else
    std::snprintf(buf, sizeof buf, "%+.1f %%", 100 * r);
  return buf;
}

std::string csv_number(const json& x) {
  if (!x.is_number()) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", x.get<double>());
  return buf;
}

}  // namespace

json build_report(const ReportInput& in) {
  const Scene& scene = *in.scene;
  json r;
  r["command"] = in.command;
  r["drumsim_version"] = version();
  r["scene"] = scene.name;
  r["scene_path"] = in.scene_path;
  r["backends"] = in.backends;
  r["reference_backend"] = in.backends.front();
  r["duration_s"] = scene.simulation.duration;
  r["interrupted"] = in.interrupted;
  r["spread"] = "sample standard deviation over seeds (n - 1); null with fewer than 2 seeds";
  r["relative_difference"] = "(backend mean - reference mean) / |reference mean|";

  // Runs.
  json runs = json::array();
  int seeds = 0;
  for (const RunRecord& run : in.runs) {
    json j;
    j["backend"] = run.backend;
    j["seed_index"] = run.seed_index;
    j["seed"] = run.seed;
    j["dir"] = run.dir;
    j["dir_kept"] = run.dir_kept;
    // (an interrupted run was "ok")
    j["interrupted"] = !run.summary.is_null() && run.summary.value("interrupted", false);
    j["ok"] = run.error.empty() && !run.summary.is_null() && !j["interrupted"].get<bool>();
    if (!run.error.empty()) j["error"] = run.error;
    if (!run.summary.is_null()) {
      for (const char* k : {"n_tablets", "simulated_s", "wall_s", "steps", "dt_s",
                            "settled_fill_fraction", "interrupted"})
        if (run.summary.contains(k)) j[k] = run.summary[k];
    }
    runs.push_back(j);
    seeds = std::max(seeds, run.seed_index + 1);
  }
  r["runs"] = runs;
  r["seeds"] = seeds;

  // Metrics: per backend statistics over seeds, relative difference against the reference.
  json metrics = json::array();
  for (const MetricDef& m : kMetrics) {
    json j;
    j["key"] = m.key;
    j["label"] = m.label;
    j["unit"] = m.unit;
    j["format"] = m.format;
    for (const std::string& b : in.backends) {
      std::vector<double> values(seeds, NAN);
      for (const RunRecord& run : in.runs)
        if (run.backend == b) values[run.seed_index] = lookup(run, m.key);
      j["backends"][b] = statistics(values);
    }
    const double ref = get(j["backends"][in.backends.front()], "mean");
    for (std::size_t k = 1; k < in.backends.size(); ++k)
      j["relative_difference"][in.backends[k]] =
          relative(get(j["backends"][in.backends[k]], "mean"), ref);
    metrics.push_back(j);
  }
  r["metrics"] = metrics;

  // Bounce checks.
  json checks = json::array();
  for (const CheckDef& c : kChecks) {
    json j;
    j["key"] = c.key;
    j["label"] = c.label;
    j["target_label"] = c.target_label;
    j["unit"] = c.unit;
    j["format"] = c.format;
    for (const auto& [b, bc] : in.checks) {
      json v;
      if (!bc.error.empty()) {
        v["error"] = bc.error;
        if (bc.not_run) v["not_run"] = true;
        v["measured"] = v["target"] = v["deviation"] = nullptr;
      } else {
        v["measured"] = number_or_null(c.measured(bc));
        v["target"] = number_or_null(c.target(bc));
        v["deviation"] = relative(c.measured(bc), c.target(bc));
      }
      v["dt_s"] = bc.dt;
      j["backends"][b] = v;
    }
    checks.push_back(j);
  }
  r["checks"] = checks;
  if (!in.checks.empty()) {
    const DropCheck& d = in.checks.front().second.drop;
    r["check_setup"] = {{"drop_height_m", d.drop_height}, {"impact_speed_m_s", d.impact_speed},
                        {"head_on_approach_speed_m_s", in.checks.front().second.head_on.approach_speed}};
  }

  // Backend settings worth recording next to the numbers.
  r["settings"]["bullet"] = {{"dt_s", scene.bullet.dt},
                             {"solver_iterations", scene.bullet.solver_iterations},
                             {"split_impulse", scene.bullet.split_impulse},
                             {"rolling_friction_m", scene.bullet.rolling_friction},
                             {"drum_shape", scene.bullet.drum_shape == BulletDrumShape::kMesh
                                                ? "mesh" : "boxes"},
                             {"wall_segments", scene.bullet.wall_segments}};
  return r;
}

void write_report(const std::string& dir, const json& r) {
  const std::vector<std::string> backends = r["backends"].get<std::vector<std::string>>();
  const std::string ref = backends.front();

  // compare.json
  write_file_atomic(dir + "/compare.json", r.dump(2) + "\n");

  // compare.csv: one row per quantity and backend.
  std::string csv = "metric,unit,backend,n,mean,spread,relative_difference_vs_" + ref +
                    ",target,deviation_from_target\n";
  for (const json& m : r["metrics"])
    for (const std::string& b : backends) {
      const json& s = m["backends"][b];
      const json rel = b == ref ? json(0.0) : m["relative_difference"][b];
      csv += m["key"].get<std::string>() + "," + m["unit"].get<std::string>() + "," + b + "," +
             std::to_string(s["n"].get<int>()) + "," + csv_number(s["mean"]) + "," +
             csv_number(s["spread"]) + "," + csv_number(rel) + ",,\n";
    }
  for (const json& c : r["checks"])
    for (const std::string& b : backends) {
      if (!c["backends"].contains(b)) continue;
      const json& v = c["backends"][b];
      const json& ref_v = c["backends"].contains(ref) ? c["backends"][ref]["measured"] : json();
      const json rel = b == ref ? json(0.0)
                                : (v["measured"].is_number() && ref_v.is_number()
                                       ? relative(v["measured"].get<double>(), ref_v.get<double>())
                                       : json(nullptr));
      csv += c["key"].get<std::string>() + "," + c["unit"].get<std::string>() + "," + b + "," +
             (v["measured"].is_number() ? "1" : "0") + "," + csv_number(v["measured"]) + ",," +
             csv_number(rel) + "," + csv_number(v["target"]) + "," + csv_number(v["deviation"]) +
             "\n";
    }
  write_file_atomic(dir + "/compare.csv", csv);

  // compare.md: the table a person reads.
  std::string md = "# drumsim compare: " + r["scene"].get<std::string>() + "\n\n";
  md += "Command: `" + r["command"].get<std::string>() + "`, drumsim " +
        r["drumsim_version"].get<std::string>() + "\n\n";
  md += "Scene `" + r["scene_path"].get<std::string>() + "`, " +
        fmt("%g", r["duration_s"].get<double>()) + " s of rotation, " +
        std::to_string(r["seeds"].get<int>()) +
        " seed(s): one settled packing per seed, shared by every backend. Values are mean ± "
        "sample standard deviation over seeds; \"missing\" = the run's summary has no such "
        "field.";
  if (r["interrupted"].get<bool>()) md += " **Interrupted: partial results.**";
  // One seed has no spread, and a short run's differences are mostly noise (a 1.5 s compare
  // showed T_c -18 % and -32 % without a word, 2026-12-17 review).
  if (r["seeds"].get<int>() < 2)
    md += "\n\n**One seed: no spread.** Differences between backends smaller than the "
          "seed-to-seed spread are noise; that spread is unknown here (on the default 10 s scene "
          "one seed's sd is ~1 % of T_s, ~1.5 % of sigma, ~3 % of T_c and 0.2 deg of the repose "
          "angle, tests/golden; shorter runs spread more). Use --seeds 3 or more to tell.";
  md += "\n\n| quantity | unit |";
  for (const std::string& b : backends) md += " " + b + " |";
  for (std::size_t k = 1; k < backends.size(); ++k) md += " " + backends[k] + " vs " + ref + " |";
  md += "\n|---|---|";
  for (std::size_t k = 0; k < 2 * backends.size() - 1; ++k) md += "---|";
  md += "\n";
  for (const json& m : r["metrics"]) {
    const char* f = m["format"].get_ref<const std::string&>().c_str();
    md += "| " + m["label"].get<std::string>() + " | " + m["unit"].get<std::string>() + " |";
    for (const std::string& b : backends) {
      const json& s = m["backends"][b];
      std::string cell = fmt(f, s["mean"].is_number() ? s["mean"].get<double>() : NAN);
      if (s["spread"].is_number()) cell += " ± " + fmt(f, s["spread"].get<double>());
      md += " " + cell + " |";
    }
    for (std::size_t k = 1; k < backends.size(); ++k)
      md.append(" ").append(percent(m["relative_difference"][backends[k]])).append(" |");
    md += "\n";
  }

  md += "\n## Bounce checks\n\nOne tablet of the scene's size and materials, no drum: dropped "
        "from " + fmt("%.3g", r.value("/check_setup/drop_height_m"_json_pointer, 0.0) * 1e3) +
        " mm onto a wall-material plane (impact " +
        fmt("%.2f", r.value("/check_setup/impact_speed_m_s"_json_pointer, 0.0)) +
        " m/s), and a head-on pair. Each cell: measured (deviation from the target). The DEM "
        "kernel is Hertz-Mindlin; Bullet resolves a contact with one velocity impulse, so its "
        "contact lasts about one step and its overlap is whatever one step leaves.\n\n";
  md += "| check | target |";
  for (const std::string& b : backends) md += " " + b + " |";
  md += "\n|---|---|";
  for (std::size_t k = 0; k < backends.size(); ++k) md += "---|";
  md += "\n";
  for (const json& c : r["checks"]) {
    const char* f = c["format"].get_ref<const std::string&>().c_str();
    std::string target = c["target_label"].get<std::string>();
    for (const std::string& b : backends)
      if (c["backends"].contains(b) && c["backends"][b]["target"].is_number()) {
        target += " = " + fmt(f, c["backends"][b]["target"].get<double>());
        break;
      }
    md += "| " + c["label"].get<std::string>() + " | " + target + " |";
    for (const std::string& b : backends) {
      if (!c["backends"].contains(b)) {
        md += " missing |";
        continue;
      }
      const json& v = c["backends"][b];
      if (v.contains("error")) {
        md += v.value("not_run", false) ? " not run |" : " failed |";
        continue;
      }
      md.append(" ")
          .append(fmt(f, v["measured"].is_number() ? v["measured"].get<double>() : NAN))
          .append(" (")
          .append(percent(v["deviation"]))
          .append(") |");
    }
    md += "\n";
  }
  for (const json& c : r["checks"]) {
    for (const std::string& b : backends)
      if (c["backends"].contains(b) && c["backends"][b].contains("error"))
        md += "\n- " + b + " checks " +
              (c["backends"][b].value("not_run", false) ? "not run: " : "failed: ") +
              c["backends"][b]["error"].get<std::string>();
    break;
  }

  md += "\n\n## Runs\n\n| backend | seed | directory | simulated s | wall s | status |\n"
        "|---|---|---|---|---|---|\n";
  for (const json& run : r["runs"]) {
    md += "| " + run["backend"].get<std::string>() + " | " +
          std::to_string(run["seed"].get<std::uint64_t>()) + " | " + run["dir"].get<std::string>() +
          (run.value("dir_kept", true) ? "" : " (not kept)") + " | " + fmt("%.3f", run.value("simulated_s", NAN)) + " | " +
          fmt("%.1f", run.value("wall_s", NAN)) + " | " +
          (run["ok"].get<bool>()              ? std::string("ok")
           : run.value("interrupted", false) ? std::string("interrupted")
                                             : "failed: " + run.value("error", "")) +
          " |\n";
  }
  const json& bs = r["settings"]["bullet"];
  md += "\nBullet settings: dt = " + fmt("%g", bs["dt_s"].get<double>()) + " s, " +
        std::to_string(bs["solver_iterations"].get<int>()) + " solver iterations, split impulse " +
        (bs["split_impulse"].get<bool>() ? "on" : "off") + ", rolling friction " +
        fmt("%g", bs["rolling_friction_m"].get<double>()) + " m, drum " +
        bs["drum_shape"].get<std::string>() + " x " +
        std::to_string(bs["wall_segments"].get<int>()) + " (docs/bullet.md).\n";
  write_file_atomic(dir + "/compare.md", md);
}

}  // namespace drumsim::compare
