#include "analysis/events.h"

#include <algorithm>
#include <cstdio>

namespace drumsim {

void EventCounter::reset(int n, double threshold, double debounce) {
  n_ = n;
  samples_ = 0;
  threshold_ = threshold;
  debounce_ = debounce;
  t_first_ = t_last_ = 0;
  above_.assign(n, 0);
  surface_time_.assign(n, 0.0);
  events_.assign(n, 0);
  db_events_.assign(n, 0);
  first_start_.assign(n, 0.0);
  last_start_.assign(n, 0.0);
  db_first_.assign(n, 0.0);
  db_last_.assign(n, 0.0);
  last_end_.assign(n, 0.0);
}

void EventCounter::add_sample(double t, const double* alpha) {
  // Credit the interval since the previous sample to the tablets that were above threshold.
  if (samples_ > 0) {
    const double w = t - t_last_;
    for (int i = 0; i < n_; ++i)
      if (above_[i]) surface_time_[i] += w;
  } else {
    t_first_ = t;
  }
  // Event starts and ends at this sample.
  for (int i = 0; i < n_; ++i) {
    const bool a = alpha[i] > threshold_;
    if (a && !above_[i]) {
      if (events_[i]++ == 0) first_start_[i] = t;
      last_start_[i] = t;
      if (db_events_[i] == 0 || t - last_end_[i] >= debounce_) {
        if (db_events_[i]++ == 0) db_first_[i] = t;
        db_last_[i] = t;
      }
    } else if (!a && above_[i]) {
      last_end_[i] = t;
    }
    above_[i] = a;
  }
  t_last_ = t;
  ++samples_;
}

double EventCounter::mean_circulation(int i, bool debounced) const {
  const int e = debounced ? db_events_[i] : events_[i];
  if (e < 2) return NAN;
  return debounced ? (db_last_[i] - db_first_[i]) / (e - 1)
                   : (last_start_[i] - first_start_[i]) / (e - 1);
}

void EventCounter::surface_time_moments(double& mean, double& std) const {
  if (n_ == 0) {
    mean = std = NAN;
    return;
  }
  double s = 0;
  for (double v : surface_time_) s += v;
  mean = s / n_;
  double s2 = 0;
  for (double v : surface_time_) s2 += (v - mean) * (v - mean);
  std = std::sqrt(s2 / n_);
}

void EventCounter::save(BlobWriter& w) const {
  w.put(n_), w.put(samples_), w.put(threshold_), w.put(debounce_), w.put(t_first_), w.put(t_last_);
  w.put_vector(above_), w.put_vector(surface_time_), w.put_vector(events_),
      w.put_vector(db_events_);
  w.put_vector(first_start_), w.put_vector(last_start_), w.put_vector(db_first_),
      w.put_vector(db_last_), w.put_vector(last_end_);
}

void EventCounter::load(BlobReader& r) {
  n_ = r.get<int>(), samples_ = r.get<int>();
  threshold_ = r.get<double>(), debounce_ = r.get<double>();
  t_first_ = r.get<double>(), t_last_ = r.get<double>();
  r.get_vector(above_), r.get_vector(surface_time_), r.get_vector(events_),
      r.get_vector(db_events_);
  r.get_vector(first_start_), r.get_vector(last_start_), r.get_vector(db_first_),
      r.get_vector(db_last_), r.get_vector(last_end_);
}

CoatingStats coating_stats(const EventCounter& c) {
  CoatingStats st;
  st.n = c.n();
  st.window_s = c.window();
  if (st.n == 0) return st;
  c.surface_time_moments(st.surface_time_mean_s, st.surface_time_std_s);
  if (st.surface_time_mean_s > 0) st.cov = st.surface_time_std_s / st.surface_time_mean_s;

  // Circulation (literal and debounced), event counts, never-sprayed tablets.
  double ic = 0, icd = 0, ev = 0, evd = 0, total_time = 0;
  int never = 0;
  for (int i = 0; i < st.n; ++i) {
    ev += c.events()[i];
    evd += c.events_debounced()[i];
    total_time += c.surface_time()[i];
    if (c.events()[i] == 0) ++never;
    if (c.events()[i] >= 2) ic += c.mean_circulation(i, false), ++st.tablets_with_2plus_events;
    if (c.events_debounced()[i] >= 2)
      icd += c.mean_circulation(i, true), ++st.tablets_with_2plus_events_debounced;
  }
  st.tablets_with_fewer_events = st.n - st.tablets_with_2plus_events;
  if (st.tablets_with_2plus_events) st.circulation_time_mean_s = ic / st.tablets_with_2plus_events;
  if (st.tablets_with_2plus_events_debounced)
    st.circulation_time_mean_debounced_s = icd / st.tablets_with_2plus_events_debounced;
  st.events_mean = ev / st.n;
  st.events_mean_debounced = evd / st.n;
  if (ev > 0) st.event_duration_mean_s = total_time / ev;
  st.fraction_never_sprayed = static_cast<double>(never) / st.n;
  return st;
}

double PowerLawFit::x_at_unlimited(double target) const {
  if (!ok || !(exponent < 0) || !(r2 >= kMinR2) || !(target > 0)) return NAN;
  return std::pow(target / prefactor, 1.0 / exponent);
}

double PowerLawFit::x_at(double target) const {
  const double x = x_at_unlimited(target);
  return x <= kMaxExtrapolation * to ? x : NAN;
}

std::string PowerLawFit::why_no_x_at(double target) const {
  char text[192];
  if (!ok) return "no fit (too few samples with a CoV in the fitted range)";
  if (!(exponent < 0)) {
    std::snprintf(text, sizeof text, "the fitted CoV does not fall (exponent %.3g)", exponent);
  } else if (!(r2 >= kMinR2)) {
    std::snprintf(text, sizeof text, "the fit describes the data poorly (r^2 = %.2f < %.2g)", r2,
                  kMinR2);
  } else if (const double x = x_at_unlimited(target); !(x <= kMaxExtrapolation * to)) {
    std::snprintf(text, sizeof text,
                  "the fit reaches it only at %.3g s, %.0f times the fitted range's end (limit "
                  "%.0f)",
                  x, x / to, kMaxExtrapolation);
  } else {
    return "";
  }
  return text;
}

PowerLawFit fit_power_law(std::span<const double> x, std::span<const double> y, double from,
                          double to, int points) {
  PowerLawFit fit;
  fit.from = from;
  fit.to = to;
  if (!(from > 0) || !(to > from) || points < 2) return fit;
  // Log-spaced picks: the first sample at or after each target x; each sample used once.
  std::vector<double> lx, ly;
  std::size_t last = x.size();
  for (int k = 0; k < points; ++k) {
    const double target = from * std::pow(to / from, static_cast<double>(k) / (points - 1));
    const auto it = std::lower_bound(x.begin(), x.end(), target * (1 - 1e-12));
    const std::size_t j = static_cast<std::size_t>(it - x.begin());
    if (j >= x.size() || j == last || x[j] > to * (1 + 1e-12)) continue;
    last = j;
    if (!(y[j] > 0) || !std::isfinite(y[j])) continue;
    lx.push_back(std::log(x[j]));
    ly.push_back(std::log(y[j]));
  }
  fit.points = static_cast<int>(lx.size());
  if (fit.points < 3) return fit;
  double mx = 0, my = 0;
  for (int k = 0; k < fit.points; ++k) mx += lx[k], my += ly[k];
  mx /= fit.points, my /= fit.points;
  double sxx = 0, sxy = 0, syy = 0;
  for (int k = 0; k < fit.points; ++k) {
    sxx += (lx[k] - mx) * (lx[k] - mx);
    sxy += (lx[k] - mx) * (ly[k] - my);
    syy += (ly[k] - my) * (ly[k] - my);
  }
  if (!(sxx > 0)) return fit;
  fit.exponent = sxy / sxx;
  fit.prefactor = std::exp(my - fit.exponent * mx);
  fit.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
  fit.ok = true;
  return fit;
}

}  // namespace drumsim
