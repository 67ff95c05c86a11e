// End to end through the CLI: a short, half-length drum run (about 450 tablets, 2 s) gives
// non-trivial coating statistics; `drumsim analyze` of its trajectory (written at the sampling
// interval with 17 digits) reproduces them exactly; the same frames as a LAMMPS dump give the
// same statistics; malformed input is a clean input error naming file:line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/files.h"

using drumsim::test::read_text;

namespace fs = std::filesystem;

namespace {

const std::string kBinary = DRUMSIM_BINARY;
const std::string kScene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml";
const std::string kSets =
    " --set drum.length=0.03 --set simulation.duration=2 --set output.sample_interval=0.01"
    " --set output.trajectory_interval=0.01 --set output.trajectory_precision=17";

// Fields that measure wall time, not the statistics.
bool is_timing(const std::string& key) {
  return key == "analysis_wall_s" || key == "analysis_cpu_s" || key == "analysis_ms_per_sample";
}

nlohmann::json load_json(const fs::path& p) { return nlohmann::json::parse(read_text(p)); }

// Runs a shell command; returns its exit status and leaves stderr in `err`.
int run(const std::string& cmd, const fs::path& err_file, std::string* err = nullptr) {
  const int rc = std::system((cmd + " 2> " + err_file.string()).c_str());
  if (err) *err = read_text(err_file);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// A scratch directory removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::path(testing::TempDir()) / ("drumsim_" + tag + "_" + std::to_string(getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void check_run_statistics(const fs::path& dir) {
  const nlohmann::json s = load_json(dir / "run/summary.json");
  for (const char* k :
       {"repose_angle_deg", "steady_after_s", "surface_time_mean_s", "surface_time_std_s",
        "circulation_time_mean_s", "tablets_with_2plus_events", "cov", "cov_exponent",
        "time_to_cov_10pct_s", "time_to_cov_5pct_s", "fraction_never_sprayed", "spray_center",
        "spray_direction"})
    EXPECT_TRUE(s.contains(k)) << k;
  const int n = s["n_tablets"];
  EXPECT_GT(n, 300);
  EXPECT_GT(s["surface_time_mean_s"].get<double>(), 0.0);
  EXPECT_GT(s["tablets_with_2plus_events"].get<int>(), 10);
  EXPECT_GT(s["circulation_time_mean_s"].get<double>(), 0.05);
  EXPECT_GT(s["cov"].get<double>(), 0.3);
  EXPECT_LT(s["cov_exponent"].get<double>(), 0.0);
  const double never = s["fraction_never_sprayed"];
  EXPECT_GT(never, 0.0);
  EXPECT_LT(never, 1.0);
  const double angle = s["repose_angle_deg"];
  EXPECT_GT(angle, 10.0);
  EXPECT_LT(angle, 45.0);
  // The "surface" zone sits inside the drum, below the axis, spraying downwards.
  const auto c = s["spray_center"].get<std::vector<double>>();
  const auto d = s["spray_direction"].get<std::vector<double>>();
  EXPECT_LT(std::hypot(c[0], c[1]), 0.03);
  EXPECT_NEAR(std::hypot(d[0], d[1], d[2]), 1.0, 1e-9);
  EXPECT_LT(d[1], -0.7);
  // Files: one row per tablet, per traced sample, per sample.
  const auto lines = [](const fs::path& p) {
    const std::string t = read_text(p);
    return std::count(t.begin(), t.end(), '\n');
  };
  EXPECT_EQ(lines(dir / "run/tablets.csv"), n + 1);
  // The tablets that ran: 4 mm, one size, per tablet and in the summary.
  const std::string tablets = read_text(dir / "run/tablets.csv");
  EXPECT_EQ(tablets.rfind("id,radius_m,surface_time_s,", 0), 0u);
  EXPECT_EQ(tablets.substr(tablets.find('\n') + 1, 8), "0,0.002,");
  EXPECT_DOUBLE_EQ(s["tablet_diameter_mean_m"].get<double>(), 0.004);
  EXPECT_NEAR(s["tablet_diameter_std_m"].get<double>(), 0.0, 1e-15);
  const int samples = s["analysis_samples"];
  EXPECT_EQ(lines(dir / "run/repose.csv"), samples + 1);
  EXPECT_EQ(lines(dir / "run/cov.csv"), samples + 1);
  EXPECT_EQ(lines(dir / "run/alpha_trace.csv"), 3 * samples + 1);
}

void check_offline_equals_online(const fs::path& dir) {
  const fs::path out = dir / "offline";
  ASSERT_EQ(run(kBinary + " analyze " + (dir / "run/trajectory.csv").string() + " --scene " +
                    kScene + kSets + " --quiet --frame-alpha --out " + out.string(),
                dir / "offline.err"),
            0)
      << read_text(dir / "offline.err");
  const nlohmann::json on = load_json(dir / "run/summary.json");
  const nlohmann::json off = load_json(out / "summary.json");
  int compared = 0;
  for (auto it = off.begin(); it != off.end(); ++it) {
    if (!on.contains(it.key()) || is_timing(it.key()) || it.key() == "n_tablets") continue;
    EXPECT_EQ(on[it.key()], it.value()) << it.key();  // bit-identical doubles
    ++compared;
  }
  EXPECT_GT(compared, 40);
  for (const char* f : {"tablets.csv", "repose.csv", "cov.csv", "alpha_trace.csv"})
    EXPECT_EQ(read_text(dir / "run" / f), read_text(out / f)) << f;
  // frame_alpha.csv: every tablet at every frame.
  const std::string fa = read_text(out / "frame_alpha.csv");
  EXPECT_EQ(std::count(fa.begin(), fa.end(), '\n'),
            on["analysis_samples"].get<long>() * on["n_tablets"].get<long>() + 1);
  // With the run's own scene.resolved.toml: the same figures, under the run's scene name (the
  // summary said "scene.resolved", the file's name; 2026-12-16 walkthrough).
  const fs::path again = dir / "offline_resolved";
  ASSERT_EQ(run(kBinary + " analyze " + (dir / "run/trajectory.csv").string() + " --scene " +
                    (dir / "run/scene.resolved.toml").string() + " --quiet --out " +
                    again.string(),
                dir / "offline_resolved.err"),
            0)
      << read_text(dir / "offline_resolved.err");
  const nlohmann::json resolved = load_json(again / "summary.json");
  EXPECT_EQ(resolved["scene"], on["scene"]);
  EXPECT_EQ(resolved["surface_time_std_s"], on["surface_time_std_s"]);
  // Frames coarser than the scene's sample interval (10 ms against 2 ms): a warning that T_c
  // comes out too long; at the run's own interval, none.
  std::string err;
  run(kBinary + " analyze " + (dir / "run/trajectory.csv").string() + " --scene " +
          (dir / "run/scene.resolved.toml").string() +
          " --set output.sample_interval=0.002 --out " + (dir / "coarse").string(),
      dir / "coarse.err", &err);
  EXPECT_NE(err.find("drumsim: warning: frames are 0.00999 s apart"), std::string::npos) << err;
  EXPECT_NE(err.find("coarser than output.sample_interval = 0.002 s: short passes are missed, "
                     "so the circulation time comes out too long"),
            std::string::npos)
      << err;
  run(kBinary + " analyze " + (dir / "run/trajectory.csv").string() + " --scene " + kScene +
          kSets + " --out " + (dir / "fine").string(),
      dir / "fine.err", &err);
  EXPECT_EQ(err.find("warning: frames are"), std::string::npos) << err;
}

void check_dump_equals_online(const fs::path& dir) {
  // Rewrite trajectory.csv as a dump: TIMESTEP = t / dt, columns reordered, diameter instead of
  // radius, rows shuffled.
  const nlohmann::json on = load_json(dir / "run/summary.json");
  const double dt = on["dt_s"];
  std::ifstream in(dir / "run/trajectory.csv");
  std::ofstream dump(dir / "run.dump");
  std::string line;
  std::getline(in, line);  // header t,id,x,y,z,vx,vy,vz,wx,wy,wz,r
  std::map<long long, std::vector<std::string>> frames;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    const long long step = std::llround(std::stod(f[0]) / dt);
    char row[256];
    std::snprintf(row, sizeof row, "1 %s %s %s %.17g %s", f[4].c_str(), f[1].c_str(), f[2].c_str(),
                  2 * std::stod(f[11]), f[3].c_str());
    frames[step].push_back(row);
  }
  std::mt19937 rng(1);
  for (auto& [step, rows] : frames) {
    std::shuffle(rows.begin(), rows.end(), rng);
    dump << "ITEM: TIMESTEP\n"
         << step << "\nITEM: NUMBER OF ATOMS\n"
         << rows.size() << "\nITEM: BOX BOUNDS ff ff ff\n-0.03 0.03\n-0.03 0.03\n-0.015 0.015\n"
         << "ITEM: ATOMS type z id x diameter y\n";
    for (const auto& r : rows) dump << r << "\n";
  }
  dump.close();
  char dt_arg[64];
  std::snprintf(dt_arg, sizeof dt_arg, " --dt %.17g", dt);
  const fs::path out = dir / "dump";
  ASSERT_EQ(run(kBinary + " analyze " + (dir / "run.dump").string() + " --scene " + kScene + kSets +
                    dt_arg + " --quiet --out " + out.string(),
                dir / "dump.err"),
            0)
      << read_text(dir / "dump.err");
  const nlohmann::json off = load_json(out / "summary.json");
  EXPECT_EQ(off["format"], "lammps-dump");
  // Without --dt, for a scene of other tablets than the dump's, the dump is timed by its own
  // tablets' automatic dt: said (it was silent, its frames dropped as after the duration).
  std::string err;
  run(kBinary + " analyze " + (dir / "run.dump").string() + " --scene " + kScene + kSets +
          " --set tablets.diameter=0.005 --out " + (dir / "dump_other").string(),
      dir / "dump_other.err", &err);
  EXPECT_NE(err.find("note: the dump's smallest tablet (r = "), std::string::npos) << err;
  // Times t = step dt differ from the run's accumulated times in the last digits only.
  for (const char* k : {"surface_time_mean_s", "surface_time_std_s", "circulation_time_mean_s",
                        "cov", "repose_angle_deg", "fraction_never_sprayed"})
    EXPECT_NEAR(off[k].get<double>(), on[k].get<double>(), 1e-9 * std::abs(on[k].get<double>()))
        << k;
  EXPECT_EQ(off["tablets_with_2plus_events"], on["tablets_with_2plus_events"]);
  EXPECT_EQ(off["analysis_samples"], on["analysis_samples"]);
}

// One run serves all checks (ctest runs each TEST in its own process).
TEST(AnalysisCli, ShortDrumRunThenOfflineAndDumpAnalyses) {
  const TempDir tmp("analysis_cli");
  const fs::path& dir = tmp.path;
  ASSERT_EQ(run(kBinary + " run " + kScene + kSets + " --quiet --out " + (dir / "run").string(),
                dir / "run.err"),
            0)
      << read_text(dir / "run.err");
  {
    SCOPED_TRACE("run statistics");
    check_run_statistics(dir);
  }
  {
    SCOPED_TRACE("offline == online");
    check_offline_equals_online(dir);
  }
  {
    SCOPED_TRACE("LAMMPS dump");
    check_dump_equals_online(dir);
  }
}

TEST(AnalysisCli, MalformedInputIsAnInputErrorWithFileAndLine) {
  const TempDir tmp("analysis_bad");
  const fs::path& dir = tmp.path;
  std::ofstream(dir / "bad.dump") << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\nmany\n";
  std::string err;
  EXPECT_EQ(run(kBinary + " analyze " + (dir / "bad.dump").string() + " --scene " + kScene +
                    " --quiet --out " + (dir / "bad").string(),
                dir / "bad.err", &err),
            2);
  EXPECT_NE(err.find("bad.dump:4"), std::string::npos) << err;
  std::ofstream(dir / "bad.csv") << "t,id,x,y,z,vx,vy,vz,wx,wy,wz,r\n0,0,0,0,0,0,0,0,0,0,0,-1\n";
  EXPECT_EQ(run(kBinary + " analyze " + (dir / "bad.csv").string() + " --scene " + kScene +
                    " --quiet --out " + (dir / "bad").string(),
                dir / "bad.err", &err),
            2);
  EXPECT_NE(err.find("bad.csv:2"), std::string::npos) << err;
}

// What analyze used to accept with exit 0 (and empty or meaningless statistics): --dt for a
// CSV (ignored), an analysis window with no frames in it, a trajectory of a larger drum, and
// --out pointing at the run's own directory (its summary.json replaced). Each is exit 2, and
// an output directory made for the analysis is not left behind empty.
TEST(AnalysisCli, MisfitOptionsAndWindowsAreRefused) {
  const TempDir tmp("analysis_misfit");
  const fs::path& dir = tmp.path;
  const std::string small = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml";
  ASSERT_EQ(run(kBinary + " run " + small +
                    " --quiet --set simulation.settle=0.05 --set "
                    "simulation.duration=0.1 --set output.trajectory_interval=0.01 --out " +
                    (dir / "run").string(),
                dir / "run.err"),
            0)
      << read_text(dir / "run.err");
  const std::string analyze = kBinary + " analyze " + (dir / "run" / "trajectory.csv").string() +
                              " --scene " + small + " --quiet";
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {" --dt 0.001", "--dt and --step0 are for LAMMPS dumps"},
      {" --step0 5", "--dt and --step0 are for LAMMPS dumps"},
      {" --set analysis.start=0.5", "0 frame(s) from analysis.start = 0.5 s"},
      {" --set drum.diameter=0.02", "lie outside the scene's drum (diameter 0.02 m"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(run(analyze + c.args + " --out " + (dir / "new").string(), dir / "a.err", &err), 2)
        << c.args << ": " << err;
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.args << ": " << err;
    EXPECT_FALSE(fs::exists(dir / "new")) << c.args;
  }
  const std::string before = read_text(dir / "run" / "summary.json");
  std::string err;
  EXPECT_EQ(run(analyze + " --out " + (dir / "run").string(), dir / "a.err", &err), 2) << err;
  EXPECT_NE(err.find("that is the run's own directory"), std::string::npos) << err;
  EXPECT_EQ(read_text(dir / "run" / "summary.json"), before);
  // Nor another run's directory (it was overwritten, exit 0).
  fs::create_directories(dir / "other");
  fs::copy_file(dir / "run" / "scene.resolved.toml", dir / "other" / "scene.resolved.toml");
  EXPECT_EQ(run(analyze + " --out " + (dir / "other").string(), dir / "a.err", &err), 2) << err;
  EXPECT_NE(err.find("that is another run's directory"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "other" / "summary.json"));
  EXPECT_EQ(run(analyze, dir / "a.err", &err), 0) << err;  // the default: <run>/analysis
  EXPECT_TRUE(fs::exists(dir / "run" / "analysis" / "summary.json"));
}

}  // namespace
