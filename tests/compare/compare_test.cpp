// `drumsim compare` end to end on the small drum: both backends, two seeds, 0.2 s each.
#include <gtest/gtest.h>
#include <thread>
#include <chrono>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "common/files.h"
#include "common/run_cli.h"

using drumsim::test::read_text;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The report's contract: every quantity, for every backend, present (a number or null).
const std::vector<std::string> kMetrics = {
    "repose_angle_deg",        "bed_surface_angle_deg",   "bed_centroid_angle_deg",
    "surface_time_mean_s",     "surface_time_std_s",      "circulation_time_mean_s",
    "cov",                     "fraction_never_sprayed",  "wall_s",
    "wall_s_per_simulated_s",  "particle_steps_per_s",    "cpu_s_per_simulated_s",
    "particle_steps_per_cpu_s", "step_s",                 "max_overlap_ratio",
    "steady",                  "steady_after_s"};
// Quantities compare measures itself: always a number.
const std::vector<std::string> kAlwaysPresent = {
    "bed_surface_angle_deg", "bed_centroid_angle_deg", "wall_s", "wall_s_per_simulated_s",
    "particle_steps_per_s", "step_s"};
const std::vector<std::string> kChecks = {"drop_rebound_ratio", "drop_restitution",
                                          "head_on_restitution", "head_on_contact_time_s",
                                          "head_on_peak_overlap_ratio"};
const std::vector<std::string> kBackends = {"dem", "bullet"};

int run(const std::string& args) {
  const std::string cmd = std::string(DRUMSIM_BINARY) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Seed k's run (k = 0, 1 of the small drum's seeds 1, 2): named by the seed, as sweeps do.
fs::path seed_dir(const fs::path& dir, const std::string& backend, int k) {
  return dir / backend / ("seed" + std::to_string(k + 1));
}

void check_files(const fs::path& dir) {
  for (const char* f : {"compare.md", "compare.csv", "compare.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  for (const std::string& b : kBackends)
    for (int k : {0, 1}) EXPECT_TRUE(fs::exists(seed_dir(dir, b, k) / "summary.json"));
}

void check_json(const fs::path& dir) {
  const json r = json::parse(read_text(dir / "compare.json"));
  // Bullet's speed counts its own steps, in its summary as in the report: one figure, not the
  // summary's 5.7x (it counted the DEM's step).
  for (int k : {0, 1}) {
    const json s = json::parse(read_text(seed_dir(dir, "bullet", k) / "summary.json"));
    ASSERT_TRUE(s.contains("backend_steps")) << s.dump();
    const double h = s["backend_dt_s"].get<double>();
    EXPECT_GT(h, 0.9 * 5e-4);  // backend.bullet.dt's default, each step at most that
    EXPECT_LE(h, 5e-4 * (1 + 1e-9));
    EXPECT_NEAR(s["particle_steps_per_s"].get<double>(),
                s["n_tablets"].get<double>() * s["backend_steps"].get<double>() /
                    s["wall_s"].get<double>(),
                1e-9 * s["particle_steps_per_s"].get<double>());
    const json dem = json::parse(read_text(seed_dir(dir, "dem", k) / "summary.json"));
    EXPECT_FALSE(dem.contains("backend_steps"));  // the run's own steps
  }
  EXPECT_EQ(r["backends"], json(kBackends));
  EXPECT_EQ(r["seeds"], 2);
  ASSERT_EQ(r["runs"].size(), 4u);
  for (const json& run : r["runs"]) EXPECT_TRUE(run["ok"].get<bool>()) << run.dump();
  std::map<std::string, json> metrics;
  for (const json& m : r["metrics"]) metrics[m["key"]] = m;
  for (const std::string& key : kMetrics) {
    ASSERT_TRUE(metrics.count(key)) << key;
    const json& m = metrics[key];
    for (const std::string& b : kBackends) {
      const json& s = m["backends"][b];
      for (const char* f : {"mean", "spread", "n", "values"}) EXPECT_TRUE(s.contains(f)) << key;
      EXPECT_TRUE(s["mean"].is_number() || s["mean"].is_null()) << key;
      EXPECT_EQ(s["values"].size(), 2u) << key;
    }
    EXPECT_TRUE(m["relative_difference"].contains("bullet")) << key;
  }
  // The steady row is the fraction of seeds with a steady bed: these 0.2 s runs, shorter than
  // twice the smoothing window, are never steady.
  for (const std::string& b : kBackends)
    EXPECT_EQ(metrics["steady"]["backends"][b]["mean"], 0.0) << metrics["steady"].dump();
  for (const std::string& key : kAlwaysPresent)
    for (const std::string& b : kBackends) {
      EXPECT_TRUE(metrics[key]["backends"][b]["mean"].is_number()) << key << " " << b;
      EXPECT_TRUE(metrics[key]["backends"][b]["spread"].is_number()) << key << " " << b;
    }
  // A field a run's summary.json has (e.g. the analysis's, once it writes them) is reported.
  for (const std::string& key : kMetrics)
    for (const std::string& b : kBackends)
      for (int k : {0, 1}) {
        const json s = json::parse(read_text(seed_dir(dir, b, k) / "summary.json"));
        EXPECT_EQ(s["seed"], k + 1) << "the directory is named by the seed";
        if (s.contains(key) && s[key].is_number() && key != "particle_steps_per_s") {
          EXPECT_DOUBLE_EQ(metrics[key]["backends"][b]["values"][k].get<double>(),
                           s[key].get<double>())
              << key;
        }
      }
  std::map<std::string, json> checks;
  for (const json& c : r["checks"]) checks[c["key"]] = c;
  for (const std::string& key : kChecks)
    for (const std::string& b : kBackends) {
      ASSERT_TRUE(checks.count(key)) << key;
      EXPECT_TRUE(checks[key]["backends"][b]["measured"].is_number()) << key << " " << b;
      EXPECT_TRUE(checks[key]["backends"][b]["target"].is_number()) << key << " " << b;
    }
  // Measured against target. Both backends bounce with the scene's e = 0.9: head on within
  // 0.5 %, the drop (gravity acts during the contact and the flight) within 1 %, its height
  // ratio e^2 within 2 % (measured on the default scene: DEM -0.0 / -0.4 / -0.8 %, Bullet -0.0 /
  // +0.3 / +0.5 %). The DEM's head-on contact lasts the elastic Hertz time to 1 % (damping at
  // e = 0.9 changes it by 0.1 %) and its peak overlap lies below the elastic one by the damping,
  // within 6 % (measured -4.2 %); Bullet's contact is one step, so it has no such target.
  auto measured = [&](const char* key, const std::string& b) {
    return checks[key]["backends"][b]["measured"].get<double>();
  };
  auto target = [&](const char* key, const std::string& b) {
    return checks[key]["backends"][b]["target"].get<double>();
  };
  for (const std::string& b : kBackends) {
    EXPECT_NEAR(target("head_on_restitution", b), 0.9, 1e-12);
    EXPECT_NEAR(target("drop_restitution", b), 0.9, 1e-12);
    EXPECT_NEAR(target("drop_rebound_ratio", b), 0.81, 1e-12);
    EXPECT_NEAR(measured("head_on_restitution", b), 0.9, 0.005 * 0.9) << b;
    EXPECT_NEAR(measured("drop_restitution", b), 0.9, 0.01 * 0.9) << b;
    EXPECT_NEAR(measured("drop_rebound_ratio", b), 0.81, 0.02 * 0.81) << b;
  }
  const double tc = target("head_on_contact_time_s", "dem");
  EXPECT_NEAR(measured("head_on_contact_time_s", "dem"), tc, 0.01 * tc);
  const double overlap = target("head_on_peak_overlap_ratio", "dem");
  EXPECT_LT(measured("head_on_peak_overlap_ratio", "dem"), overlap);
  EXPECT_GT(measured("head_on_peak_overlap_ratio", "dem"), 0.94 * overlap);
}

void check_csv_and_markdown(const fs::path& dir) {
  const std::string csv = read_text(dir / "compare.csv");
  EXPECT_EQ(csv.rfind("metric,unit,backend,n,mean,spread,relative_difference_vs_dem,", 0), 0u);
  // (metric, backend) of every data row.
  std::set<std::pair<std::string, std::string>> rows;
  std::stringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    std::stringstream cells(line);
    std::string metric, unit, backend;
    std::getline(cells, metric, ',');
    std::getline(cells, unit, ',');
    std::getline(cells, backend, ',');
    rows.emplace(metric, backend);
  }
  for (const auto* keys : {&kMetrics, &kChecks})
    for (const std::string& key : *keys)
      for (const std::string& b : kBackends) EXPECT_TRUE(rows.count({key, b})) << key << " " << b;
  const std::string md = read_text(dir / "compare.md");
  EXPECT_NE(md.find("| quantity | unit | dem | bullet | bullet vs dem |"), std::string::npos);
  EXPECT_NE(md.find("## Bounce checks"), std::string::npos);
  EXPECT_NE(md.find("Repose angle"), std::string::npos);
  EXPECT_NE(md.find("Fraction never sprayed"), std::string::npos);
  EXPECT_NE(md.find("Particle-steps per wall second"), std::string::npos);
  EXPECT_EQ(md.find("One seed"), std::string::npos);  // two seeds here
}

// One run (seconds), then every file, field and row of the report.
TEST(CompareCli, SmallSceneWritesEveryFileAndField) {
  const fs::path dir =
      fs::temp_directory_path() / ("drumsim_compare_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(run("compare " + std::string(DRUMSIM_SOURCE_DIR) +
                "/scenes/small_drum.toml --backends dem,bullet --seeds 2 --out " + dir.string() +
                " --set simulation.duration=0.2 --set simulation.settle=0.1"),
            0);
  check_files(dir);
  check_json(dir);
  check_csv_and_markdown(dir);
  fs::remove_all(dir);
}

// A Bullet step of 1e-12 s (or of 1 s) is refused before any run, as `run` refuses it: it used
// to fail after the DEM runs (exit 1), and then the bounce checks, which step Bullet at its own
// dt, ran 2.3e11 steps (compare hung). Exit 2, nothing left behind.
TEST(CompareCli, ABackendThatRefusesItsSettingsStopsCompareFirst) {
  const fs::path dir =
      fs::temp_directory_path() / ("drumsim_compare_refused_" + std::to_string(getpid()));
  // And a checkpoint interval, which Bullet cannot honour (it was refused after the DEM run).
  for (const char* set : {"backend.bullet.dt=1e-12", "backend.bullet.dt=1",
                          "output.checkpoint_interval=0.02"}) {
    fs::remove_all(dir);
    EXPECT_EQ(run("compare " + std::string(DRUMSIM_SOURCE_DIR) +
                  "/scenes/small_drum.toml --backends dem,bullet --out " + dir.string() +
                  " --set simulation.duration=0.05 --set simulation.settle=0.05"
                  " --set " + set),
              2)
        << set;
    EXPECT_FALSE(fs::exists(dir)) << set;
  }
}

// LIGGGHTS runs in compare like the others, but the bounce checks (one or two tablets stepped
// in-process) are not run for it: the report says so instead of showing an internal error.
TEST(CompareCli, LiggghtsChecksAreMarkedNotRun) {
  if (std::system("command -v liggghts > /dev/null 2>&1") != 0) GTEST_SKIP() << "no liggghts";
  const fs::path dir =
      fs::temp_directory_path() / ("drumsim_compare_liggghts_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const auto r0 = drumsim::test::run_drumsim(
      "compare " + std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml --backends "
      "dem,liggghts --out " + dir.string() +
      " --set simulation.duration=0.3 --set simulation.settle=0.05");
  ASSERT_EQ(r0.code, 0) << r0.output;
  const json r = json::parse(read_text(dir / "compare.json"));
  // Its CPU time is the child process's too: at least LIGGGHTS' own loop time (one process).
  // std::clock() counted drumsim's alone (0.91 s per simulated second against ~5 in the log).
  const std::string log = read_text(dir / "liggghts" / "seed1" / "liggghts" / "log.liggghts");
  const std::size_t at = log.find("Loop time of ");
  ASSERT_NE(at, std::string::npos) << log;
  const double loop_s = std::stod(log.substr(at + 13));
  for (const json& m : r["metrics"])
    if (m["key"] == "cpu_s_per_simulated_s") {
      const double cpu_s = m["backends"]["liggghts"]["values"][0].get<double>() * 0.3;
      EXPECT_GT(cpu_s, 0.9 * loop_s) << "LIGGGHTS loop " << loop_s << " s";
    }
  for (const json& c : r["checks"]) {
    EXPECT_TRUE(c["backends"]["liggghts"].value("not_run", false)) << c.dump();
    EXPECT_FALSE(c["backends"]["dem"].contains("error")) << c.dump();
  }
  const std::string md = read_text(dir / "compare.md");
  EXPECT_NE(md.find("- liggghts checks not run: the checks step one or two tablets"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("needs a work directory"), std::string::npos) << md;
  fs::remove_all(dir);
}

// Ctrl-C: while the first seed settles, nothing is written (a report of 0 seeds was); during a
// run, the report lists that run as interrupted, not "ok".
TEST(CompareCli, InterruptedComparesSayWhatHappened) {
  const fs::path dir =
      fs::temp_directory_path() / ("drumsim_compare_int_" + std::to_string(getpid()));
  const std::string scene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml";
  auto wait_for = [](const fs::path& p) {
    const auto t0 = std::chrono::steady_clock::now();
    std::error_code ec;
    while (!fs::exists(p, ec) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  };
  fs::remove_all(dir);
  pid_t pid = drumsim::test::spawn_drumsim({"compare", scene, "--backends", "dem", "--out",
                                            dir.string(), "--set", "simulation.settle=60", "-q"});
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGINT);
  EXPECT_EQ(drumsim::test::wait_exit(pid), 130);
  EXPECT_FALSE(fs::exists(dir));
  pid = drumsim::test::spawn_drumsim({"compare", scene, "--backends", "dem", "--out", dir.string(),
                                      "--set", "simulation.settle=0.05", "--set",
                                      "simulation.duration=60", "-q"});
  wait_for(dir / "dem" / "seed1" / "trajectory.csv.tmp");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  EXPECT_EQ(drumsim::test::wait_exit(pid), 130);
  const json r = json::parse(read_text(dir / "compare.json"));
  ASSERT_EQ(r["runs"].size(), 1u) << r.dump();
  EXPECT_FALSE(r["runs"][0]["ok"].get<bool>());
  EXPECT_TRUE(r["runs"][0]["interrupted"].get<bool>());
  EXPECT_NE(read_text(dir / "compare.md").find("| interrupted |"), std::string::npos);
  // Killed mid-run (no report written): the same command takes the directory over again (it
  // was "not empty and not an earlier compare's directory").
  fs::remove_all(dir);
  pid = drumsim::test::spawn_drumsim({"compare", scene, "--backends", "dem", "--out", dir.string(),
                                      "--set", "simulation.settle=0.05", "--set",
                                      "simulation.duration=60", "-q"});
  wait_for(dir / "dem" / "seed1" / "trajectory.csv.tmp");
  kill(pid, SIGKILL);
  EXPECT_EQ(drumsim::test::wait_exit(pid), 128 + SIGKILL);
  const auto again = drumsim::test::run_drumsim(
      "compare " + scene + " --backends dem --out " + dir.string() +
      " --set simulation.settle=0.05 --set simulation.duration=0.05 -q");
  EXPECT_EQ(again.code, 0) << again.output;
  fs::remove_all(dir);
}

// --out onto an earlier compare replaces its report and runs (the old seed2/ stayed beside a
// report of one seed); a user's non-empty directory or a run's is refused, untouched.
TEST(CompareCli, ReusingADirectoryReplacesAnEarlierCompareOnly) {
  const fs::path dir =
      fs::temp_directory_path() / ("drumsim_compare_reuse_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string base = "compare " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/small_drum.toml --backends dem --set simulation.duration=0.05 "
                           "--set simulation.settle=0.05 -q --out ";
  // (frames asked for in the scene are not drawn without --frames: said, not silent)
  const auto frames = drumsim::test::run_drumsim(base + dir.string() +
                                                 " --seeds 2 --set output.frame_interval=0.02");
  ASSERT_EQ(frames.code, 0) << frames.output;
  EXPECT_NE(frames.output.find("compare runs draw no frames without --frames"), std::string::npos)
      << frames.output;
  // Directories are named by the seed (the scene's is 1): seed1 and seed2.
  ASSERT_TRUE(fs::exists(dir / "dem" / "seed2"));
  ASSERT_EQ(run(base + dir.string() + " --seeds 1"), 0);
  EXPECT_TRUE(fs::exists(dir / "dem" / "seed1" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "dem" / "seed2"));
  // One seed: the report says its differences have no spread to be judged by.
  EXPECT_NE(read_text(dir / "compare.md").find("**One seed: no spread.**"), std::string::npos);
  const fs::path mine = dir.string() + "_mine";
  fs::remove_all(mine);
  fs::create_directories(mine);
  std::ofstream(mine / "compare.md") << "my notes";
  const auto r = drumsim::test::run_drumsim(base + mine.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("not empty and not an earlier compare's directory"), std::string::npos)
      << r.output;
  EXPECT_EQ(read_text(mine / "compare.md"), "my notes");
  fs::remove_all(dir);
  fs::remove_all(mine);
}

TEST(CompareCli, UnknownBackendIsAnInputError) {
  EXPECT_EQ(run("compare " + std::string(DRUMSIM_SOURCE_DIR) +
                "/scenes/small_drum.toml --backends dem,nosuch --out /tmp/unused_drumsim"),
            2);
}

}  // namespace
