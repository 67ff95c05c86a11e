// The Bullet backend in a turning drum (scenes/small_drum.toml: 135 tablets of 4 mm, 40 x 20 mm
// drum), started from the DEM-settled packing as every run is.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>

#include "backends/backend.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

namespace drumsim {
namespace {

const std::string kScene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml";

// Least-squares slope angle of the column tops (highest y + r per column 2r wide across the
// central 60 % of the chord) [deg]; positive = higher on the +x side (lifted by +z rotation).
double surface_angle_deg(const Model& m, const State& s) {
  const double width = 2 * m.r_max, rd = m.drum_radius;
  const int cols = static_cast<int>(1.2 * rd / width);
  std::vector<double> top(cols, -1e300);
  for (int i = 0; i < s.n; ++i) {
    const int c = static_cast<int>(std::floor((s.pos[3 * i] + 0.6 * rd) / width));
    if (c >= 0 && c < cols) top[c] = std::max(top[c], s.pos[3 * i + 1] + m.radius[i]);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (int c = 0; c < cols; ++c) {
    if (top[c] < -1e299) continue;
    const double x = -0.6 * rd + (c + 0.5) * width;
    sx += x, sy += top[c], sxx += x * x, sxy += x * top[c], ++k;
  }
  return std::atan((k * sxy - sx * sy) / (k * sxx - sx * sx)) * 180 / std::numbers::pi;
}

// Worst excursion of a tablet surface beyond the drum (cylinder and end walls) / radius.
double wall_excursion(const Model& m, const State& s) {
  double worst = -1;
  for (int i = 0; i < s.n; ++i) {
    const double r = m.radius[i], x = s.pos[3 * i], y = s.pos[3 * i + 1], z = s.pos[3 * i + 2];
    worst = std::max(worst, (std::hypot(x, y) + r - m.drum_radius) / r);
    worst = std::max(worst, (std::abs(z) + r - m.drum_half_length) / r);
  }
  return worst;
}

struct DrumRun {
  double max_excursion = -1;     // over every 2 ms sample
  bool all_finite = true;
  double max_overlap = 0;        // backend's own report
  std::vector<double> angles;    // surface angle per sample in the second half
  double centroid_x = 0;         // mean over the second half [m]
  double turns = 0;              // drum revolutions
};

// Prepares the scene with `sets`, runs it through Bullet for `duration`.
DrumRun run_drum(const std::vector<std::string>& sets, double duration) {
  const Scene scene = load_scene(kScene, sets);
  Prepared p = prepare(scene);
  BackendOptions opts;
  opts.bullet = scene.bullet;
  auto backend = make_backend("bullet", opts);
  backend->init(p.model, p.state);
  const int chunk = static_cast<int>(std::lround(0.002 / p.model.dt));
  const int chunks = static_cast<int>(std::lround(duration / (chunk * p.model.dt)));
  DrumRun r;
  int late = 0;
  for (int c = 0; c < chunks; ++c) {
    backend->step(p.model, p.state, chunk);
    r.max_excursion = std::max(r.max_excursion, wall_excursion(p.model, p.state));
    for (double v : p.state.pos) r.all_finite = r.all_finite && std::isfinite(v);
    if (2 * c >= chunks) {
      r.angles.push_back(surface_angle_deg(p.model, p.state));
      double cx = 0;
      for (int i = 0; i < p.state.n; ++i) cx += p.state.pos[3 * i] / p.state.n;
      r.centroid_x += cx;
      ++late;
    }
  }
  r.centroid_x /= late;
  r.max_overlap = backend->max_overlap_ratio();
  r.turns = p.state.drum_angle / (2 * std::numbers::pi);
  return r;
}

// Tablets never leave the drum: at every 2 ms sample each tablet surface stays within a bound of
// its radius of the walls (cylinder and end walls), over a full revolution at 50 rpm and two at
// 150 rpm, for both drum shapes. The backend's own guard also throws if a centre leaves.
// Bounds: 10 % for the compound of boxes; 25 % for the zero-thickness triangle mesh, whose
// excursion at 150 rpm and the default 5e-4 s depends on the packing (0.090 and 0.154 r on two
// settled packings, docs/bullet.md "Boxes or mesh") — still far from a tablet leaving.
void expect_contained(const DrumRun& r, const std::string& what, double excursion = 0.10) {
  EXPECT_TRUE(r.all_finite) << what;
  EXPECT_GE(r.turns, 0.99) << what;
  EXPECT_LT(r.max_excursion, excursion) << what;
  EXPECT_LT(r.max_overlap, 0.5) << what;
}

std::vector<std::string> drum_sets(double rpm, const std::string& shape) {
  return {"drum.rpm=" + std::to_string(rpm), "backend.bullet.drum_shape=\"" + shape + "\""};
}

class LeakTest : public ::testing::TestWithParam<std::tuple<double, std::string>> {};

TEST_P(LeakTest, TabletsStayInside) {
  const auto& [rpm, shape] = GetParam();
  expect_contained(run_drum(drum_sets(rpm, shape), rpm < 100 ? 1.2 : 0.8),
                   std::to_string(rpm) + " rpm, " + shape, shape == "mesh" ? 0.25 : 0.10);
}

// (50 rpm with boxes runs in BedFormsInclinedSurface, which checks containment as well.)
INSTANTIATE_TEST_SUITE_P(BulletDrum, LeakTest,
                         ::testing::Values(std::make_tuple(50.0, std::string("mesh")),
                                           std::make_tuple(150.0, std::string("boxes")),
                                           std::make_tuple(150.0, std::string("mesh"))),
                         [](const auto& info) {
                           return std::to_string(static_cast<int>(std::get<0>(info.param))) +
                                  "rpm_" + std::get<1>(info.param);
                         });

// The bed forms an inclined surface at 50 rpm: over the second half of one revolution the
// column-top line leans 15-45 deg up on the rising (+x) side, and the bed's centre of mass has
// moved to that side. (The settled bed starts flat, near 0 deg.)
TEST(BulletDrum, BedFormsInclinedSurface) {
  const DrumRun r = run_drum(drum_sets(50, "boxes"), 1.2);
  expect_contained(r, "50 rpm, boxes");
  double mean = 0;
  for (double a : r.angles) mean += a / r.angles.size();
  EXPECT_GT(mean, 15.0);
  EXPECT_LT(mean, 45.0);
  EXPECT_GT(r.centroid_x, 0.002);
}

// Bullet is deterministic for the same input in one build: two runs, bit-identical states.
TEST(BulletDrum, Deterministic) {
  const Scene scene = load_scene(kScene, {"simulation.settle=0.1"});
  const Prepared p = prepare(scene);
  auto run = [&](int threads) {
    BackendOptions opts;
    opts.threads = threads;
    opts.bullet = scene.bullet;
    auto b = make_backend("bullet", opts);
    State s = p.state;
    b->init(p.model, s);
    b->step(p.model, s, 1000);
    return s;
  };
  const State a = run(1), b = run(2);
  ASSERT_EQ(a.pos.size(), b.pos.size());
  EXPECT_EQ(std::memcmp(a.pos.data(), b.pos.data(), a.pos.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.vel.data(), b.vel.data(), a.vel.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.quat.data(), b.quat.data(), a.quat.size() * sizeof(double)), 0);
}

// Each step(n) advances exactly n model steps although Bullet's step (5e-4 s) is not a multiple
// of model.dt, and a lone tablet is dragged up the rising side by the wall: the drum's velocity
// reaches the solver (Bullet recomputes a kinematic velocity only per stepSimulation call).
TEST(BulletDrum, TimeMappingAndWallDrag) {
  Scene scene = load_scene(kScene, {"drum.rpm=50",
                                    "material.wall.friction=0.8"});
  TabletSet t;
  t.id = {7};
  t.radius = {0.002};
  t.pos = {0, -0.018 + 1e-7, 0};
  t.vel = t.omega = {0, 0, 0};
  const Model m = compile_model(scene, t.radius, 8.7e-5);
  State s = make_state(t);
  BackendOptions opts;
  opts.bullet = scene.bullet;
  auto b = make_backend("bullet", opts);
  b->init(m, s);
  double t_expect = 0;
  for (int c = 0; c < 50; ++c) {
    b->step(m, s, 23);
    for (int k = 0; k < 23; ++k) t_expect += m.dt;
  }
  EXPECT_EQ(s.step, 50 * 23);
  EXPECT_DOUBLE_EQ(s.time, t_expect);
  EXPECT_NEAR(s.drum_angle, m.omega * t_expect, 1e-12);
  EXPECT_EQ(s.id[0], 7);
  // Rolling on the wall without slip: the contact point moves with the wall, v_t + omega_z r =
  // Omega R_d, with v_t the centre's velocity along e_theta = z x n (n = outward radial unit
  // vector), so omega_z = (Omega R_d - v_t) / r (here 56.75 rad/s), to 0.2 % (measured 0.002 %);
  // 0 if the solver saw a wall at rest. The tablet rocks up the +x side (to about 1.5 mm at a
  // quarter period of sqrt(7 (R_d - r) / 5 g) 2 pi = 0.32 s).
  const double rho = std::hypot(s.pos[0], s.pos[1]);
  const double v_t = (-s.pos[1] * s.vel[0] + s.pos[0] * s.vel[1]) / rho;
  const double spin = (m.omega * m.drum_radius - v_t) / 0.002;
  EXPECT_NEAR(s.omega[2], spin, 0.002 * spin);
  EXPECT_GT(s.pos[0], 0.0005);
}

}  // namespace
}  // namespace drumsim
