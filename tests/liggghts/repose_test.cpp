// Same physics, same bed: the default scene (911 tablets, 50 rpm) rotated through the DEM kernel
// and through LIGGGHTS from the identical settled packing gives the same angle of repose.
//
// Angles from the analysis library (analysis/free_surface.h), sampled every 0.05 s: the reported
// repose angle (profile line fit) and its principal-axis diagnostic. The bed starts at rest and
// sloshes for ~2 s before the rolling regime settles, so the test compares
//   - the first 0.3 s frame by frame, principal axis: within 1 degree (both engines still agree
//     closely), and
//   - the means over t in [1, 2.5] s of both angles: within 2 degrees (chaotic divergence; over
//     [1, 6] s the principal-axis means differed by 0.2 degrees, docs/liggghts.md).
#include <cmath>
#include <cstdio>

#include "analysis/drum_geometry.h"
#include "analysis/free_surface.h"
#include "backends/backend.h"
#include "liggghts_test_util.h"
#include "sim/runner.h"

namespace drumsim {
namespace {

class AngleObserver final : public RunObserver {
 public:
  explicit AngleObserver(const Scene& scene) : fitter_(drum_geometry(scene)) {}
  const char* name() const override { return "repose-angle"; }
  double interval() const override { return 0.05; }
  void on_sample(const Model& m, const State& s) override {
    const SurfaceFit fit = fitter_.fit(view_of(m, s));
    time.push_back(s.time);
    profile.push_back(fit.angle_deg);
    pca.push_back(fit.angle_pca_deg);
  }
  void on_finish(const Model&, const State&, const std::string&, nlohmann::json&) override {}
  std::vector<double> time, profile, pca;

  // Mean of the finite samples of `angle` with t in [t0, t1].
  double mean(const std::vector<double>& angle, double t0, double t1) const {
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < time.size(); ++k)
      if (time[k] >= t0 - 1e-9 && time[k] <= t1 + 1e-9 && std::isfinite(angle[k])) {
        sum += angle[k];
        ++n;
      }
    return n ? sum / n : NAN;
  }

 private:
  FreeSurfaceFitter fitter_;
};

constexpr double kDuration = 2.5;  // [s] of rotation

AngleObserver rotate(const std::string& backend_name, const BackendOptions& options) {
  const Prepared& p = test::default_prepared();
  State s = p.state;
  auto backend = make_backend(backend_name, options);
  backend->init(p.model, s);
  AngleObserver obs(test::default_scene());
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
  ASSERT_EQ(lig.time.size(), dem.time.size());
  for (std::size_t k = 0; k < dem.time.size() && dem.time[k] <= 0.3 + 1e-9; ++k)
    EXPECT_NEAR(lig.pca[k], dem.pca[k], 1.0) << "t = " << dem.time[k];
  for (const auto member : {&AngleObserver::profile, &AngleObserver::pca}) {
    const double a_lig = lig.mean(lig.*member, 1.0, kDuration);
    const double a_dem = dem.mean(dem.*member, 1.0, kDuration);
    std::printf("repose (%s, t in [1, %.1f] s): dem %.2f deg, liggghts %.2f deg\n",
                member == &AngleObserver::profile ? "profile line fit" : "principal axis",
                kDuration, a_dem, a_lig);
    EXPECT_GT(a_dem, 15.0);  // a rolling bed, not a resting or centrifuging one
    EXPECT_LT(a_dem, 40.0);
    EXPECT_NEAR(a_lig, a_dem, 2.0);
  }
}

}  // namespace
}  // namespace drumsim
