// The coating-statistics engine: a stream of frames (time, tablet centres, radii) plus the drum
// geometry in, the paper's statistics out. The same object runs online during `drumsim run`
// (fed by an observer) and offline in `drumsim analyze` (fed from a trajectory file); it keeps
// per-tablet accumulators and short per-sample series, never the frames.
//
// Per frame: (1) fit the free surface (free_surface.h); (2) place the spray zone — a "surface"
// centre / "surface-normal" direction follows an exponential running average of the fitted line
// (time constant spray.smoothing), so the zone tracks the bed as it rises after rotation starts
// without jittering with each frame's fit; explicit points/vectors stay fixed; (3) alpha of every
// tablet (surface_ratio.h); (4) for samples at t >= analysis.start, events and surface times
// (events.h), CoV(t), the alpha traces and each tablet's axial position.
// Frame times are rounded to 12 significant digits on entry — the precision of the trajectory
// file's time column — so an online analysis and an offline one of the saved run see the same
// times and agree bit for bit.
#pragma once
#include <chrono>
#include <string>
#include <vector>

#include "analysis/drum_geometry.h"
#include "analysis/events.h"
#include "analysis/free_surface.h"
#include "analysis/surface_ratio.h"
#include "core/frame.h"
#include "core/scene.h"

namespace drumsim {

// One analysed frame: the surface fit and where the zone was (repose.csv).
struct SurfaceSample {
  double t = 0;  // [s]
  SurfaceFit fit;
  SprayZone zone;
  int candidates = 0, visible = 0;
};

// CoV(t) over the window so far (cov.csv).
struct CovSample {
  double t = 0;                  // rotation time [s]
  double surface_time_mean = 0;  // T_s(t) [s]
  double surface_time_std = 0;   // sigma(t) [s]
  double cov = NAN;
  double fraction_never_sprayed = 1;
};

struct AlphaTraceSample {
  double t = 0;
  int id = 0;
  double alpha = 0;
};

struct AxialBin {
  double z_lo = 0, z_hi = 0;  // [m]
  int tablets = 0;            // tablets whose mean z lies in the bin
  double fraction_sprayed = NAN, surface_time_mean_s = NAN;
};

// Everything the summary needs, computed from the accumulators.
struct CoatingReport {
  CoatingStats stats;
  SteadyState steady;
  SteadyState steady_pca, steady_chord;  // the diagnostics' angles over the same rule
  PowerLawFit cov_fit;                   // CoV(tau) = A tau^b, tau = time since window start
  double time_to_cov_10pct_s = NAN, time_to_cov_5pct_s = NAN;  // predicted, tau [s]
  double cov_10pct_reached_s = NAN, cov_5pct_reached_s = NAN;  // measured, tau [s]
  Vec3 spray_center_mean, spray_direction_mean;  // over the window's samples with a zone
  double spray_center_rms_m = NAN;               // rms distance from the mean centre [m]
  int samples = 0, window_samples = 0, samples_without_zone = 0;
  double sample_interval_mean_s = NAN;
  double zone_axial_extent_m = NAN, zone_fraction_of_length = NAN;  // NaN: no zone
  std::vector<AxialBin> axial_bins;
  double axial_displacement_rms_m = NAN;  // rms of z_end - z_start over the window [m]
  double candidates_mean = NAN;
  double repose_window_s = 0;  // moving-average width of the steady-state test [s]
  double wall_s = 0;           // wall time spent in add_frame [s]
  double cpu_s = 0;            // thread CPU time spent in add_frame [s]
  std::vector<int> missing_trace_ids;
  std::vector<int> trace_ids;  // the tablets alpha_trace.csv follows (given, or chosen)
};

class CoatingAnalysis {
 public:
  explicit CoatingAnalysis(const Scene& scene);

  // Feeds one frame; frames must come in time order with the same tablets (same ids in the same
  // order) every time. Throws InputError otherwise.
  void add_frame(const FrameView& frame);

  // For the renderer, indexed like the State (the frames' order); empty before the first frame.
  const std::vector<double>& alpha() const { return alpha_; }  // current alpha (n)
  const std::vector<double>& surface_time() const {            // accumulated T_i [s] (n)
    return events_.surface_time();
  }
  const SprayZone& spray_zone() const { return zone_; }  // zone of the latest frame
  const std::vector<int>& ids() const { return ids_; }
  const std::vector<double>& radii() const { return radius_; }  // of the latest frame [m] (n)
  // The tablets' radii before any frame (a run resumed at its last step adds none).
  void set_radii(const double* radius, int n) { radius_.assign(radius, radius + n); }
  int samples() const { return static_cast<int>(surface_.size()); }
  double latest_time() const { return t_prev_; }

  // Checkpoints: the accumulators and series (the settings come from the scene). load throws
  // InputError on a blob from another version or tablet set.
  void save(BlobWriter& w) const;
  void load(BlobReader& r);

  // Results.
  CoatingReport report() const;
  const EventCounter& events() const { return events_; }
  const std::vector<SurfaceSample>& surface_series() const { return surface_; }
  const std::vector<CovSample>& cov_series() const { return cov_; }
  const std::vector<AlphaTraceSample>& alpha_trace() const { return trace_; }
  double z_start(int i) const { return z_start_[i]; }
  double z_end(int i) const { return z_end_[i]; }
  double z_mean(int i) const;
  double repose_window() const;  // analysis.repose_window, or two revolutions (>= 1 s)
  const SprayDef& spray() const { return spray_; }
  const AnalysisDef& settings() const { return analysis_; }
  const DrumGeometry& drum() const { return drum_; }

 private:
  void place_zone(double t, const SurfaceFit& fit);
  std::vector<int> auto_trace_tablets(const FrameView& f) const;
  void count_window_sample(double t, const FrameView& frame);

  SprayDef spray_;
  AnalysisDef analysis_;
  DrumGeometry drum_;
  FreeSurfaceFitter fitter_;
  SurfaceRatio ratio_;
  EventCounter events_;

  std::vector<int> ids_;
  std::vector<double> radius_;  // (n) [m]: from the frames (not checkpointed: every frame has it)
  std::vector<int> trace_index_;  // tablet indices of analysis.alpha_trace_ids
  std::vector<int> missing_trace_ids_;
  std::vector<double> alpha_;
  SprayZone zone_;
  bool have_fit_ = false;
  double fit_slope_ = 0, fit_offset_ = 0, fit_h_mid_ = 0, fit_time_ = 0;  // running fit
  double t_prev_ = NAN;

  std::vector<SurfaceSample> surface_;
  std::vector<CovSample> cov_;
  std::vector<AlphaTraceSample> trace_;
  std::vector<double> z_start_, z_end_, z_sum_;  // (n) [m]
  int window_samples_ = 0, no_zone_ = 0;
  Vec3 center_sum_, center_sq_, direction_sum_;
  double candidates_sum_ = 0;
  std::chrono::steady_clock::duration busy_{};
  double busy_cpu_ = 0;
};

// t rounded to 12 significant digits (the trajectory format's time precision).
double canonical_time(double t);
// CPU time of the calling thread [s].
double thread_cpu_seconds();

}  // namespace drumsim
