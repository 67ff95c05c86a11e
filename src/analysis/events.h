// Coating events and the paper's statistics (Yamane et al. 1995, eqs. 13-15) from sampled alpha.
//
// Sampling convention: sample k at time t_k stands for the interval [t_k, t_{k+1}); the last
// sample stands for nothing, so the weights add up to t_last - t_first, the analysis window.
// An event is a maximal run of samples with alpha > threshold (the literal definition). It starts
// at its first sample and lasts until the first sample at or below the threshold (or the window
// end). T_i = the total event time of tablet i; T_s = mean T_i over all N tablets (eq. 13);
// sigma = population standard deviation of T_i (eq. 14); CoV = sigma / T_s.
// Circulation: tau = intervals between successive event starts of one tablet; I_i = mean tau =
// (last start - first start) / (events - 1); T_c = mean I_i over tablets with >= 2 events
// (eq. 15).
// Debounce (beside the literal numbers): an event starting less than `debounce` seconds after the
// previous one ended is merged into it. It changes event counts and circulation only; the
// surface time is the time above threshold either way. debounce = 0 reproduces the literal counts.
#pragma once
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "core/blob.h"

namespace drumsim {

class EventCounter {
 public:
  void reset(int n, double threshold, double debounce);
  // One sample of alpha (n) at time t; times must increase.
  void add_sample(double t, const double* alpha);

  int n() const { return n_; }
  int samples() const { return samples_; }
  double window() const { return samples_ ? t_last_ - t_first_ : 0; }  // [s]
  double t_first() const { return t_first_; }
  const std::vector<double>& surface_time() const { return surface_time_; }       // T_i [s] (n)
  const std::vector<int>& events() const { return events_; }                      // (n)
  const std::vector<int>& events_debounced() const { return db_events_; }         // (n)
  double first_event(int i) const { return events_[i] ? first_start_[i] : NAN; }  // [s]
  // I_i: mean interval between event starts [s]; NaN with fewer than 2 events.
  double mean_circulation(int i, bool debounced) const;
  // T_s and population sigma of the current T_i.
  void surface_time_moments(double& mean, double& std) const;

  // Checkpoints: every accumulator, so a resumed run counts on exactly.
  void save(BlobWriter& w) const;
  void load(BlobReader& r);

 private:
  int n_ = 0, samples_ = 0;
  double threshold_ = 0.5, debounce_ = 0, t_first_ = 0, t_last_ = 0;
  std::vector<char> above_;                       // alpha > threshold at the last sample (n)
  std::vector<double> surface_time_;              // (n) [s]
  std::vector<int> events_, db_events_;           // (n)
  std::vector<double> first_start_, last_start_;  // literal event starts (n) [s]
  std::vector<double> db_first_, db_last_;        // debounced event starts (n) [s]
  std::vector<double> last_end_;                  // end of the latest event (n) [s]
};

struct CoatingStats {
  int n = 0;
  double window_s = 0;
  double surface_time_mean_s = NAN, surface_time_std_s = NAN, cov = NAN;
  double circulation_time_mean_s = NAN;
  int tablets_with_2plus_events = 0, tablets_with_fewer_events = 0;
  double circulation_time_mean_debounced_s = NAN;
  int tablets_with_2plus_events_debounced = 0;
  double events_mean = NAN, events_mean_debounced = NAN;
  double event_duration_mean_s = NAN;  // sum T_i / sum of events
  double fraction_never_sprayed = NAN;
};
CoatingStats coating_stats(const EventCounter& counter);

// Least-squares fit of ln y = ln A + b ln x over x in [from, to], on `points` log-spaced picks
// (the first sample at or after each target), so late samples do not outweigh early ones.
struct PowerLawFit {
  bool ok = false;
  double prefactor = NAN, exponent = NAN, r2 = NAN;
  int points = 0;
  double from = NAN, to = NAN;
  // x at which the fitted y reaches `target`: NaN unless the fit falls (b < 0), describes the
  // data (r^2 >= kMinR2; a noisy, nearly flat CoV(t) with r^2 = 0.12 extrapolated to 1e44 s)
  // and x is within kMaxExtrapolation times the fitted range's end (a 3 s run gave 16 years).
  static constexpr double kMinR2 = 0.9, kMaxExtrapolation = 1000;
  double x_at(double target) const;
  // The same without the extrapolation limit: what the fit says, however far out.
  double x_at_unlimited(double target) const;
  // Why x_at(target) is NaN, for a user ("" when it is not).
  std::string why_no_x_at(double target) const;
};
PowerLawFit fit_power_law(std::span<const double> x, std::span<const double> y, double from,
                          double to, int points = 50);

}  // namespace drumsim
