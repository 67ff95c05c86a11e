// Exact planar area of "a tablet's disk, inside the spray circle, outside every occluding disk".
//
// Design note. The region R = D_t ∩ C \ (D_1 ∪ ... ∪ D_m) is bounded by circular arcs, so its
// area follows exactly from Green's theorem, A = 1/2 ∮ (x dy - y dx), summed over the arcs of
// each circle that lie on the boundary of R (counter-clockwise for the two "inside" circles D_t
// and C, clockwise for the "outside" occluders). A circle's boundary arcs are found by cutting it
// at its crossings with every other circle and testing each piece's midpoint against the other
// constraints by an angular sweep: each other circle covers none, all, or one arc of it (found
// with square roots only, ordered by a pseudo-angle; atan2 only for the arcs that count).
// Containments are resolved first (an occluder covering the disk or the zone gives 0, a circle
// containing another drops out, coincident occluders are merged), so no two circles coincide.
// Cost: O(m log m) per circle, O(m^2 log m) per tablet for m occluders (m is small: only
// occluders that are themselves visible are passed, see surface_ratio.h).
// Accuracy: exact up to floating-point rounding (|error| < 1e-12 of the disk area in the tests);
// arcs narrower than 2e-9 rad are dropped, which bounds slivers of relative area < 1e-17.
#pragma once
#include <span>
#include <vector>

namespace drumsim {

struct Disk {
  double x = 0, y = 0;  // centre in the projection plane [m]
  double r = 0;         // radius [m]
};

// One end of an arc of circle k covered by another circle.
struct ArcEvent {
  double key;   // pseudo-angle of the end, in [0, 4)
  double x, y;  // unit direction of the end from circle k's centre
  int type;     // +1/-1: an inside-constraint's arc starts/ends; +2/-2: an occluder's
};

// Scratch buffers, so that repeated calls do not allocate.
struct VisibleAreaScratch {
  std::vector<Disk> circles;
  std::vector<int> sense;        // +1 inside constraint, -1 outside constraint (circles)
  std::vector<ArcEvent> events;  // arc ends on one circle
};

// Area of tablet ∩ zone minus the union of `occluders` [m^2].
double visible_area(const Disk& tablet, const Disk& zone, std::span<const Disk> occluders,
                    VisibleAreaScratch& scratch);
double visible_area(const Disk& tablet, const Disk& zone, std::span<const Disk> occluders);

// Area of the lens where two disks overlap (analytic; used by tests and as a cross-check) [m^2].
double lens_area(double r1, double r2, double distance);

}  // namespace drumsim
