// Running the deck: LIGGGHTS starts on it, its frames are replayed into the State, and the same
// scene through the DEM kernel stays close over the first milliseconds (same physics; chaos
// amplifies the small differences later). Export-only, 2 processes, a missing binary, and the
// `drumsim run` command line.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "backends/backend.h"
#include "backends/liggghts/deck.h"
#include "backends/liggghts/process.h"
#include "core/error.h"
#include "liggghts_test_util.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

BackendOptions liggghts_options(const std::string& dir, std::int64_t steps, std::int64_t every,
                                int procs = 1) {
  BackendOptions o;
  o.liggghts.work_dir = dir;
  o.liggghts.title = "test";
  o.liggghts.total_steps = steps;
  o.liggghts.frame_every = every;
  o.liggghts.procs = procs;
  return o;
}

// Median and largest distance between the tablet centres of two states.
std::pair<double, double> position_gap(const State& a, const State& b) {
  std::vector<double> d(a.n);
  for (int i = 0; i < a.n; ++i)
    d[i] = std::hypot(a.pos[3 * i] - b.pos[3 * i], a.pos[3 * i + 1] - b.pos[3 * i + 1],
                      a.pos[3 * i + 2] - b.pos[3 * i + 2]);
  std::sort(d.begin(), d.end());
  return {d[d.size() / 2], d.back()};
}

TEST(LiggghtsRun, MissingBinaryIsAnInputErrorSayingHowToInstall) {
  const test::Tiny p = test::tiny_bed();
  TempDir dir("missing");
  setenv("DRUMSIM_LIGGGHTS", "/nonexistent/liggghts", 1);
  auto backend = make_backend("liggghts", liggghts_options(dir.str(), 10, 5));
  try {
    backend->init(p.model, p.state);
    ADD_FAILURE() << "init() ran without a LIGGGHTS binary";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("apt-get install liggghts"), std::string::npos)
        << e.what();
  }
  unsetenv("DRUMSIM_LIGGGHTS");
}

TEST(LiggghtsRun, ExportOnlyWritesTheDeckAndRunsNothing) {
  const test::Tiny p = test::tiny_bed();
  TempDir dir("export");
  BackendOptions o = liggghts_options(dir.str(), 100, 10);
  o.liggghts.export_only = true;
  auto backend = make_backend("liggghts", o);
  backend->init(p.model, p.state);
  for (const char* f : {liggghts::kDeckFile, liggghts::kDataFile, liggghts::kRunScript,
                        "meshes/end_lo.stl", "meshes/end_hi.stl", "post"})
    EXPECT_TRUE(fs::exists(dir.path / f)) << f;
  EXPECT_FALSE(fs::exists(dir.path / liggghts::kLogFile));
  State s = p.state;
  EXPECT_THROW(backend->step(p.model, s, 10), RunError);
}

TEST(LiggghtsRun, ReplaysItsFramesAndTracksTheDemKernel) {
  DRUMSIM_REQUIRE_LIGGGHTS();
  const Prepared& p = test::default_prepared();
  TempDir dir("replay");
  constexpr int kEvery = 30, kFrames = 4;  // 4 frames of 2.6 ms
  auto lig = make_backend("liggghts", liggghts_options(dir.str(), kEvery * kFrames, kEvery));
  auto dem = make_backend("dem", BackendOptions{});
  State ls = p.state, ds = p.state;
  lig->init(p.model, ls);
  dem->init(p.model, ds);
  for (int k = 1; k <= kFrames; ++k) {
    lig->step(p.model, ls, kEvery);
    dem->step(p.model, ds, kEvery);
    EXPECT_EQ(ls.step, k * kEvery);
    EXPECT_NEAR(ls.time, ds.time, 1e-12);
    EXPECT_NEAR(ls.drum_angle, ds.drum_angle, 1e-12);
    // Same physics: within 10 ms the engines agree to a few micrometres (tablet radius 2 mm).
    const auto [median, worst] = position_gap(ls, ds);
    EXPECT_LT(median, 5e-6) << "frame " << k;
    EXPECT_LT(worst, 5e-5) << "frame " << k;
  }
  // The control: in these 10 ms the bed itself moved far more than the gap allowed above.
  EXPECT_GT(position_gap(ds, p.state).first, 10 * 5e-6);
  // Orientations: LIGGGHTS dumps no orientation for spheres; the backend turns each tablet by
  // the mean of consecutive frames' angular velocities (trapezoid over 2.6 ms, the length of a
  // contact, so collisions within a frame are smoothed). Unit to 1e-12, and the angle between
  // each tablet's orientation and the DEM's (2 acos |q_l . q_d|) within 10 % of the angle the
  // DEM's turned by, median against median and worst against worst (measured 6 % and 5 %: 3.2
  // and 31 mrad against 52 and 580); a replay that did not turn the tablets would be 100 % off.
  std::vector<double> apart, turned;
  for (int i = 0; i < ls.n; ++i) {
    const double* q = &ls.quat[4 * i];
    const double* d = &ds.quat[4 * i];
    const double* q0 = &p.state.quat[4 * i];
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12);
    auto angle = [](const double* a, const double* b) {
      const double c = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
      return 2 * std::acos(std::min(1.0, c));
    };
    apart.push_back(angle(q, d));
    turned.push_back(angle(d, q0));
  }
  std::sort(apart.begin(), apart.end());
  std::sort(turned.begin(), turned.end());
  EXPECT_LT(apart[apart.size() / 2], 0.1 * turned[turned.size() / 2]);
  EXPECT_LT(apart.back(), 0.1 * turned.back());
  EXPECT_GT(turned[turned.size() / 2], 0.01);  // rad: the tablets did turn
  EXPECT_GT(lig->max_overlap_ratio(), 0.0);
  EXPECT_LT(lig->max_overlap_ratio(), 0.5);
  // Replayed frames are gone except the last; the log is kept.
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir.path / liggghts::kDumpDir)) {
    ++frames;
    EXPECT_EQ(e.path().filename(), fs::path(liggghts::dump_path(kEvery * kFrames)).filename());
  }
  EXPECT_EQ(frames, 1);
  EXPECT_TRUE(fs::exists(dir.path / liggghts::kLogFile));
  State extra = ls;
  EXPECT_THROW(lig->step(p.model, extra, kEvery), RunError);  // past the end of the run
}

// One tablet thrown at the resting drum's wall without gravity: LIGGGHTS' rebound speed ratio is
// the scene's restitution (drumsim calibrates the dashpot; the deck passes LIGGGHTS the e that
// gives the same dashpot). Tolerance 1 %: ~30 steps per contact.
TEST(LiggghtsRun, WallImpactReboundsWithTheScenesRestitution) {
  DRUMSIM_REQUIRE_LIGGGHTS();
  for (const char* e : {"0.9", "0.5"}) {
    const Scene scene = test::default_scene(
        {"drum.rpm=0", "world.gravity=[0.0, 0.0, 0.0]", "material.wall.friction=0.0",
         std::string("material.wall.restitution=") + e});
    const std::vector<double> radius = {0.002};
    const Model model = compile_model(scene, radius, 8.7e-5);
    TabletSet t;
    t.id = {0};
    t.radius = radius;
    t.pos = {0, -0.0279, 0};  // 0.1 mm from the wall
    t.vel = {0, -0.3, 0};
    t.omega = {0, 0, 0};
    State s = make_state(t);
    TempDir dir(std::string("impact-") + e);
    auto lig = make_backend("liggghts", liggghts_options(dir.str(), 200, 200));
    lig->init(model, s);
    lig->step(model, s, 200);
    EXPECT_NEAR(s.vel[1] / 0.3, std::atof(e), 0.01 * std::atof(e)) << "e = " << e;
    EXPECT_NEAR(s.vel[0], 0.0, 1e-12);
  }
}

// A drum without end walls: a tablet that passes an end has fallen out, and the replay stops
// the run saying so (it went on, exit 0, the tablet beyond the drum), as the DEM's and Bullet's
// guards do (Walls.ATabletLeavingAnOpenDrumStopsTheRun).
TEST(LiggghtsRun, ATabletLeavingAnOpenDrumStopsTheRun) {
  DRUMSIM_REQUIRE_LIGGGHTS();
  const Scene scene = test::default_scene(
      {"drum.rpm=0", "world.gravity=[0.0, 0.0, 0.0]", "drum.end_walls=\"none\""});
  const std::vector<double> radius = {0.002};
  const Model model = compile_model(scene, radius, 8.7e-5);
  TabletSet t;
  t.id = {0};
  t.radius = radius;
  t.pos = {0, -0.01, 0.026};
  t.vel = {0, 0, 0.5};  // past z = 0.03 m after 8 ms, ~92 steps
  t.omega = {0, 0, 0};
  State s = make_state(t);
  TempDir dir("open-end");
  auto lig = make_backend("liggghts", liggghts_options(dir.str(), 400, 200));
  lig->init(model, s);
  std::string error;
  try {
    lig->step(model, s, 200);
    lig->step(model, s, 200);
  } catch (const RunError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("liggghts: tablet 0 fell out of the drum's open end"), std::string::npos)
      << error;
}

TEST(LiggghtsRun, TwoProcessesGiveTheSameFramesAsOne) {
  DRUMSIM_REQUIRE_LIGGGHTS();
  if (liggghts::find_mpirun().empty()) GTEST_SKIP() << "no mpirun (apt-get install openmpi-bin)";
  const Prepared& p = test::default_prepared();
  TempDir d1("np1"), d2("np2");
  auto one = make_backend("liggghts", liggghts_options(d1.str(), 40, 40, 1));
  auto two = make_backend("liggghts", liggghts_options(d2.str(), 40, 40, 2));
  State s1 = p.state, s2 = p.state;
  one->init(p.model, s1);
  two->init(p.model, s2);
  one->step(p.model, s1, 40);
  two->step(p.model, s2, 40);
  // Domain decomposition only reorders sums: round-off, far below a micrometre.
  EXPECT_LT(position_gap(s1, s2).second, 1e-9);
  std::ifstream log(d2.path / liggghts::kLogFile);
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_NE(text.str().find("on 2 procs"), std::string::npos);
}

// The child gets this process's environment plus the launch's variables, which replace ours; a
// single LIGGGHTS process is told not to start Open MPI's daemon (see launch_environment).
TEST(LiggghtsProcess, ChildGetsOurEnvironmentWithTheLaunchVariables) {
  TempDir dir("env");
  setenv("DRUMSIM_TEST_KEPT", "kept", 1);
  setenv("DRUMSIM_TEST_SET", "ours", 1);
  liggghts::Process p;
  p.start({"/bin/sh", "-c", "echo \"$DRUMSIM_TEST_KEPT $DRUMSIM_TEST_SET\""}, dir.str(),
          "screen.txt", {"DRUMSIM_TEST_SET=launch"});
  EXPECT_EQ(p.wait(), 0);
  std::ifstream in(dir.path / "screen.txt");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "kept launch");
  unsetenv("DRUMSIM_TEST_KEPT");
  unsetenv("DRUMSIM_TEST_SET");

  const auto one = liggghts::launch_environment(1);
  EXPECT_NE(std::find(one.begin(), one.end(), "OMPI_MCA_ess_singleton_isolated=1"), one.end());
  EXPECT_TRUE(liggghts::launch_environment(2).empty());  // mpirun starts its own daemon
}

// `drumsim run --backend liggghts`, with and without --export-only, on a sparse bed (5 % fill,
// ~150 tablets) so that settling is quick.
int drumsim(const std::string& args) {
  const std::string cmd = std::string("'") + DRUMSIM_BINARY + "' run '" + DRUMSIM_SOURCE_DIR +
                          "/scenes/yamane1995.toml' -q --set tablets.fill=0.05 " + args +
                          " > /dev/null 2>&1";
  return std::system(cmd.c_str());
}

nlohmann::json summary_of(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

TEST(LiggghtsCli, ExportOnlyWritesTheDeckIntoTheRunDirectory) {
  TempDir dir("cli-export");
  ASSERT_EQ(drumsim("--backend liggghts --export-only --out '" + dir.str() +
                    "' --set simulation.duration=0.05"),
            0);
  const auto s = summary_of(dir.path);
  EXPECT_TRUE(s["exported_only"].get<bool>());
  EXPECT_EQ(s["steps"].get<std::int64_t>(), std::llround(0.05 / s["dt_s"].get<double>()));
  // Frames where the runner stops: a divisor of every observer interval (trajectory: 0.05 s).
  const std::int64_t every = s["frame_every_steps"].get<std::int64_t>();
  ASSERT_GT(every, 0);
  EXPECT_EQ(std::llround(0.05 / s["dt_s"].get<double>()) % every, 0);
  EXPECT_TRUE(fs::exists(dir.path / "liggghts" / liggghts::kDeckFile));
  EXPECT_TRUE(fs::exists(dir.path / "initial.csv"));
  EXPECT_FALSE(fs::exists(dir.path / "trajectory.csv"));
  EXPECT_NE(drumsim("--export-only --out '" + dir.str() + "/dem'"), 0);  // dem has no deck
  EXPECT_EQ(s["liggghts_dir"], "liggghts");  // relative to the run, as liggghts_dumps
}

// A new deck replaces the earlier one whole (a primitive-wall export after a mesh one left the
// drum's mesh, meshes/drum.stl), and a run of another backend into the directory removes it (a DEM
// run left it).
TEST(LiggghtsCli, ANewRunReplacesAnEarlierDeck) {
  TempDir dir("cli-redeck");
  const std::string out = " --out '" + dir.str() + "' --set simulation.duration=0.05";
  ASSERT_EQ(drumsim("--backend liggghts --export-only --liggghts-walls mesh" + out), 0);
  ASSERT_TRUE(fs::exists(dir.path / "liggghts" / "meshes" / "drum.stl"));
  ASSERT_EQ(drumsim("--backend liggghts --export-only --liggghts-walls primitive" + out), 0);
  EXPECT_FALSE(fs::exists(dir.path / "liggghts" / "meshes" / "drum.stl"));
  EXPECT_TRUE(fs::exists(dir.path / "liggghts" / liggghts::kDeckFile));
  // A refused run (LIGGGHTS cannot checkpoint) leaves the earlier deck as it was.
  EXPECT_NE(drumsim("--backend liggghts --set output.checkpoint_interval=0.01" + out), 0);
  EXPECT_TRUE(fs::exists(dir.path / "liggghts" / liggghts::kDeckFile));
  EXPECT_TRUE(fs::exists(dir.path / "liggghts" / "meshes" / "end_lo.stl"));
  ASSERT_EQ(drumsim("--backend dem" + out), 0);
  EXPECT_FALSE(fs::exists(dir.path / "liggghts"));
}

TEST(LiggghtsCli, RunWritesTheUsualOutputsFromLiggghtsFrames) {
  DRUMSIM_REQUIRE_LIGGGHTS();
  TempDir dir("cli-run");
  ASSERT_EQ(drumsim("--backend liggghts --out '" + dir.str() +
                    "' --set simulation.duration=0.02 --set output.trajectory_interval=0.01"),
            0);
  const auto s = summary_of(dir.path);
  EXPECT_EQ(s["backend"], "liggghts");
  EXPECT_EQ(s["trajectory_frames"].get<int>(), 3);  // t = 0, 0.01, 0.02
  EXPECT_FALSE(s["interrupted"].get<bool>());
  EXPECT_TRUE(fs::exists(dir.path / "liggghts" / liggghts::kLogFile));
}

}  // namespace
}  // namespace drumsim
