// Same physics, same bed: the default scene (911 tablets, 50 rpm) rotated through the DEM kernel
// and through LIGGGHTS from the identical settled packing gives the same angle of repose.
//
// Angle: the tilt of the principal (major) axis of the bed's cross-section (x-y positions of all
// tablets), sampled every 0.05 s — simple and free of thresholds (the analysis library's
// surface-profile angle differs from it by a few degrees on this S-shaped bed, see
// contact-model.md). The bed starts at rest and sloshes for ~2 s before the rolling regime
// settles, so the test compares
//   - the first 0.3 s frame by frame: within 1 degree (both engines still agree closely), and
//   - the mean over t in [1, 2.5] s: within 2 degrees (chaotic divergence; over 5 s the means
//     of the two engines differed by 0.2 degrees when this test was written, docs/liggghts.md).
#include <cmath>
#include <numeric>

#include "backends/backend.h"
#include "liggghts_test_util.h"
#include "sim/runner.h"

namespace drumsim {
namespace {

// Principal-axis tilt of the bed cross-section [deg], positive when it rises towards +x.
double principal_axis_deg(const State& s) {
  double mx = 0, my = 0;
  for (int i = 0; i < s.n; ++i) {
    mx += s.pos[3 * i];
    my += s.pos[3 * i + 1];
  }
  mx /= s.n;
  my /= s.n;
  double cxx = 0, cyy = 0, cxy = 0;
  for (int i = 0; i < s.n; ++i) {
    const double dx = s.pos[3 * i] - mx, dy = s.pos[3 * i + 1] - my;
    cxx += dx * dx;
    cyy += dy * dy;
    cxy += dx * dy;
  }
  return 0.5 * std::atan2(2 * cxy, cxx - cyy) * 180 / M_PI;
}

class AngleObserver final : public RunObserver {
 public:
  const char* name() const override { return "repose-angle"; }
  double interval() const override { return 0.05; }
  void on_sample(const Model&, const State& s) override {
    time.push_back(s.time);
    angle.push_back(principal_axis_deg(s));
  }
  void on_finish(const Model&, const State&, const std::string&, nlohmann::json&) override {}
  std::vector<double> time, angle;

  double mean(double t0, double t1) const {
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < time.size(); ++k)
      if (time[k] >= t0 - 1e-9 && time[k] <= t1 + 1e-9) {
        sum += angle[k];
        ++n;
      }
    return n ? sum / n : NAN;
  }
};

constexpr double kDuration = 2.5;  // [s] of rotation

AngleObserver rotate(const std::string& backend_name, const BackendOptions& options) {
  const Prepared& p = test::default_prepared();
  State s = p.state;
  auto backend = make_backend(backend_name, options);
  backend->init(p.model, s);
  AngleObserver obs;
  RunOptions ro;
  ro.progress = false;
  run_rotation(p.model, s, *backend, kDuration, {&obs}, ro);
  return obs;
}

TEST(LiggghtsRepose, AngleMatchesTheDemKernelOnTheDefaultScene) {
  DRUMSIM_REQUIRE_LIGGGHTS();
  const Prepared& p = test::default_prepared();
  test::TempDir dir("repose");
  BackendOptions lo;
  lo.liggghts.work_dir = dir.str();
  lo.liggghts.title = "repose-test";
  lo.liggghts.total_steps = std::llround(kDuration / p.model.dt);
  lo.liggghts.frame_every = std::llround(0.05 / p.model.dt);
  const AngleObserver lig = rotate("liggghts", lo);
  const AngleObserver dem = rotate("dem", BackendOptions{});
  ASSERT_EQ(lig.angle.size(), dem.angle.size());
  for (std::size_t k = 0; k < dem.time.size() && dem.time[k] <= 0.3 + 1e-9; ++k)
    EXPECT_NEAR(lig.angle[k], dem.angle[k], 1.0) << "t = " << dem.time[k];
  const double a_lig = lig.mean(1.0, kDuration), a_dem = dem.mean(1.0, kDuration);
  std::printf("repose (principal axis, t in [1, %.1f] s): dem %.2f deg, liggghts %.2f deg\n",
              kDuration, a_dem, a_lig);
  EXPECT_GT(a_dem, 15.0);  // a rolling bed, not a resting or centrifuging one
  EXPECT_LT(a_dem, 40.0);
  EXPECT_NEAR(a_lig, a_dem, 2.0);
}

}  // namespace
}  // namespace drumsim
