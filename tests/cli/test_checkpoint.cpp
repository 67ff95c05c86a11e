// Checkpoint and restart: a run killed (SIGKILL) or interrupted (SIGINT) and resumed ends
// bit-identical to the uninterrupted run; bad checkpoints are refused.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/files.h"
#include "common/run_cli.h"

using drumsim::test::read_text;
using drumsim::test::run_drumsim;
using drumsim::test::spawn_drumsim;
using drumsim::test::wait_exit;

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kSets = {
    "--set", "tablets.count=150",          "--set", "simulation.settle=0.2",
    "--set", "simulation.duration=3.0",    "--set", "output.checkpoint_interval=0.05",
    "--set", "output.trajectory_interval=0.05", "--quiet"};

std::vector<std::string> run_args(const fs::path& out) {
  std::vector<std::string> a = {"run", std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                "--out", out.string()};
  a.insert(a.end(), kSets.begin(), kSets.end());
  return a;
}

nlohmann::json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

// Waits until the run has written a checkpoint past its first one, then signals it.
void signal_after_checkpoint(pid_t pid, const fs::path& dir, int sig) {
  const auto t0 = std::chrono::steady_clock::now();
  std::uintmax_t first = 0;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    std::error_code ec;
    const auto t = fs::last_write_time(dir / "checkpoint.bin", ec);
    if (!ec) {
      const auto stamp = static_cast<std::uintmax_t>(t.time_since_epoch().count());
      if (first == 0) first = stamp;
      else if (stamp != first) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, sig);
}

class Checkpoint : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One reference run per test process (ctest runs these tests as separate processes).
    ref_ = fs::temp_directory_path() / ("drumsim_ckpt_ref_" + std::to_string(getpid()));
    fs::remove_all(ref_);
    ref_code_ = wait_exit(spawn_drumsim(run_args(ref_)));
  }
  void SetUp() override { ASSERT_EQ(ref_code_, 0) << "the reference run failed"; }
  static int ref_code_;
  static fs::path ref_;
};
fs::path Checkpoint::ref_;
int Checkpoint::ref_code_ = -1;

TEST_F(Checkpoint, KilledAndResumedRunIsBitIdentical) {
  const fs::path d = fs::temp_directory_path() / "drumsim_ckpt_kill";
  fs::remove_all(d);
  const pid_t pid = spawn_drumsim(run_args(d));
  signal_after_checkpoint(pid, d, SIGKILL);
  ASSERT_EQ(wait_exit(pid), 128 + SIGKILL);
  ASSERT_FALSE(fs::exists(d / "summary.json"));
  ASSERT_EQ(wait_exit(spawn_drumsim({"run", "--resume", d.string(), "--quiet"})), 0);
  EXPECT_EQ(summary(d)["state_hash"], summary(ref_)["state_hash"]);
  EXPECT_TRUE(summary(d)["resumed"].get<bool>());
  EXPECT_EQ(read_text(d / "trajectory.csv"), read_text(ref_ / "trajectory.csv"));
  // The summary tells the whole run, as the uninterrupted one does: it counted only the steps
  // after the resume, called the run unsettled and named the scene "scene.resolved".
  const auto resumed = summary(d), whole = summary(ref_);
  for (const char* k : {"scene", "steps", "simulated_s", "settled", "settle_time_s",
                        "settle_at_rest", "settled_fill_fraction"})
    EXPECT_EQ(resumed[k], whole[k]) << k;
  EXPECT_GT(resumed["settle_wall_s"].get<double>(), 0.0);  // (the first process's wall time)
  EXPECT_GT(resumed["resumed_at_s"].get<double>(), 0.0);
  EXPECT_LT(resumed["resumed_at_s"].get<double>(), whole["simulated_s"].get<double>());
}

// Killed in its final phase (its outputs renamed into place, summary.json not yet written:
// made here by copying the finished reference and removing its summary): the resume takes the
// whole trajectory back from its final name and cuts it to the checkpoint. It was refused
// ("trajectory.csv.tmp: partial output of the interrupted run is missing"), so only a fresh run
// recovered (2026-12-17 audit).
TEST_F(Checkpoint, ARunKilledWhileWritingItsOutputsResumes) {
  const fs::path d = fs::temp_directory_path() / "drumsim_ckpt_final";
  fs::remove_all(d);
  fs::copy(ref_, d, fs::copy_options::recursive);
  fs::remove(d / "summary.json");
  ASSERT_TRUE(fs::exists(d / "checkpoint.bin"));
  ASSERT_FALSE(fs::exists(d / "trajectory.csv.tmp"));
  // Rows past the checkpoint, which the resume must cut (they are not the run's).
  { std::ofstream(d / "trajectory.csv", std::ios::app) << "junk past the checkpoint\n"; }
  const std::string whole = read_text(d / "trajectory.csv");
  // A resume that fails leaves the finished file as it was, and no temporary (the file is taken
  // back as a copy; the temporary of a failed resume is removed): here a damaged checkpoint.
  const std::string good = read_text(d / "checkpoint.bin");
  { std::ofstream(d / "checkpoint.bin", std::ios::binary | std::ios::app) << "x"; }
  EXPECT_EQ(run_drumsim("run --resume " + d.string() + " --quiet").code, 2);
  EXPECT_EQ(read_text(d / "trajectory.csv"), whole);
  EXPECT_FALSE(fs::exists(d / "trajectory.csv.tmp"));
  std::ofstream(d / "checkpoint.bin", std::ios::binary) << good;
  const auto r = run_drumsim("run --resume " + d.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(summary(d)["state_hash"], summary(ref_)["state_hash"]);
  EXPECT_LT(summary(d)["resumed_at_s"].get<double>(), summary(d)["simulated_s"].get<double>());
  EXPECT_EQ(read_text(d / "trajectory.csv"), read_text(ref_ / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(d / "trajectory.csv.tmp"));
  fs::remove_all(d);
}

// A run in temp/`name`, interrupted with SIGINT once it has checkpointed (exit 130 expected).
fs::path interrupted_run(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  const pid_t pid = spawn_drumsim(run_args(d));
  signal_after_checkpoint(pid, d, SIGINT);
  EXPECT_EQ(wait_exit(pid), 130);
  return d;
}

TEST_F(Checkpoint, InterruptWritesACheckpointAndExitsCleanly) {
  const fs::path d = interrupted_run("drumsim_ckpt_int");
  ASSERT_EQ(wait_exit(spawn_drumsim({"run", "--resume", d.string(), "--quiet"})), 0);
  EXPECT_EQ(summary(d)["state_hash"], summary(ref_)["state_hash"]);
}

// An initial.csv edited after the checkpoint (another radius) is refused: it resumed with the
// new radii and exit 0, the results silently different.
TEST_F(Checkpoint, AResumeRefusesAnEditedInitialCsv) {
  const fs::path d = interrupted_run("drumsim_ckpt_edited");
  std::string csv = read_text(d / "initial.csv");
  const std::size_t line2 = csv.find('\n') + 1, comma = csv.rfind(',', csv.find('\n', line2));
  csv.replace(comma + 1, csv.find('\n', line2) - comma - 1, "0.0021");  // tablet 0's radius
  std::ofstream(d / "initial.csv") << csv;
  const auto r = drumsim::test::run_drumsim("run --resume " + d.string() + " --quiet");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("initial.csv: not the packing this run started from"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "summary.json"));
}

// A backend that cannot checkpoint (Bullet), interrupted: exit 130, and the partial trajectory
// (of no use without a checkpoint) is removed, not left as trajectory.csv.tmp.
TEST(Interrupt, WithoutACheckpointLeavesNoPartialFiles) {
  const fs::path d = fs::temp_directory_path() / ("drumsim_int_bullet_" + std::to_string(getpid()));
  fs::remove_all(d);
  const pid_t pid = spawn_drumsim({"run", std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml",
                           "--backend", "bullet", "--out", d.string(), "--set",
                           "simulation.settle=0.05", "--set", "simulation.duration=60",
                           "--set", "output.trajectory_interval=0.01", "--quiet"});
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60) &&
         !(fs::exists(d / "trajectory.csv.tmp", ec) &&
           fs::file_size(d / "trajectory.csv.tmp", ec) > 20000))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 130);
  EXPECT_FALSE(fs::exists(d / "trajectory.csv.tmp"));
  EXPECT_FALSE(fs::exists(d / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(d / "scene.resolved.toml"));
  fs::remove_all(d);
}

// SIGINT while settling (nothing made yet): exit 130 at the next 0.02 s of settling, nothing
// written. It used to be ignored until settling ended (minutes, or never for absurd scenes).
TEST(Interrupt, WhileSettlingExitsAt130AndWritesNothing) {
  const fs::path d = fs::temp_directory_path() / "drumsim_int_settle";
  fs::remove_all(d);
  // Settling lasts at least simulation.settle = 600 s of simulated time: hours of wall time.
  const pid_t pid = spawn_drumsim({"run", std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                           "--out", d.string(), "--set", "tablets.count=150", "--set",
                           "simulation.settle=600", "--quiet"});
  // Signal once the run catches SIGINT (bit 1 of SigCgt in /proc/PID/status), not before: the
  // default action would end it by the signal.
  const auto installed = [pid] {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) & 2) != 0;
    return false;
  };
  for (int k = 0; k < 2000 && !installed(); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // into the settling
  kill(pid, SIGINT);
  // It must exit by itself (exit code 130, not killed by the signal) within 20 s.
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(20)) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL() << "still settling 20 s after SIGINT";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(fs::exists(d));
}

TEST_F(Checkpoint, CorruptedTruncatedOrForeignCheckpointsAreRefused) {
  const fs::path d = fs::temp_directory_path() / "drumsim_ckpt_bad";
  fs::remove_all(d);
  fs::copy(ref_, d);
  const std::string good = read_text(d / "checkpoint.bin");
  const std::string good_scene = read_text(d / "scene.resolved.toml");
  ASSERT_GT(good.size(), 100u);
  // Each refusal exits 2 with its own reason.
  auto refused = [&](const std::string& reason) {
    const auto r = run_drumsim("run --resume " + d.string() + " --quiet");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(reason), std::string::npos) << "expected '" << reason << "' in: " << r.output;
  };
  // The run is complete: nothing to resume (it used to complain about a missing partial file).
  refused("this run is complete (it has its summary.json): nothing to resume");
  fs::remove(d / "summary.json");  // as after an interruption, for the checkpoint's own checks
  // A directory in its place (was an internal error, exit 1).
  fs::rename(d / "checkpoint.bin", d / "checkpoint.saved");
  fs::create_directory(d / "checkpoint.bin");
  refused("checkpoint.bin: is a directory");
  fs::remove(d / "checkpoint.bin");
  fs::rename(d / "checkpoint.saved", d / "checkpoint.bin");
  // initial.csv a directory (an internal error, exit 1, naming no file).
  fs::rename(d / "initial.csv", d / "initial.saved");
  fs::create_directory(d / "initial.csv");
  refused("initial.csv: is a directory");
  fs::remove(d / "initial.csv");
  fs::rename(d / "initial.saved", d / "initial.csv");
  // Truncated.
  std::ofstream(d / "checkpoint.bin", std::ios::binary) << good.substr(0, good.size() / 2);
  refused("checkpoint.bin: truncated checkpoint");
  // One flipped byte in the payload: checksum mismatch.
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  std::ofstream(d / "checkpoint.bin", std::ios::binary) << flipped;
  refused("checkpoint checksum mismatch");
  // Another scene: the fingerprint differs.
  std::ofstream(d / "checkpoint.bin", std::ios::binary) << good;
  std::string scene = good_scene;
  scene.replace(scene.find("rpm = 50.0"), 10, "rpm = 51.0");
  std::ofstream(d / "scene.resolved.toml") << scene;
  refused("the checkpoint belongs to another scene");
  // Missing, with the run's own scene back: the missing file is the only fault.
  std::ofstream(d / "scene.resolved.toml") << good_scene;
  fs::remove(d / "checkpoint.bin");
  refused("checkpoint.bin: no checkpoint");
  // The control: with the good checkpoint back its checks pass, and the resume stops only at
  // the partial output, here missing under either name (ARunKilledWhileWritingItsOutputsResumes
  // resumes from the finished one).
  std::ofstream(d / "checkpoint.bin", std::ios::binary) << good;
  fs::remove(d / "trajectory.csv");
  refused("partial output of the interrupted run is missing");
}

}  // namespace
