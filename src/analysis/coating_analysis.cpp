#include "analysis/coating_analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <numbers>
#include <numeric>
#include <string>

#include "core/error.h"

namespace drumsim {
namespace {

// Steady state: the repose angle's moving average spans two revolutions, at least this [s].
constexpr double kMinReposeWindow = 1.0;
// Axial bins of the coverage report.
constexpr int kAxialBins = 10;

}  // namespace

double canonical_time(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", t);
  return std::strtod(buf, nullptr);
}

CoatingAnalysis::CoatingAnalysis(const Scene& scene)
    : spray_(scene.spray), analysis_(scene.analysis), drum_(drum_geometry(scene)), fitter_(drum_) {}

double CoatingAnalysis::repose_window() const {
  if (analysis_.repose_window > 0) return analysis_.repose_window;
  const double revolution = drum_.omega != 0 ? 2 * std::numbers::pi / std::abs(drum_.omega) : 0;
  return std::max(kMinReposeWindow, 2 * revolution);
}

// No ids given: the three highest tablets within the spray zone's radius of the drum's axial
// middle, in the first frame (the zone sits on the middle of the bed's surface, and axial mixing
// is slow): traces with passes to show. Tablets 0, 1, 2 (the old default) lay at the bottom of
// the fill and were never sprayed in the default scene's 10 s. Indices, highest first; fewer
// than three tablets near the middle: the nearest to it fill up.
std::vector<int> CoatingAnalysis::auto_trace_tablets(const FrameView& f) const {
  std::vector<int> order(f.n);
  std::iota(order.begin(), order.end(), 0);
  const double half_zone = 0.5 * spray_.diameter;
  // The zone's axial place: the nozzle's point when one is given, else the middle (the surface
  // fit centres the zone there).
  const double z0 = spray_.center_mode == SprayCenter::kPoint ? dot(spray_.center, drum_.axis) : 0;
  auto near_middle = [&](int i) { return std::abs(f.pos[3 * i + 2] - z0) <= half_zone; };
  auto height = [&](int i) { return dot(Vec3::load(&f.pos[3 * i]), drum_.up); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (near_middle(a) != near_middle(b)) return near_middle(a);
    if (near_middle(a)) return height(a) > height(b);
    return std::abs(f.pos[3 * a + 2] - z0) < std::abs(f.pos[3 * b + 2] - z0);
  });
  order.resize(std::min<std::size_t>(order.size(), 3));
  return order;
}

double CoatingAnalysis::z_mean(int i) const {
  return window_samples_ ? z_sum_[i] / window_samples_ : NAN;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void CoatingAnalysis::add_frame(const FrameView& f) {
  if (f.radius && radius_.size() != static_cast<std::size_t>(f.n))
    radius_.assign(f.radius, f.radius + f.n);
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_seconds();
  const double t = canonical_time(f.t);

  // The first frame fixes the tablet set; later frames must match it.
  if (surface_.empty()) {
    // (A dump with NUMBER OF ATOMS 0, or a CSV with an id twice, gave statistics of nothing, or
    // of two rows for one tablet, with exit 0.)
    if (f.n == 0) throw InputError("frame at t = " + std::to_string(f.t) + " s: no tablets");
    std::map<int, int> index;
    for (int i = 0; i < f.n; ++i)
      if (!index.emplace(f.id[i], i).second)
        throw InputError("frame at t = " + std::to_string(f.t) + " s: tablet id " +
                         std::to_string(f.id[i]) + " appears twice");
    ids_.assign(f.id, f.id + f.n);
    events_.reset(f.n, spray_.threshold, analysis_.debounce);
    z_start_.assign(f.n, 0.0), z_end_.assign(f.n, 0.0), z_sum_.assign(f.n, 0.0);
    for (int id : analysis_.alpha_trace_ids) {
      const auto it = index.find(id);
      if (it == index.end())
        missing_trace_ids_.push_back(id);
      else
        trace_index_.push_back(it->second);
    }
    if (analysis_.alpha_trace_ids.empty()) trace_index_ = auto_trace_tablets(f);
  } else {
    if (f.n != static_cast<int>(ids_.size()) ||
        (f.n > 0 && std::memcmp(f.id, ids_.data(), sizeof(int) * f.n) != 0))
      throw InputError("frame at t = " + std::to_string(f.t) +
                       " s: the tablets differ from the first frame (count, ids or order)");
    if (!(t > t_prev_))
      throw InputError("frame at t = " + std::to_string(f.t) +
                       " s: times must increase (previous frame at t = " + std::to_string(t_prev_) +
                       " s)");
  }

  // Surface, zone, alpha.
  SurfaceSample s;
  s.t = t;
  s.fit = fitter_.fit(f);
  place_zone(t, s.fit);
  s.zone = zone_;
  ratio_.compute(f, zone_, alpha_);
  s.candidates = ratio_.candidates();
  s.visible = ratio_.visible();
  surface_.push_back(s);
  if (t >= analysis_.start) count_window_sample(t, f);
  t_prev_ = t;
  busy_ += std::chrono::steady_clock::now() - t0;
  busy_cpu_ += thread_cpu_seconds() - cpu0;
}

void CoatingAnalysis::place_zone(double t, const SurfaceFit& fit) {
  // Running fit: exponential average of the line's inclination, offset and middle.
  if (fit.ok) {
    if (!have_fit_) {
      fit_slope_ = fit.slope, fit_offset_ = fit.offset, fit_h_mid_ = fit.h_mid;
      have_fit_ = true;
    } else {
      const double w = spray_.smoothing > 0 ? 1 - std::exp(-(t - fit_time_) / spray_.smoothing) : 1;
      fit_slope_ += w * (fit.slope - fit_slope_);
      fit_offset_ += w * (fit.offset - fit_offset_);
      fit_h_mid_ += w * (fit.h_mid - fit_h_mid_);
    }
    fit_time_ = t;
  }

  // Centre and direction from the scene's modes.
  zone_ = SprayZone{};
  zone_.radius = 0.5 * spray_.diameter;
  bool ok = true;
  if (spray_.center_mode == SprayCenter::kPoint)
    zone_.center = spray_.center;
  else if (have_fit_)
    zone_.center = surface_center(drum_, fit_slope_, fit_offset_, fit_h_mid_);
  else
    ok = false;
  switch (spray_.direction_mode) {
    case SprayDirection::kVector:
      zone_.direction = normalized(spray_.direction);
      break;
    case SprayDirection::kVertical:
      zone_.direction = norm(drum_.gravity) > 0 ? normalized(drum_.gravity) : -drum_.up;
      break;
    case SprayDirection::kSurfaceNormal:
      if (have_fit_)
        zone_.direction = surface_inward_normal(drum_, fit_slope_);
      else
        ok = false;
      break;
  }
  zone_.valid = ok;
}

void CoatingAnalysis::count_window_sample(double t, const FrameView& f) {
  const int n = f.n;
  events_.add_sample(t, alpha_.data());

  // CoV(t) and the never-sprayed fraction so far.
  CovSample c;
  c.t = t;
  events_.surface_time_moments(c.surface_time_mean, c.surface_time_std);
  if (c.surface_time_mean > 0) c.cov = c.surface_time_std / c.surface_time_mean;
  int never = 0;
  for (int i = 0; i < n; ++i) never += events_.events()[i] == 0;
  c.fraction_never_sprayed = n ? static_cast<double>(never) / n : NAN;
  cov_.push_back(c);

  // alpha traces, axial positions, where the zone sat.
  for (int i : trace_index_) trace_.push_back({t, ids_[i], alpha_[i]});
  for (int i = 0; i < n; ++i) {
    const double z = dot(Vec3::load(&f.pos[3 * i]), drum_.axis);
    if (window_samples_ == 0) z_start_[i] = z;
    z_end_[i] = z;
    z_sum_[i] += z;
  }
  if (zone_.valid) {
    center_sum_ += zone_.center;
    center_sq_ += Vec3{zone_.center.x * zone_.center.x, zone_.center.y * zone_.center.y,
                       zone_.center.z * zone_.center.z};
    direction_sum_ += zone_.direction;
  } else {
    ++no_zone_;
  }
  candidates_sum_ += ratio_.candidates();
  ++window_samples_;
}

namespace {
constexpr const char* kBlobTag = "coating-analysis-1";
}  // namespace

void CoatingAnalysis::save(BlobWriter& w) const {
  w.put_string(kBlobTag);
  w.put_vector(ids_), w.put_vector(trace_index_), w.put_vector(missing_trace_ids_);
  w.put_vector(alpha_);
  w.put(zone_), w.put(have_fit_), w.put(fit_slope_), w.put(fit_offset_), w.put(fit_h_mid_),
      w.put(fit_time_), w.put(t_prev_);
  w.put_vector(surface_), w.put_vector(cov_), w.put_vector(trace_);
  w.put_vector(z_start_), w.put_vector(z_end_), w.put_vector(z_sum_);
  w.put(window_samples_), w.put(no_zone_), w.put(center_sum_), w.put(center_sq_),
      w.put(direction_sum_), w.put(candidates_sum_);
  w.put(std::chrono::duration<double>(busy_).count()), w.put(busy_cpu_);
  events_.save(w);
}

void CoatingAnalysis::load(BlobReader& r) {
  if (r.get_string() != kBlobTag)
    throw InputError("checkpoint: the coating analysis was saved by another version");
  r.get_vector(ids_), r.get_vector(trace_index_), r.get_vector(missing_trace_ids_);
  r.get_vector(alpha_);
  zone_ = r.get<SprayZone>(), have_fit_ = r.get<bool>();
  fit_slope_ = r.get<double>(), fit_offset_ = r.get<double>(), fit_h_mid_ = r.get<double>();
  fit_time_ = r.get<double>(), t_prev_ = r.get<double>();
  r.get_vector(surface_), r.get_vector(cov_), r.get_vector(trace_);
  r.get_vector(z_start_), r.get_vector(z_end_), r.get_vector(z_sum_);
  window_samples_ = r.get<int>(), no_zone_ = r.get<int>();
  center_sum_ = r.get<Vec3>(), center_sq_ = r.get<Vec3>(), direction_sum_ = r.get<Vec3>();
  candidates_sum_ = r.get<double>();
  busy_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(r.get<double>()));
  busy_cpu_ = r.get<double>();
  events_.load(r);
  if (events_.n() != static_cast<int>(ids_.size()) || alpha_.size() != ids_.size() ||
      z_sum_.size() != ids_.size())
    throw InputError("checkpoint: the coating analysis does not match its tablets");
}

CoatingReport CoatingAnalysis::report() const {
  CoatingReport r;
  r.stats = coating_stats(events_);
  r.samples = samples();
  r.window_samples = window_samples_;
  r.samples_without_zone = no_zone_;
  r.wall_s = std::chrono::duration<double>(busy_).count();
  r.cpu_s = busy_cpu_;
  r.missing_trace_ids = missing_trace_ids_;
  for (int i : trace_index_) r.trace_ids.push_back(ids_[i]);
  if (window_samples_ > 1) r.sample_interval_mean_s = events_.window() / (window_samples_ - 1);
  if (window_samples_ > 0) r.candidates_mean = candidates_sum_ / window_samples_;

  // Repose angle and steady state, over every sample (the transient included).
  std::vector<double> t, a, a_pca, a_chord;
  for (const SurfaceSample& s : surface_) {
    t.push_back(s.t);
    a.push_back(s.fit.angle_deg);
    a_pca.push_back(s.fit.angle_pca_deg);
    a_chord.push_back(s.fit.angle_chord_deg);
  }
  const double tol = analysis_.repose_tolerance_deg;
  r.repose_window_s = repose_window();
  r.steady = detect_steady_state(t, a, tol, r.repose_window_s);
  r.steady_pca = detect_steady_state(t, a_pca, tol, r.repose_window_s);
  r.steady_chord = detect_steady_state(t, a_chord, tol, r.repose_window_s);

  // CoV(tau): power-law fit and the times to 10 % and 5 %.
  std::vector<double> tau, cov;
  for (const CovSample& c : cov_) tau.push_back(c.t - events_.t_first()), cov.push_back(c.cov);
  const double window = events_.window();
  const double from = analysis_.cov_fit_start > 0 ? analysis_.cov_fit_start : 0.2 * window;
  r.cov_fit = fit_power_law(tau, cov, from, window);
  r.time_to_cov_10pct_s = r.cov_fit.x_at(0.10);
  r.time_to_cov_5pct_s = r.cov_fit.x_at(0.05);
  for (std::size_t k = 0; k < tau.size(); ++k) {
    if (std::isnan(r.cov_10pct_reached_s) && cov[k] <= 0.10) r.cov_10pct_reached_s = tau[k];
    if (std::isnan(r.cov_5pct_reached_s) && cov[k] <= 0.05) r.cov_5pct_reached_s = tau[k];
  }

  // Where the zone sat on average.
  const int zoned = window_samples_ - no_zone_;
  if (zoned > 0) {
    r.spray_center_mean = center_sum_ / zoned;
    const Vec3 m = r.spray_center_mean;
    const Vec3 sq = center_sq_ / zoned;
    r.spray_center_rms_m =
        std::sqrt(std::max(0.0, sq.x - m.x * m.x + sq.y - m.y * m.y + sq.z - m.z * m.z));
    r.spray_direction_mean = normalized(direction_sum_);
  }

  // Axial coverage: the zone's axial extent, and sprayed fractions per axial bin (mean z).
  const Vec3 d = r.spray_direction_mean;
  const double dz = dot(d, drum_.axis);
  // (no sample had a zone: no direction, no extent; it reported the full diameter)
  r.zone_axial_extent_m =
      zoned > 0 ? spray_.diameter * std::sqrt(std::max(0.0, 1 - dz * dz)) : NAN;
  const double length = 2 * drum_.half_length;
  r.zone_fraction_of_length =
      zoned > 0 ? std::min(1.0, r.zone_axial_extent_m / length) : NAN;
  const int n = events_.n();
  if (window_samples_ > 0 && n > 0) {
    std::vector<int> cnt(kAxialBins, 0), sprayed(kAxialBins, 0);
    std::vector<double> ts(kAxialBins, 0.0);
    double disp2 = 0;
    for (int i = 0; i < n; ++i) {
      const double zm = z_mean(i);
      const int b = std::clamp(static_cast<int>((zm + drum_.half_length) / length * kAxialBins), 0,
                               kAxialBins - 1);
      ++cnt[b];
      sprayed[b] += events_.events()[i] > 0;
      ts[b] += events_.surface_time()[i];
      disp2 += (z_end_[i] - z_start_[i]) * (z_end_[i] - z_start_[i]);
    }
    r.axial_displacement_rms_m = std::sqrt(disp2 / n);
    for (int b = 0; b < kAxialBins; ++b) {
      AxialBin bin;
      bin.z_lo = -drum_.half_length + length * b / kAxialBins;
      bin.z_hi = -drum_.half_length + length * (b + 1) / kAxialBins;
      bin.tablets = cnt[b];
      if (cnt[b]) {
        bin.fraction_sprayed = static_cast<double>(sprayed[b]) / cnt[b];
        bin.surface_time_mean_s = ts[b] / cnt[b];
      }
      r.axial_bins.push_back(bin);
    }
  }
  return r;
}

}  // namespace drumsim
