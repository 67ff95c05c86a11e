#include "analysis/free_surface.h"

#include <algorithm>
#include <limits>
#include <numbers>

namespace drumsim {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kEmpty = -std::numeric_limits<double>::infinity();

// Median of v (reordered in place); the mean of the middle two for an even count.
double median(std::vector<double>& v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  const double hi = v[m];
  if (v.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

}  // namespace

SurfaceFit FreeSurfaceFitter::fit(const FrameView& f) {
  SurfaceFit out;
  if (f.n == 0) return out;
  const Vec3 hor = drum_.horizontal, up = drum_.up, ax = drum_.axis;

  // Column width d (mean diameter); axial band away from the end walls.
  double r_sum = 0, h_lo = 1e300, h_hi = -1e300, z_lo = 1e300, z_hi = -1e300;
  for (int i = 0; i < f.n; ++i) {
    const Vec3 p = Vec3::load(&f.pos[3 * i]);
    r_sum += f.radius[i];
    h_lo = std::min(h_lo, dot(p, hor)), h_hi = std::max(h_hi, dot(p, hor));
    z_lo = std::min(z_lo, dot(p, ax)), z_hi = std::max(z_hi, dot(p, ax));
  }
  const double d = 2 * r_sum / f.n;
  if (drum_.enabled) {
    h_lo = -drum_.radius, h_hi = drum_.radius;
    const double z_max = std::max(drum_.half_length - 2 * d, std::min(d, drum_.half_length));
    z_lo = -z_max, z_hi = z_max;
  }
  const int cols = std::max(1, static_cast<int>(std::ceil((h_hi - h_lo) / d)));
  const int slices = std::max(1, static_cast<int>((z_hi - z_lo) / (2 * d)));
  const double slice_w = (z_hi - z_lo) / slices;
  top_.assign(static_cast<std::size_t>(cols) * slices, kEmpty);

  // Highest tablet top per cell; principal-axis sums over the same tablets.
  double n_pca = 0, sh = 0, sv = 0, shh = 0, svv = 0, shv = 0;
  for (int i = 0; i < f.n; ++i) {
    const Vec3 p = Vec3::load(&f.pos[3 * i]);
    const double h = dot(p, hor), v = dot(p, up), z = dot(p, ax);
    if (z < z_lo || z > z_hi) continue;
    const int c = std::clamp(static_cast<int>((h - h_lo) / d), 0, cols - 1);
    const int s = std::clamp(static_cast<int>((z - z_lo) / slice_w), 0, slices - 1);
    double& t = top_[static_cast<std::size_t>(c) * slices + s];
    t = std::max(t, v + f.radius[i]);
    n_pca += 1, sh += h, sv += v, shh += h * h, svv += v * v, shv += h * v;
  }

  // Column heights: median over the slices that hold a tablet (at least half of them).
  col_h_.clear();
  col_v_.clear();
  double first_h = 0, first_v = 0, last_h = 0, last_v = 0;
  int profile = 0;
  for (int c = 0; c < cols; ++c) {
    slice_tops_.clear();
    for (int s = 0; s < slices; ++s) {
      const double t = top_[static_cast<std::size_t>(c) * slices + s];
      if (t > kEmpty) slice_tops_.push_back(t);
    }
    if (slice_tops_.empty() || 2 * static_cast<int>(slice_tops_.size()) < slices) continue;
    const double h = h_lo + (c + 0.5) * d, v = median(slice_tops_);
    if (profile++ == 0) first_h = h, first_v = v;
    last_h = h, last_v = v;
    // Away from the drum wall: the surface point at least 2 d inside it.
    if (drum_.enabled && h * h + v * v > (drum_.radius - 2 * d) * (drum_.radius - 2 * d)) continue;
    col_h_.push_back(h);
    col_v_.push_back(v);
  }
  const double sign = drum_.omega < 0 ? -1.0 : 1.0;
  if (profile >= 2)
    out.angle_chord_deg = sign * kDeg * std::atan2(last_v - first_v, last_h - first_h);
  if (n_pca >= 2) {
    const double mh = sh / n_pca, mv = sv / n_pca;
    const double chh = shh / n_pca - mh * mh, cvv = svv / n_pca - mv * mv,
                 chv = shv / n_pca - mh * mv;
    out.angle_pca_deg = sign * kDeg * 0.5 * std::atan2(2 * chv, chh - cvv);
  }

  // Least-squares line v = a + b h through the column points.
  out.columns = static_cast<int>(col_h_.size());
  if (out.columns < 3) return out;
  double mh = 0, mv = 0;
  for (int k = 0; k < out.columns; ++k) mh += col_h_[k], mv += col_v_[k];
  mh /= out.columns, mv /= out.columns;
  double shh2 = 0, shv2 = 0;
  for (int k = 0; k < out.columns; ++k) {
    shh2 += (col_h_[k] - mh) * (col_h_[k] - mh);
    shv2 += (col_h_[k] - mh) * (col_v_[k] - mv);
  }
  const double b = shv2 / shh2, a = mv - b * mh;
  out.ok = true;
  out.slope = std::atan(b);
  out.offset = a * std::cos(out.slope);
  out.h_mid = 0.5 * (col_h_.front() + col_h_.back());
  out.angle_deg = sign * kDeg * out.slope;
  return out;
}

Vec3 surface_center(const DrumGeometry& g, double slope, double offset, double h_mid) {
  const double s = std::sin(slope), c = std::cos(slope);
  if (g.enabled) return g.horizontal * (-offset * s) + g.up * (offset * c);
  return g.horizontal * h_mid + g.up * (offset / c + std::tan(slope) * h_mid);
}

Vec3 surface_inward_normal(const DrumGeometry& g, double slope) {
  return g.horizontal * std::sin(slope) - g.up * std::cos(slope);
}

SteadyState detect_steady_state(std::span<const double> t, std::span<const double> angle,
                                double tolerance, double smoothing) {
  SteadyState out;
  std::vector<double> ts, as;
  for (std::size_t k = 0; k < t.size() && k < angle.size(); ++k)
    if (std::isfinite(angle[k])) ts.push_back(t[k]), as.push_back(angle[k]);
  const std::size_t n = ts.size();
  if (n == 0) return out;

  // Final mean: the last quarter of the series (in time).
  const double t_end = ts.back(), t_q = t_end - 0.25 * (t_end - ts.front());
  double sum = 0;
  int cnt = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (ts[k] >= t_q) sum += as[k], ++cnt;
  out.final_mean_deg = sum / cnt;

  // Centred moving average via prefix sums, only where the whole window lies inside the series
  // (a window cut by the series' ends averages fewer samples and swung out of the band at the
  // last sample: a 100 rpm run whose 1 s means stay within 1.6 deg was "not steady", 2026-12-17
  // review); scan back for the last excursion from the band.
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + as[k];
  const double half = 0.5 * std::max(smoothing, 0.0);
  const double slack = 1e-9 * std::max(1.0, t_end - ts.front());  // sample times' rounding
  std::size_t lo = 0, hi = 0, first_ok = n, last_tested = n;
  for (std::size_t k = 0; k < n; ++k) {
    if (ts[k] - half < ts.front() - slack || ts[k] + half > t_end + slack) continue;
    while (ts[lo] < ts[k] - half) ++lo;
    while (hi < n && ts[hi] <= ts[k] + half) ++hi;
    const double smooth = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
    if (first_ok == n) first_ok = k;  // the first tested sample
    if (std::abs(smooth - out.final_mean_deg) > tolerance) first_ok = k + 1;
    last_tested = k;
  }
  // Steady only if the band holds from a sample at or before the last quarter through the last
  // tested one, and the test reaches into the last quarter: a run shorter than about twice the
  // window cannot tell (a 1.5 s run with a 2.4 s window was "steady from 0").
  out.steady = last_tested < n && ts[last_tested] >= t_q && first_ok <= last_tested &&
               ts[first_ok] <= t_q;
  const double from = out.steady ? ts[first_ok] : t_q;
  if (out.steady) out.after_s = from;

  // Mean and population std of the raw angle over the steady part.
  double s1 = 0, s2 = 0;
  int m = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (ts[k] >= from) s1 += as[k], ++m;
  out.angle_deg = s1 / m;
  for (std::size_t k = 0; k < n; ++k)
    if (ts[k] >= from) s2 += (as[k] - out.angle_deg) * (as[k] - out.angle_deg);
  out.angle_std_deg = std::sqrt(s2 / m);
  return out;
}

}  // namespace drumsim
