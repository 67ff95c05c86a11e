// A read-only view of one instant of a run: what analysis and rendering consume. Built from a
// live State (+ Model radii) or from a frame read back from a trajectory file.
#pragma once
#include <vector>

#include "core/model.h"

namespace drumsim {

struct FrameView {
  double t = 0;                    // since rotation start [s]
  double drum_angle = 0;           // [rad]
  int n = 0;
  const int* id = nullptr;         // (n)
  const double* pos = nullptr;     // (n x 3) [m]
  const double* vel = nullptr;     // (n x 3) [m/s], may be null
  const double* omega = nullptr;   // (n x 3) [rad/s], may be null
  const double* radius = nullptr;  // (n) [m]
};

inline FrameView view_of(const Model& m, const State& s) {
  return {s.time, s.drum_angle, s.n, s.id.data(), s.pos.data(), s.vel.data(), s.omega.data(),
          m.radius.data()};
}

// An owned frame (read from a file).
struct Frame {
  double t = 0;
  std::vector<int> id;
  std::vector<double> pos, vel, omega, radius;
  FrameView view() const {
    return {t, 0.0, static_cast<int>(id.size()), id.data(), pos.data(),
            vel.empty() ? nullptr : vel.data(), omega.empty() ? nullptr : omega.data(),
            radius.data()};
  }
};

}  // namespace drumsim
