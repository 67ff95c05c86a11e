// Free surface of the bed and the dynamic angle of repose, fitted in the drum's cross-section.
//
// Method ("profile line fit", the reported angle). Tablets are binned in vertical columns one
// mean diameter d wide (along the cross-section's horizontal) and axial slices about 2 d long,
// leaving out 2 d next to each end wall. In each (column, slice) cell the surface is the highest
// tablet top (centre height + r); the column's height is the median over the slices that hold a
// tablet (at least half of them must), so a saltating tablet or one end of the bed does not
// tilt it. Columns whose surface point lies within 2 d of the drum wall are dropped (wall layering
// bends the profile into an S or bowl there). A least-squares line through the remaining column
// points gives the angle. Diagnostics, reported beside it: the principal axis of the bed's
// cross-section (all tablets in the slices) and the end-to-end chord (first to last column,
// walls included). Angles are positive when the surface rises towards the side the drum lifts.
#pragma once
#include <cmath>
#include <span>
#include <vector>

#include "analysis/drum_geometry.h"
#include "core/frame.h"

namespace drumsim {

struct SurfaceFit {
  bool ok = false;               // false when fewer than 3 columns survive
  double slope = 0;              // theta: inclination of the fitted line in the (h, v) plane [rad]
  double offset = 0;             // rho: signed distance of the line from the drum axis along its
                                 //      upward normal (-sin theta, cos theta) [m]
  double h_mid = 0;              // horizontal middle of the columns used [m]
  double angle_deg = NAN;        // repose angle, profile line fit [deg]
  double angle_pca_deg = NAN;    // diagnostic: principal axis of the bed [deg]
  double angle_chord_deg = NAN;  // diagnostic: end-to-end chord of the profile [deg]
  int columns = 0;               // columns in the line fit
};

class FreeSurfaceFitter {
 public:
  explicit FreeSurfaceFitter(const DrumGeometry& drum) : drum_(drum) {}
  SurfaceFit fit(const FrameView& frame);

 private:
  DrumGeometry drum_;
  std::vector<double> top_;  // highest tablet top per (column, slice) [m]
  std::vector<double> col_h_, col_v_, slice_tops_;
};

// The surface line's point and normals in world coordinates. With a drum the point is the
// mid-chord (foot of the perpendicular from the axis, at the axial middle); without one, the
// line's point at h_mid.
Vec3 surface_center(const DrumGeometry& drum, double slope, double offset, double h_mid);
Vec3 surface_inward_normal(const DrumGeometry& drum, double slope);

// Steady state of a repose-angle series: the final mean is the mean over the last quarter of
// the series; the angle, smoothed by a centred moving average `smoothing_s` wide (tested only
// where the whole window lies inside the series), must stay within +-tolerance of it from
// `after_s` on, `after_s` must leave at least that last quarter, and the tested samples must
// reach into it (a series shorter than about twice the window is not steady: it cannot tell).
// Non-finite samples are skipped.
struct SteadyState {
  bool steady = false;
  double after_s = NAN;        // first time from which the smoothed angle stays in the band
  double angle_deg = NAN;      // mean raw angle from after_s on (last quarter when not steady)
  double angle_std_deg = NAN;  // population std of the raw angle over the same samples
  double final_mean_deg = NAN;
};
SteadyState detect_steady_state(std::span<const double> t, std::span<const double> angle_deg,
                                double tolerance_deg, double smoothing_s);

}  // namespace drumsim
