#include "analysis/analysis_output.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "io/atomic_file.h"

namespace drumsim {
namespace {

// A CSV field: %.9g, or empty for NaN.
std::string field(double v, const char* fmt = "%.9g") {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}
std::string tfield(double t) { return field(t, "%.12g"); }

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json vec(const Vec3& v) { return {v.x, v.y, v.z}; }

const char* center_mode(const SprayDef& s) {
  return s.center_mode == SprayCenter::kSurface ? "surface" : "point";
}
const char* direction_mode(const SprayDef& s) {
  switch (s.direction_mode) {
    case SprayDirection::kSurfaceNormal:
      return "surface-normal";
    case SprayDirection::kVertical:
      return "vertical";
    case SprayDirection::kVector:
      break;
  }
  return "vector";
}

void write_tablets(const CoatingAnalysis& a, const std::string& path) {
  AtomicFile f(path);
  f.write(
      "id,radius_m,surface_time_s,events,mean_circulation_s,events_debounced,"
      "mean_circulation_debounced_s,first_event_s,z_start_m,z_mean_m,z_end_m\n");
  const EventCounter& e = a.events();
  const std::vector<double>& radius = a.radii();
  for (int i = 0; i < e.n(); ++i)
    f.write(std::to_string(a.ids()[i]) + "," +
            field(i < static_cast<int>(radius.size()) ? radius[i] : NAN) + "," +
            field(e.surface_time()[i]) + "," +
            std::to_string(e.events()[i]) + "," + field(e.mean_circulation(i, false)) + "," +
            std::to_string(e.events_debounced()[i]) + "," + field(e.mean_circulation(i, true)) +
            "," + tfield(e.first_event(i)) + "," + field(a.z_start(i)) + "," + field(a.z_mean(i)) +
            "," + field(a.z_end(i)) + "\n");
  f.commit();
}

void write_alpha_trace(const CoatingAnalysis& a, const std::string& path) {
  AtomicFile f(path);
  f.write("t,id,alpha\n");
  for (const AlphaTraceSample& s : a.alpha_trace())
    f.write(tfield(s.t) + "," + std::to_string(s.id) + "," + field(s.alpha) + "\n");
  f.commit();
}

void write_repose(const CoatingAnalysis& a, const std::string& path) {
  AtomicFile f(path);
  f.write(
      "t,angle_deg,angle_pca_deg,angle_chord_deg,columns,spray_cx,spray_cy,spray_cz,"
      "spray_dx,spray_dy,spray_dz,candidates,visible\n");
  for (const SurfaceSample& s : a.surface_series()) {
    const double nan = NAN;
    const Vec3 c = s.zone.valid ? s.zone.center : Vec3{nan, nan, nan};
    const Vec3 d = s.zone.valid ? s.zone.direction : Vec3{nan, nan, nan};
    f.write(tfield(s.t) + "," + field(s.fit.angle_deg) + "," + field(s.fit.angle_pca_deg) + "," +
            field(s.fit.angle_chord_deg) + "," + std::to_string(s.fit.columns) + "," + field(c.x) +
            "," + field(c.y) + "," + field(c.z) + "," + field(d.x) + "," + field(d.y) + "," +
            field(d.z) + "," + std::to_string(s.candidates) + "," + std::to_string(s.visible) +
            "\n");
  }
  f.commit();
}

void write_cov(const CoatingAnalysis& a, const std::string& path) {
  AtomicFile f(path);
  f.write("t,tau,surface_time_mean_s,surface_time_std_s,cov,fraction_never_sprayed\n");
  const double t0 = a.events().t_first();
  for (const CovSample& c : a.cov_series())
    f.write(tfield(c.t) + "," + tfield(c.t - t0) + "," + field(c.surface_time_mean) + "," +
            field(c.surface_time_std) + "," + field(c.cov) + "," + field(c.fraction_never_sprayed) +
            "\n");
  f.commit();
}

}  // namespace

void add_analysis_summary(const CoatingAnalysis& a, const CoatingReport& r, nlohmann::json& j) {
  const CoatingStats& s = r.stats;
  // The fields.
  j["repose_angle_deg"] = num(r.steady.angle_deg);
  j["steady_after_s"] = num(r.steady.after_s);
  j["surface_time_mean_s"] = num(s.surface_time_mean_s);
  j["surface_time_std_s"] = num(s.surface_time_std_s);
  j["circulation_time_mean_s"] = num(s.circulation_time_mean_s);
  j["tablets_with_2plus_events"] = s.tablets_with_2plus_events;
  j["cov"] = num(s.cov);
  j["cov_exponent"] = num(r.cov_fit.exponent);
  j["time_to_cov_10pct_s"] = num(r.time_to_cov_10pct_s);
  j["time_to_cov_5pct_s"] = num(r.time_to_cov_5pct_s);
  // What the fit says beyond the limit, and why a time is null (a user saw two nulls and no
  // reason, 2026-12-17 review).
  j["time_to_cov_10pct_extrapolated_s"] = num(r.cov_fit.x_at_unlimited(0.10));
  j["time_to_cov_5pct_extrapolated_s"] = num(r.cov_fit.x_at_unlimited(0.05));
  std::string why;
  for (const auto& [target, name] : {std::pair{0.10, "10 %"}, std::pair{0.05, "5 %"}}) {
    const std::string reason = r.cov_fit.why_no_x_at(target);
    if (!reason.empty()) why += (why.empty() ? "" : "; ") + std::string(name) + ": " + reason;
  }
  j["time_to_cov_null_reason"] = why.empty() ? nlohmann::json() : nlohmann::json(why);
  j["fraction_never_sprayed"] = num(s.fraction_never_sprayed);
  j["spray_center"] =
      r.window_samples > r.samples_without_zone ? vec(r.spray_center_mean) : nlohmann::json();
  j["spray_direction"] =
      r.window_samples > r.samples_without_zone ? vec(r.spray_direction_mean) : nlohmann::json();

  // Repose diagnostics.
  j["repose_method"] = "profile-line-fit";
  j["repose_angle_std_deg"] = num(r.steady.angle_std_deg);
  j["repose_angle_pca_deg"] = num(r.steady_pca.angle_deg);
  j["repose_angle_chord_deg"] = num(r.steady_chord.angle_deg);
  j["steady"] = r.steady.steady;
  j["repose_tolerance_deg"] = a.settings().repose_tolerance_deg;
  j["repose_window_s"] = r.repose_window_s;

  // Events, circulation (literal and debounced), CoV fit.
  j["tablets_with_fewer_than_2_events"] = s.tablets_with_fewer_events;
  j["events_mean"] = num(s.events_mean);
  j["event_duration_mean_s"] = num(s.event_duration_mean_s);
  j["debounce_s"] = a.settings().debounce;
  j["events_mean_debounced"] = num(s.events_mean_debounced);
  j["circulation_time_mean_debounced_s"] = num(s.circulation_time_mean_debounced_s);
  j["tablets_with_2plus_events_debounced"] = s.tablets_with_2plus_events_debounced;
  j["cov_prefactor"] = num(r.cov_fit.prefactor);
  j["cov_fit_r2"] = num(r.cov_fit.r2);
  j["cov_fit_from_s"] = num(r.cov_fit.from);
  j["cov_fit_to_s"] = num(r.cov_fit.to);
  j["cov_10pct_reached_s"] = num(r.cov_10pct_reached_s);
  j["cov_5pct_reached_s"] = num(r.cov_5pct_reached_s);

  // The spray zone and the window.
  j["spray_center_mode"] = center_mode(a.spray());
  j["spray_direction_mode"] = direction_mode(a.spray());
  j["spray_diameter_m"] = a.spray().diameter;
  j["spray_threshold"] = a.spray().threshold;
  j["spray_smoothing_s"] = a.spray().smoothing;
  j["spray_center_rms_m"] = num(r.spray_center_rms_m);
  j["spray_candidates_mean"] = num(r.candidates_mean);
  j["analysis_start_s"] = a.settings().start;
  j["analysis_window_s"] = s.window_s;
  j["analysis_samples"] = r.window_samples;
  j["analysis_sample_interval_s"] = num(r.sample_interval_mean_s);
  j["samples_without_zone"] = r.samples_without_zone;
  if (!r.missing_trace_ids.empty()) j["alpha_trace_missing_ids"] = r.missing_trace_ids;
  j["alpha_trace_ids"] = r.trace_ids;

  // Axial coverage.
  nlohmann::json bins = nlohmann::json::array();
  for (const AxialBin& b : r.axial_bins)
    bins.push_back({{"z_lo_m", b.z_lo},
                    {"z_hi_m", b.z_hi},
                    {"tablets", b.tablets},
                    {"fraction_sprayed", num(b.fraction_sprayed)},
                    {"surface_time_mean_s", num(b.surface_time_mean_s)}});
  j["axial_coverage"] = {{"zone_axial_extent_m", num(r.zone_axial_extent_m)},
                         {"zone_fraction_of_length", num(r.zone_fraction_of_length)},
                         {"axial_displacement_rms_m", num(r.axial_displacement_rms_m)},
                         {"bins_by_mean_z", bins}};

  // The tablets analysed (the scene's tablets.diameter is the key's value; these are the
  // tablets that ran, also from tablets.initial or a size distribution): mean and population
  // standard deviation of their diameters.
  double sum = 0, sum2 = 0;
  for (double x : a.radii()) sum += 2 * x;
  const double n = static_cast<double>(a.radii().size());
  for (double x : a.radii()) sum2 += (2 * x - sum / n) * (2 * x - sum / n);
  j["tablet_diameter_mean_m"] = n > 0 ? num(sum / n) : nullptr;
  j["tablet_diameter_std_m"] = n > 0 ? num(std::sqrt(sum2 / n)) : nullptr;

  // Cost.
  j["analysis_wall_s"] = r.wall_s;
  j["analysis_cpu_s"] = r.cpu_s;
  j["analysis_ms_per_sample"] = r.samples ? 1e3 * r.wall_s / r.samples : 0.0;
}

void write_analysis_outputs(const CoatingAnalysis& a, const std::string& dir,
                            nlohmann::json& summary) {
  write_tablets(a, dir + "/tablets.csv");
  write_alpha_trace(a, dir + "/alpha_trace.csv");
  write_repose(a, dir + "/repose.csv");
  write_cov(a, dir + "/cov.csv");
  add_analysis_summary(a, a.report(), summary);
}

}  // namespace drumsim
