// Surface ratio alpha_i (Yamane et al. 1995, eq. 12): the fraction of tablet i's projected disk,
// seen along the spray direction, that lies inside the spray circle and is not hidden by a tablet
// nearer the nozzle. A0 = pi r_i^2 (the whole projected disk), A1 = the visible part in the zone.
//
// Design note. The spray zone is a circular beam: a disk of radius R_s perpendicular to the
// spray direction d, swept along d through the spray centre. Every tablet is projected onto the
// plane perpendicular to d (O(N)); only "candidates" whose disk reaches the spray circle can
// have alpha > 0 (about 110-120 of 911 in the default scene: spray_candidates_mean in
// summary.json). Candidates are taken in order of depth along d (nearest the nozzle first) and
// each one's visible area is computed exactly
// (visible_area.h) against the nearer candidates that overlap it. Only nearer tablets that are
// themselves visible in the zone are kept as occluders: the union of all nearer disks inside the
// zone equals the union of the visible ones (every hidden point of a nearer disk is covered by a
// still nearer one), so deep tablets are decided by the few visible ones above them. Visible
// tablets are binned in a uniform grid (cell = largest candidate diameter) in the projection
// plane, so each lookup touches 3 x 3 cells. Cost: O(N) projection + O(K log K) depth sort of
// the K candidates + O(K m^3) with m (~5) visible neighbours.
// "Nearer" compares centre depths. For spheres that do not interpenetrate this is exact ray
// visibility (two disjoint spheres are separated by a plane, so every ray meets them in the same
// order); DEM overlaps (a few % of a radius) blur it only inside the overlap lens.
#pragma once
#include <vector>

#include "analysis/visible_area.h"
#include "core/frame.h"
#include "core/vec3.h"

namespace drumsim {

struct SprayZone {
  bool valid = false;
  Vec3 center;        // a point on the beam axis (the spray circle's centre) [m]
  Vec3 direction;     // unit vector from the nozzle towards the bed
  double radius = 0;  // spray circle radius D_s / 2 [m]
};

class SurfaceRatio {
 public:
  // alpha (resized to n): surface ratio of every tablet under `zone`; all 0 when !zone.valid.
  void compute(const FrameView& frame, const SprayZone& zone, std::vector<double>& alpha);
  int candidates() const { return candidates_; }  // tablets whose disk reaches the circle
  int visible() const { return visible_; }        // tablets with alpha > 0

 private:
  struct Projected {
    double u, v;   // position in the projection plane, relative to the spray centre [m]
    double depth;  // along the spray direction (larger = farther from the nozzle) [m]
    double r;      // [m]
    int index;     // tablet index in the frame
  };
  std::vector<Projected> cand_;
  std::vector<std::vector<int>> cells_;  // visible candidates per grid cell (indices into cand_)
  std::vector<Disk> occluders_;
  VisibleAreaScratch scratch_;
  int candidates_ = 0, visible_ = 0;
};

// An orthonormal pair (e1, e2) spanning the plane perpendicular to the unit vector d.
void perpendicular_basis(const Vec3& d, Vec3& e1, Vec3& e2);

}  // namespace drumsim
