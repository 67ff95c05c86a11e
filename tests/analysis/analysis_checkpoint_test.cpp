// The analysis survives checkpoint/restart: a run interrupted (SIGINT, which writes a
// checkpoint) and resumed writes the same coating statistics as an uninterrupted run.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/files.h"
#include "common/run_cli.h"

using drumsim::test::read_text;
using drumsim::test::spawn_drumsim;
using drumsim::test::wait_exit;

namespace fs = std::filesystem;

namespace {

std::vector<std::string> run_args(const fs::path& out) {
  return {"run",    std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
          "--out",  out.string(),
          "--set",  "tablets.count=150",
          "--set",  "simulation.settle=0.2",
          "--set",  "simulation.duration=3.0",
          "--set",  "output.checkpoint_interval=0.05",
          "--set",  "output.trajectory_interval=0",
          "--quiet"};
}

// Waits until the run has rewritten its checkpoint once (so it is mid-run), then signals it.
void signal_after_second_checkpoint(pid_t pid, const fs::path& dir, int sig) {
  const auto t0 = std::chrono::steady_clock::now();
  fs::file_time_type first{};
  bool seen = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    std::error_code ec;
    const auto t = fs::last_write_time(dir / "checkpoint.bin", ec);
    if (!ec) {
      if (!seen)
        first = t, seen = true;
      else if (t != first)
        break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, sig);
}

TEST(AnalysisCheckpoint, InterruptedAndResumedRunGivesTheSameStatistics) {
  const fs::path base =
      fs::temp_directory_path() / ("drumsim_analysis_ckpt_" + std::to_string(getpid()));
  fs::remove_all(base);
  const fs::path ref = base / "ref", cut = base / "cut";
  ASSERT_EQ(wait_exit(spawn_drumsim(run_args(ref))), 0);
  const pid_t pid = spawn_drumsim(run_args(cut));
  signal_after_second_checkpoint(pid, cut, SIGINT);
  ASSERT_EQ(wait_exit(pid), 130);  // stopped mid-run with a checkpoint
  ASSERT_FALSE(fs::exists(cut / "tablets.csv"));
  ASSERT_EQ(wait_exit(spawn_drumsim({"run", "--resume", cut.string(), "--quiet"})), 0);
  for (const char* f : {"tablets.csv", "repose.csv", "cov.csv", "alpha_trace.csv"})
    EXPECT_EQ(read_text(cut / f), read_text(ref / f)) << f;
  const auto a = nlohmann::json::parse(read_text(ref / "summary.json"));
  const auto b = nlohmann::json::parse(read_text(cut / "summary.json"));
  for (const char* k : {"surface_time_mean_s", "surface_time_std_s", "circulation_time_mean_s",
                        "cov", "cov_exponent", "repose_angle_deg", "fraction_never_sprayed",
                        "spray_center", "tablets_with_2plus_events", "analysis_samples"})
    EXPECT_EQ(a[k], b[k]) << k;
  fs::remove_all(base);
}

}  // namespace
