// The drumsim command end to end: exit codes, messages, files written (or not).
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>

#include "common/files.h"
#include "common/run_cli.h"
#include "io/scene_io.h"

using drumsim::test::read_text;

namespace fs = std::filesystem;

namespace {

using Result = drumsim::test::CliResult;
Result drumsim(const std::string& args) { return drumsim::test::run_drumsim(args); }

fs::path scratch(const std::string& name) {
  return drumsim::test::fresh_dir("drumsim_cli_" + name);
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(Cli, UnknownKeyExitsTwoNamingFileLineKeyAndWritesNothing) {
  const fs::path d = scratch("unknown");
  write(d / "s.toml", "[drum]\nrpm = 50.0\nrmp = 3\n");
  const Result r = drumsim("run " + (d / "s.toml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("s.toml:3: key 'drum.rmp': unknown key"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// A scene file with no keys ran the whole default scene (a failed copy became the paper's
// defaults), and /dev/zero was read until memory ran out (2026-12-17 audit).
TEST(Cli, EmptyOrEndlessSceneFilesAreRefused) {
  const fs::path d = scratch("empty");
  for (const char* text : {"", "  \n\n", "# only a comment\n"}) {
    write(d / "s.toml", text);
    const Result r = drumsim("run " + (d / "s.toml").string() + " --out " + (d / "out").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("s.toml: the scene file has no keys"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
  const Result zero = drumsim("run /dev/zero --out " + (d / "out").string());
  EXPECT_EQ(zero.code, 2) << zero.output;
  EXPECT_NE(zero.output.find("/dev/zero: larger than 16 MiB; not a scene file"), std::string::npos)
      << zero.output;
}

// Spray settings that were accepted with plausible-looking statistics: a zone wider than the
// drum, a nozzle point so far out that the beam check overflowed to NaN (2026-12-17 audit).
TEST(Cli, ASprayWiderThanTheDrumOrFromAfarIsRefused) {
  const std::string scene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml";
  const Result wide = drumsim("run " + scene + " --set spray.diameter=1");
  EXPECT_EQ(wide.code, 2) << wide.output;
  EXPECT_NE(wide.output.find("key 'spray.diameter': the spray zone is wider than the drum "
                             "(spray.diameter = 1 m, drum.diameter = 0.04 m)"),
            std::string::npos)
      << wide.output;
  const Result far =
      drumsim("run " + scene + " --set spray.center=[0,0,1e300] --set spray.direction=vertical");
  EXPECT_EQ(far.code, 2) << far.output;
  EXPECT_NE(far.output.find("key 'spray.center': a point this far out"), std::string::npos)
      << far.output;
}

// An output interval under half the step acts every step: a warning says so (also quietly).
TEST(Cli, AnIntervalShorterThanTheStepIsWarnedAbout) {
  const fs::path d = scratch("interval");
  const Result r = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/small_drum.toml -q --set simulation.settle=0.05 "
                           "--set simulation.duration=0.01 --set output.trajectory_interval=1e-9 "
                           "--set output.checkpoint_interval=1e-9 --out " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* key : {"output.trajectory_interval", "output.checkpoint_interval"})
    EXPECT_NE(r.output.find(std::string("warning: ") + key +
                            " = 1e-09 s is shorter than half the time step"),
              std::string::npos)
        << r.output;
  EXPECT_EQ(r.output.find("output.sample_interval"), std::string::npos) << r.output;
}

// A run into a sweep's or a compare's directory mixed its files with theirs (and the sweep then
// refused to continue there); compare and sweep refused the reverse already.
TEST(Cli, ARunIntoASweepOrCompareDirectoryIsRefused) {
  const fs::path d = scratch("other");
  for (const char* marker : {"study.json", "compare.json"}) {
    fs::remove_all(d / "out");
    fs::create_directories(d / "out");
    write(d / "out" / marker, "{}\n");
    const Result r = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                             "/scenes/small_drum.toml --out " + (d / "out").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("a run needs one of its own"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "out" / "scene.resolved.toml"));
  }
}

// A --set value that is no TOML number arrives as a string; the error says what TOML wants
// (".5", "1e400" and a seed past 2^63 read only "expected a number, got a string").
TEST(Cli, ASetValueThatIsNoTomlNumberSaysWhy) {
  const std::string scene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml";
  for (const char* set : {"drum.rpm=.5", "drum.rpm=1e400", "simulation.seed=18446744073709551615"}) {
    const Result r = drumsim("run " + scene + " --set " + set);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("which is not a TOML number: write digits on both sides"),
              std::string::npos)
        << set << "\n" << r.output;
  }
  // An unquoted '#' starts a TOML comment: 10#x ran at 10 rpm.
  const Result hash = drumsim("run " + scene + " --set drum.rpm=10#x");
  EXPECT_EQ(hash.code, 2) << hash.output;
  EXPECT_NE(hash.output.find("(--set drum.rpm=10#x): '#' starts a TOML comment"),
            std::string::npos)
      << hash.output;
  const Result word = drumsim("run " + scene + " --set drum.rpm=fast");
  EXPECT_EQ(word.code, 2) << word.output;
  EXPECT_NE(word.output.find("expected a number, got a string\n"), std::string::npos)
      << word.output;
}

// A trajectory that ends (at a frame boundary) before the run did is analysed with a warning
// naming the time it covers; the whole one without.
TEST(Cli, AnalyzeOfATrajectoryCutShortSaysSo) {
  const fs::path d = scratch("cut");
  ASSERT_EQ(drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                    "/scenes/small_drum.toml -q --set simulation.settle=0.1 --set "
                    "simulation.duration=0.5 --out " + (d / "run").string())
                .code,
            0);
  std::ifstream in(d / "run" / "summary.json");
  const int n = nlohmann::json::parse(in)["n_tablets"].get<int>();
  std::ifstream traj(d / "run" / "trajectory.csv");
  std::ofstream cut(d / "cut.csv");
  std::string line;
  for (int k = 0; k < 1 + 5 * n && std::getline(traj, line); ++k) cut << line << "\n";  // 5 frames
  cut.close();
  const std::string scene = " --scene " + (d / "run" / "scene.resolved.toml").string() + " -q";
  const Result r = drumsim("analyze " + (d / "cut.csv").string() + scene + " --out " +
                           (d / "a1").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: the frames end at t = 0.2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("before simulation.duration = 0.5 s"), std::string::npos) << r.output;
  const Result whole = drumsim("analyze " + (d / "run" / "trajectory.csv").string() + scene +
                               " --out " + (d / "a2").string());
  EXPECT_EQ(whole.code, 0) << whole.output;
  EXPECT_EQ(whole.output.find("frames end"), std::string::npos) << whole.output;
}

TEST(Cli, MissingSceneExitsTwo) {
  const Result r = drumsim("run /nonexistent/scene.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("/nonexistent/scene.toml: scene file not found"), std::string::npos);
}

TEST(Cli, BadInitialCsvExitsTwoAndWritesNothing) {
  const fs::path d = scratch("csv");
  write(d / "t.csv", "id,x,y,z,vx,vy,vz,wx,wy,wz,r\n0,0,0,0,0,0,0,0,0,0,-0.002\n");
  write(d / "s.toml", "[tablets]\ninitial = \"t.csv\"\n");
  const Result r = drumsim("run " + (d / "s.toml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("t.csv:2: column 'r': radius must be > 0"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  // A directory opens as an empty stream: it was reported as "empty file".
  fs::create_directories(d / "dir.csv");
  write(d / "s.toml", "[tablets]\ninitial = \"dir.csv\"\n");
  const Result dir = drumsim("run " + (d / "s.toml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(dir.code, 2) << dir.output;
  EXPECT_NE(dir.output.find("dir.csv: is a directory; expected the initial tablets CSV"),
            std::string::npos)
      << dir.output;
}

// An initial CSV the run cannot start from: refused with its line, before anything is written
// (it used to fail as "unstable at step 1", exit 1, with advice about the time step).
TEST(Cli, InitialTabletsThatCannotStartAreRefusedNamingTheLine) {
  const fs::path d = scratch("csv_geometry");
  const std::string head = "id,x,y,z,vx,vy,vz,wx,wy,wz,r\n0,0,-0.02,0,0,0,0,0,0,0,0.002\n";
  const std::array<std::array<const char*, 2>, 6> cases = {{
      {"1,0,-0.02,0.0001,0,0,0,0,0,0,0.002\n", "t.csv:2: tablet 0 and tablet 1 (line 3) overlap"},
      // Too fast for the stiffness: a head-on Hertz impact on the wall (m* = m, R* = r, E* =
      // E / (2 (1 - nu^2))) overlaps (15 m* v^2 / (16 sqrt(R*) E*))^(2/5) / r = 101 % at
      // 2.3 m/s (E = 0.1 MPa, nu = 0.3, 4 mm, 2690 kg/m^3): refused from a whole radius on.
      {"1,0.01,-0.02,0,1e6,0,0,0,0,0,0.002\n", "t.csv:3: tablet 1 moves at 1e+06 m/s: a head-on"},
      {"1,0.01,-0.02,0,0,2.3,0,0,0,0,0.002\n",
       "t.csv:3: tablet 1 moves at 2.3 m/s: a head-on impact at that speed would overlap 101 % of "
       "its radius, more than the whole radius"},
      {"1,0,-0.02,0.031,0,0,0,0,0,0,0.002\n",
       "t.csv:3: tablet 1 at (0, -0.02, 0.031) m reaches 0.003 m"},
      {"1,1.0,0,0,0,0,0,0,0,0,0.002\n", "t.csv:3: tablet 1 at (1, 0, 0) m reaches 0.972 m"},
      {"1,0,0,0,0,0,0,0,0,0,1.0\n", "t.csv:3: tablet 1 (r = 1 m) does not fit in the drum"},
  }};
  for (const auto& [row, expected] : cases) {
    write(d / "t.csv", head + row);
    write(d / "s.toml", "[tablets]\ninitial = \"t.csv\"\n");
    const Result r = drumsim("run " + (d / "s.toml").string() + " --out " + (d / "out").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
  // Below a whole radius the speed is the run-time guard's to judge: 2 m/s would overlap 90 %
  // head-on (past contact.max_overlap = 75 %), but is not refused (in 0.01 s, rising towards the
  // axis, it meets nothing).
  write(d / "t.csv", head + "1,0.01,-0.02,0,0,2.0,0,0,0,0,0.002\n");
  write(d / "s.toml", "[tablets]\ninitial = \"t.csv\"\n[simulation]\nduration = 0.01\n");
  const Result fast = drumsim("run " + (d / "s.toml").string() + " -q --out " + (d / "out").string());
  EXPECT_EQ(fast.code, 0) << fast.output;
}

// The random fill keeps to the tablets' side of every plane (it used to fill the whole drum,
// and the first step failed with tablets far through the plane).
TEST(Cli, RandomFillKeepsToThePlanes) {
  const fs::path d = scratch("fill_plane");
  write(d / "s.toml",
        "[tablets]\ncount = 60\n[simulation]\nsettle = 0.1\nduration = 0.02\n"
        "[[planes]]\npoint = [0.0, -0.01, 0.0]\nnormal = [0.0, 1.0, 0.0]\n");
  const Result r = drumsim("run " + (d / "s.toml").string() + " -q --out " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(d / "out" / "initial.csv");
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    double v[11];
    char comma;
    std::istringstream row(line);
    row >> v[0];
    for (int k = 1; k < 11; ++k) row >> comma >> v[k];
    EXPECT_GT(v[2] - v[10], -0.01 - 0.75 * v[10]) << line;  // y - r above the plane, within
    ++rows;                                                 // the allowed overlap
  }
  EXPECT_EQ(rows, 60);
}

TEST(Cli, TooLargeTimeStepIsRefused) {
  const fs::path d = scratch("dt");
  const Result r = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/yamane1995.toml --set simulation.dt=1e-3 --out " +
                           (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("cannot resolve a contact"), std::string::npos) << r.output;
}

// Values that would make a run or its settling take more than kMaxSteps steps (hours to years,
// or an overflowing step count) are refused up front, naming the scene file and the key, and
// nothing is written. Each of these once hung in settling or ran 1 step and exited 0.
TEST(Cli, RunsOfAbsurdlyManyStepsAreRefusedNamingTheKey) {
  const fs::path d = scratch("steps");
  const std::string scene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml";
  // The override, and what the message blames: the command line for a key given there (or a
  // dt given there), else the scene file, whose duration an automatic dt turned into too many
  // steps (the message then names what sets that dt).
  const std::array<std::array<const char*, 3>, 6> cases = {{
      {"simulation.duration=1e300", "simulation.duration = 1e+300 s is",
       "command line (--set simulation.duration): "},
      {"simulation.dt=1e-300", "simulation.duration = 10 s is 1e+301 steps of dt = 1e-300 s",
       "command line (--set simulation.dt): "},
      // (the cause, not the duration the step count is about: the dt is "auto")
      {"material.tablet.youngs_modulus=1e300", "youngs_modulus",
       "command line (--set material.tablet.youngs_modulus): "},
      // (now refused before the step count: under that weight a tablet sinks into the wall)
      {"world.gravity=[0.0,-1e300,0.0]", "too heavy for their stiffness",
       "command line (--set world.gravity): "},
      {"simulation.settle=1e300", "simulation.settle = 1e+300 s (up to 1e+301 s)",
       "command line (--set simulation.settle): "},
      {"backend.bullet.dt=1e-12", "backend.bullet.dt = 1e-12 s is too short",
       "command line (--set backend.bullet.dt): "},
  }};
  for (const auto& [set, expected, blamed] : cases) {
    const Result r = drumsim("run " + scene + " --set " + set + " --set tablets.fill=0.05" +
                             (std::string(set).rfind("backend.bullet", 0) == 0 ? " --backend bullet"
                                                                               : "") +
                             " --out " + (d / "out").string());
    EXPECT_EQ(r.code, 2) << set << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << set << ": " << r.output;
    EXPECT_NE(r.output.find(blamed), std::string::npos) << set << ": " << r.output;
    // Nothing written, not even the scene and packing written before the backend started.
    EXPECT_FALSE(fs::exists(d / "out")) << set;
    fs::remove_all(d / "out");
  }
  // Tablets so heavy for their stiffness that one resting on the wall overlaps it past the
  // guard: no time step helps (the run failed at step 1 and suggested a dt that failed too).
  const Result heavy = drumsim("run " + scene + " --set material.tablet.density=1e12 --out " +
                               (d / "out").string());
  EXPECT_EQ(heavy.code, 2) << heavy.output;
  EXPECT_NE(heavy.output.find("command line (--set material.tablet.density): a tablet resting on "
                              "the wall would overlap it by"),
            std::string::npos)
      << heavy.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  // Tablets from a file: the message points at the file's sizes (it said "the tablets' size",
  // as if tablets.diameter had set them).
  write(d / "tiny.csv", "id,x,y,z,vx,vy,vz,wx,wy,wz,r\n0,0,-0.02,0,0,0,0,0,0,0,1e-300\n");
  const Result r = drumsim("run " + scene + " --set tablets.initial=" + (d / "tiny.csv").string() +
                           " --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("the tablets' sizes and speeds in tablets.initial (" +
                          (d / "tiny.csv").string() + ")"),
            std::string::npos)
      << r.output;
}

// compare runs seeds seed .. seed + K - 1: past 2^63 - 1 its scene.resolved.toml could not be
// read back (it was written and exited 0).
TEST(Cli, CompareSeedsPastTheLargestSeedAreRefused) {
  const fs::path d = scratch("seed_overflow");
  const Result r = drumsim("compare " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/yamane1995.toml --backends dem --seeds 3 --set "
                           "simulation.seed=9223372036854775807 --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("passes the largest seed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// Settings refused once the run is set up (a backend's, exit 2) leave an existing output
// directory exactly as it was, an earlier run's scene, packing and checkpoint included (they
// are written only after the setup accepted the run); a directory the run made goes again.
TEST(Cli, RefusedSettingsLeaveAnExistingOutputDirectoryAsItWas) {
  const fs::path d = scratch("refused_existing");
  const std::string scene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml";
  for (const char* f : {"mine.txt", "scene.resolved.toml", "initial.csv", "checkpoint.bin"})
    write(d / f, std::string("an earlier run's ") + f + "\n");
  for (const auto& [bad, reason] :
       {std::pair<std::string, std::string>{" --backend bullet --set backend.bullet.dt=1.0",
                                            "backend.bullet.dt = 1 s is too long"},
        {" --procs 2", "--procs, --export-only and --keep-dumps are for --backend liggghts"}}) {
    const Result r = drumsim("run " + scene + " --set tablets.fill=0.05" + bad + " --out " +
                             d.string());
    EXPECT_EQ(r.code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(reason), std::string::npos) << r.output;
    for (const char* f : {"mine.txt", "scene.resolved.toml", "initial.csv", "checkpoint.bin"}) {
      std::ifstream in(d / f);
      std::string line;
      std::getline(in, line);
      EXPECT_EQ(line, std::string("an earlier run's ") + f) << bad;
    }
  }
  const Result fresh = drumsim("run " + scene + " --set tablets.fill=0.05 --backend bullet --set " +
                               "backend.bullet.dt=1.0 --out " + (d / "new").string());
  EXPECT_EQ(fresh.code, 2) << fresh.output;
  EXPECT_FALSE(fs::exists(d / "new"));
  // The parents it had to make go too; and a directory reached through one of them (new/../old)
  // had existed: it was removed with everything in it.
  const std::string refused =
      " --set tablets.fill=0.05 --backend bullet --set backend.bullet.dt=1.0";
  const Result deep = drumsim("run " + scene + refused + " --out " + (d / "n1/n2/n3").string());
  EXPECT_EQ(deep.code, 2) << deep.output;
  EXPECT_FALSE(fs::exists(d / "n1"));
  const Result through = drumsim("run " + scene + refused + " --out " + (d / "n4/..").string());
  EXPECT_EQ(through.code, 2) << through.output;
  EXPECT_TRUE(fs::exists(d / "mine.txt"));
  EXPECT_FALSE(fs::exists(d / "n4"));
  fs::create_directories(d / "keep");
  write(d / "keep" / "mine.txt", "mine");
  const Result beside = drumsim("run " + scene + refused + " --out " + (d / "n5/../keep").string());
  EXPECT_EQ(beside.code, 2) << beside.output;
  EXPECT_TRUE(fs::exists(d / "keep" / "mine.txt"));
  EXPECT_FALSE(fs::exists(d / "n5"));
}

// Trace ids with no tablet (a sweep may vary the count, so not an error): reported in
// summary.json and, now, on stderr even with --quiet.
TEST(Cli, TraceIdsWithoutATabletAreWarnedAbout) {
  const fs::path d = scratch("trace_ids");
  const Result r = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/yamane1995.toml -q --set tablets.count=40 --set "
                           "simulation.settle=0.05 --set simulation.duration=0.02 --set "
                           "'analysis.alpha_trace_ids=[0,99999]' --out " + (d / "out").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: analysis.alpha_trace_ids [99999] name no tablet"),
            std::string::npos)
      << r.output;
}

// Empty statistics say why: a zone placed beyond an end wall (a "surface-normal" beam through
// z = 0.2 m never enters the drum, which ends at 0.03 m) sprays nobody; 40 tablets make no bed
// for the surface fit; 300 tablets for 0.1 s are sprayed, with no warning.
TEST(Cli, ARunThatSpraysNoTabletSaysWhy) {
  const fs::path d = scratch("never_sprayed");
  const std::string run = "run " + std::string(DRUMSIM_SOURCE_DIR) +
                          "/scenes/yamane1995.toml -q --set simulation.settle=0.05 --set "
                          "simulation.duration=0.1 --out ";
  const Result beyond = drumsim(run + (d / "beyond").string() +
                                " --set tablets.count=300 --set 'spray.center=[0, 0, 0.2]'");
  EXPECT_EQ(beyond.code, 0) << beyond.output;
  EXPECT_NE(beyond.output.find("warning: no tablet was ever sprayed in the analysed 0.1 s"),
            std::string::npos)
      << beyond.output;
  const Result few = drumsim(run + (d / "few").string() + " --set tablets.count=40");
  EXPECT_EQ(few.code, 0) << few.output;
  EXPECT_NE(few.output.find("warning: no spray zone in any of the 52 samples"),
            std::string::npos)
      << few.output;
  // No zone in any sample: the zone's axial extent is unknown (it reported the full diameter).
  {
    std::ifstream in(d / "few" / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    EXPECT_TRUE(s["axial_coverage"]["zone_axial_extent_m"].is_null()) << s["axial_coverage"];
    EXPECT_TRUE(s["axial_coverage"]["zone_fraction_of_length"].is_null()) << s["axial_coverage"];
  }
  // analyze of the same run says so too (it was silent); the trajectory's frames are coarser.
  const Result again = drumsim("analyze " + (d / "few" / "trajectory.csv").string() + " --scene " +
                               (d / "few" / "scene.resolved.toml").string() + " -q --out " +
                               (d / "few_again").string());
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("warning: no spray zone in any of the"), std::string::npos)
      << again.output;
  const Result bed = drumsim(run + (d / "bed").string() + " --set tablets.count=300");
  EXPECT_EQ(bed.code, 0) << bed.output;
  EXPECT_EQ(bed.output.find("warning"), std::string::npos) << bed.output;
}

// More threads than CPUs crawled (each step waited for preempted threads: 256 threads took
// minutes for a one-second run); they are capped at the CPUs this process may use, with a
// warning.
TEST(Cli, ThreadsBeyondTheCpusAreCapped) {
  cpu_set_t set;
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  const int cpus = CPU_COUNT(&set);
  if (cpus >= 256) GTEST_SKIP() << cpus << " CPUs: 256 threads are not too many here";
  const fs::path d = scratch("threads");
  const Result r = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/small_drum.toml -q --threads 256 --set simulation.settle=0.05 "
                           "--set simulation.duration=0.05 --out " + (d / "out").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: --threads 256 is more than the " + std::to_string(cpus) +
                          " CPUs this process may use; using " + std::to_string(cpus)),
            std::string::npos)
      << r.output;
}

// A relative tablets.initial is relative to its scene file, and scene.resolved.toml names it by
// its absolute path: that file (which --resume reads from the run directory) runs from
// anywhere. It used to keep the path relative to the working directory, so a resume of such a
// run always failed.
TEST(Cli, ARelativeInitialCsvSurvivesTheResolvedScene) {
  const fs::path d = scratch("relative_initial");
  const std::string quick = " -q --set simulation.settle=0.05 --set simulation.duration=0.02";
  ASSERT_EQ(drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml" + quick +
                    " --out " + (d / "packing").string())
                .code,
            0);
  fs::create_directories(d / "sub");
  fs::copy_file(d / "packing" / "initial.csv", d / "sub" / "init.csv");
  write(d / "sub" / "s.toml", "[drum]\ndiameter = 0.04\nlength = 0.04\n"
                              "[tablets]\ninitial = \"init.csv\"\n");
  const Result first = drumsim("run " + (d / "sub" / "s.toml").string() + quick + " --out " +
                               (d / "elsewhere" / "r1").string());
  ASSERT_EQ(first.code, 0) << first.output;
  {  // Given tablets do not settle: settle_at_rest is null, not false ("not at rest").
    std::ifstream in(d / "elsewhere" / "r1" / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    EXPECT_FALSE(s["settled"].get<bool>());
    EXPECT_TRUE(s["settle_at_rest"].is_null()) << s["settle_at_rest"];
  }
  const std::string resolved = read_text(d / "elsewhere" / "r1" / "scene.resolved.toml");
  EXPECT_NE(resolved.find("initial = \"" + fs::absolute(d / "sub" / "init.csv").string() + "\""),
            std::string::npos)
      << resolved;
  const Result again = drumsim("run " + (d / "elsewhere" / "r1" / "scene.resolved.toml").string() +
                               quick + " --out " + (d / "r2").string());
  EXPECT_EQ(again.code, 0) << again.output;
}

// What a backend refuses in the scene is found before the settling (30 s of it here), not
// after: Bullet's checkpoints and too short a Bullet step, LIGGGHTS' missing Tsuji tangential
// damping (also for --export-only), and for compare every backend's; and an --out that cannot
// be made. Exit 2, nothing written.
TEST(Cli, BackendRefusalsComeBeforeTheSettling) {
  const fs::path d = scratch("refuse_before_settling");
  const std::string scene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml";
  const std::string slow = " --set simulation.settle=30";
  const std::array<std::array<std::string, 2>, 4> cases = {{
      {"run " + scene + " --backend bullet --set output.checkpoint_interval=0.1",
       "key 'output.checkpoint_interval': the bullet backend cannot be checkpointed"},
      {"run " + scene + " --backend bullet --set backend.bullet.dt=1e-9",
       "backend.bullet.dt = 1e-09 s is too short"},
      {"run " + scene + " --backend liggghts --export-only --set "
                        "contact.tangential_damping='\"tsuji\"'",
       "contact.tangential_damping = \"tsuji\" has no LIGGGHTS equivalent"},
      {"compare " + scene + " --backends dem,bullet --set backend.bullet.dt=1e-9",
       "backend.bullet.dt = 1e-09 s is too short"},
  }};
  for (const auto& [command, expected] : cases) {
    const Result r = drumsim(command + slow + " --out " + (d / "out").string());
    EXPECT_EQ(r.code, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << command << ": " << r.output;
    EXPECT_EQ(r.output.find("settled in"), std::string::npos) << command << ": " << r.output;
    EXPECT_FALSE(fs::exists(d / "out")) << command;
  }
  // So is an --out that cannot be made.
  const Result r = drumsim("run " + scene + slow + " --out /proc/drumsim_cannot");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("/proc/drumsim_cannot: cannot create output directory"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("settled in"), std::string::npos) << r.output;
}

// A run writes its settled springs beside initial.csv; a run restarted from both files
// (tablets.initial, tablets.initial_contacts) repeats the first's trajectory digit for digit
// (initial.csv holds positions and velocities exactly; orientations, which no force depends
// on, start at identity), and writes the same springs; from initial.csv alone it does not.
TEST(Cli, ARestartWithTheSettledSpringsRepeatsTheRun) {
  const fs::path d = scratch("restart_contacts");
  const std::string run = "run " + std::string(DRUMSIM_SOURCE_DIR) + "/scenes/small_drum.toml" +
                          " -q --set simulation.settle=0.1 --set simulation.duration=0.1" +
                          " --set output.trajectory_interval=0.01";
  ASSERT_EQ(drumsim(run + " --out " + (d / "a").string()).code, 0);
  ASSERT_TRUE(fs::exists(d / "a" / "initial_contacts.csv"));
  const std::string from = " --set tablets.initial=" + (d / "a" / "initial.csv").string();
  const Result b = drumsim(run + from + " --set tablets.initial_contacts=" +
                           (d / "a" / "initial_contacts.csv").string() + " --out " +
                           (d / "b").string());
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_EQ(read_text(d / "a" / "trajectory.csv"), read_text(d / "b" / "trajectory.csv"));
  EXPECT_EQ(read_text(d / "a" / "initial_contacts.csv"),
            read_text(d / "b" / "initial_contacts.csv"));
  ASSERT_EQ(drumsim(run + from + " --out " + (d / "c").string()).code, 0);
  EXPECT_NE(read_text(d / "a" / "trajectory.csv"), read_text(d / "c" / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(d / "c" / "initial_contacts.csv"));
  // The springs are of a packing's tablets: without tablets.initial they are refused.
  const Result alone = drumsim(run + " --set tablets.initial_contacts=" +
                               (d / "a" / "initial_contacts.csv").string() + " --out " +
                               (d / "e").string());
  EXPECT_EQ(alone.code, 2);
  EXPECT_NE(alone.output.find("key 'tablets.initial_contacts': needs tablets.initial"),
            std::string::npos)
      << alone.output;
  // Springs of another packing (another seed: the same ids) are refused at the first contact
  // that does not touch, naming its line (they were accepted; 2026-12-17 walkthrough).
  ASSERT_EQ(drumsim(run + " --set simulation.seed=2 --out " + (d / "f").string()).code, 0);
  const Result other = drumsim(run + from + " --set tablets.initial_contacts=" +
                               (d / "f" / "initial_contacts.csv").string() + " --out " +
                               (d / "g").string());
  EXPECT_EQ(other.code, 2) << other.output;
  EXPECT_NE(other.output.find((d / "f" / "initial_contacts.csv").string() + ":"),
            std::string::npos)
      << other.output;
  EXPECT_NE(other.output.find("do not touch in tablets.initial"), std::string::npos)
      << other.output;
  EXPECT_NE(other.output.find("the springs are of another packing"), std::string::npos)
      << other.output;
  EXPECT_FALSE(fs::exists(d / "g"));
}

// --resume takes the backend from the checkpoint and the directory is the run's: --backend and
// --out were silently ignored (exit 0, the run resumed with dem in the old directory).
TEST(Cli, ResumeRefusesBackendAndOut) {
  for (const char* extra : {" --backend bullet", " --backend junk", " --out /tmp/elsewhere"}) {
    const Result r = drumsim(std::string("run --resume /tmp/no_such_run") + extra);
    EXPECT_EQ(r.code, 2) << extra << ": " << r.output;
    EXPECT_NE(r.output.find("remove --backend and --out"), std::string::npos) << r.output;
  }
  // A directory that is not there, or not a run's ("scene.resolved.toml: scene file not found").
  const Result none = drumsim("run --resume /tmp/no_such_run");
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_NE(none.output.find("/tmp/no_such_run: no such run directory to resume"),
            std::string::npos)
      << none.output;
  const fs::path d = scratch("not_a_run");
  const Result other = drumsim("run --resume " + d.string());
  EXPECT_EQ(other.code, 2) << other.output;
  EXPECT_NE(other.output.find("not a run's directory (it has no scene.resolved.toml)"),
            std::string::npos)
      << other.output;
}

// A new run into an earlier run's directory: the earlier outputs it does not write itself (here
// the trajectory, turned off) are removed, not left to describe another run; other files stay.
TEST(Cli, ARunIntoAnEarlierRunsDirectoryRemovesItsOutputs) {
  const fs::path d = scratch("rerun");
  const std::string run = "run " + std::string(DRUMSIM_SOURCE_DIR) +
                          "/scenes/small_drum.toml -q --set simulation.settle=0.05 "
                          "--set simulation.duration=0.05 --out " + (d / "out").string();
  ASSERT_EQ(drumsim(run).code, 0);
  ASSERT_TRUE(fs::exists(d / "out" / "trajectory.csv"));
  write(d / "out" / "notes.txt", "mine\n");
  // What analyze and render made of it, by their default names, describe it too.
  ASSERT_EQ(drumsim("analyze -q " + (d / "out" / "trajectory.csv").string() + " --scene " +
                    (d / "out" / "scene.resolved.toml").string())
                .code,
            0);
  ASSERT_TRUE(fs::exists(d / "out" / "analysis" / "summary.json"));
  fs::create_directories(d / "out" / "render_end");
  write(d / "out" / "render_end_coating_t0.05.png", "png\n");
  write(d / "out" / "renders.txt", "mine too\n");
  write(d / "out" / "render_notes.md", "mine as well\n");  // render_ but not render's name
  const Result again = drumsim(run + " --set output.trajectory_interval=0");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_FALSE(fs::exists(d / "out" / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(d / "out" / "analysis"));
  EXPECT_FALSE(fs::exists(d / "out" / "render_end"));
  EXPECT_FALSE(fs::exists(d / "out" / "render_end_coating_t0.05.png"));
  EXPECT_TRUE(fs::exists(d / "out" / "summary.json"));
  EXPECT_EQ(read_text(d / "out" / "notes.txt"), "mine\n");
  EXPECT_EQ(read_text(d / "out" / "renders.txt"), "mine too\n");
  EXPECT_EQ(read_text(d / "out" / "render_notes.md"), "mine as well\n");
}

// Standard output that cannot be written (a full disk) is an error, not exit 0.
TEST(Cli, AnUnwritableStandardOutputIsAnError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const fs::path err = scratch("full") / "err";
  for (const char* args : {" schema", " --version", " --help"}) {  // --version, --help: exit 0
    const int status = std::system(
        (std::string(DRUMSIM_BINARY) + args + " > /dev/full 2> " + err.string()).c_str());
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1) << args;
    EXPECT_NE(read_text(err).find("cannot write the output"), std::string::npos)
        << args << ": " << read_text(err);
  }
}

// The LIGGGHTS deck dumps at the greatest common divisor of the outputs' intervals in steps;
// on the small scene 0.002 s and 0.05 s are 22 and 553 steps, so it would dump every step:
// a warning says so and what to set. With the trajectory off there is one interval, no warning.
TEST(Cli, ALiggghtsDeckThatDumpsEveryStepIsWarnedAbout) {
  const fs::path d = scratch("dump_every");
  const std::string run = "run " + std::string(DRUMSIM_SOURCE_DIR) +
                          "/scenes/small_drum.toml -q --backend liggghts --export-only --set "
                          "simulation.settle=0.05 --set simulation.duration=0.1 --out ";
  const Result every = drumsim(run + (d / "every").string());
  EXPECT_EQ(every.code, 0) << every.output;
  EXPECT_NE(every.output.find("warning: the LIGGGHTS deck dumps every 1 steps, not every 22"),
            std::string::npos)
      << every.output;
  const Result one = drumsim(run + (d / "one").string() + " --set output.trajectory_interval=0");
  EXPECT_EQ(one.code, 0) << one.output;
  EXPECT_EQ(one.output.find("warning"), std::string::npos) << one.output;
}

TEST(Cli, HugeCountIsRefusedWithTheMemoryItNeeds) {
  const Result r = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/yamane1995.toml --set drum.diameter=3.0 --set drum.length=3.0 "
                           "--out /tmp/drumsim_cli_huge");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("MiB"), std::string::npos) << r.output;
  // A fill of ~4e9 tablets overflowed an int and read "the fill gives no tablets".
  const Result huge = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                              "/scenes/small_drum.toml --set drum.diameter=10 --set "
                              "drum.length=10 --out /tmp/drumsim_cli_huge");
  EXPECT_EQ(huge.code, 2) << huge.output;
  EXPECT_NE(huge.output.find("tablets: 4218750000 tablets requested"), std::string::npos)
      << huge.output;
}

// A big drum with few tablets: the fill scanned (and kept) every lattice site of the drum, 16 GB
// for a 10 m drum before bad_alloc. It keeps only the lowest sites now (a 2 m drum: ~1 s,
// ~0.1 GB; it took 40 s), and a scan past 2e8 sites is refused up front, naming the drum.
TEST(Cli, ABigDrumWithFewTabletsIsFilledOrRefusedQuickly) {
  const fs::path d = scratch("big_drum");
  const std::string run = "run " + std::string(DRUMSIM_SOURCE_DIR) +
                          "/scenes/small_drum.toml -q --set tablets.count=10 --set "
                          "simulation.settle=0.01 --set simulation.duration=0.01 ";
  const Result two = drumsim(run + "--set drum.diameter=2 --set drum.length=2 --out " +
                             (d / "two").string());
  EXPECT_EQ(two.code, 0) << two.output;
  const Result ten = drumsim(run + "--set drum.diameter=10 --set drum.length=10 --out " +
                             (d / "ten").string());
  EXPECT_EQ(ten.code, 2) << ten.output;
  EXPECT_NE(ten.output.find("command line (--set drum.diameter): drum: the random fill would "
                            "scan 1.2e+10 lattice sites"),
            std::string::npos)
      << ten.output;
}

TEST(Cli, BadOptionExitsTwo) {
  EXPECT_EQ(drumsim("run").code, 2);
  const Result threads = drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
                                 "/scenes/yamane1995.toml --threads 0");
  EXPECT_EQ(threads.code, 2);
  EXPECT_NE(threads.output.find("--threads: Value 0 not in range 1 to 256"), std::string::npos)
      << threads.output;
  EXPECT_EQ(drumsim("frobnicate").code, 2);
  EXPECT_NE(drumsim("frobnicate").output.find("unknown command 'frobnicate' (commands: run,"),
            std::string::npos);
  // An empty --out silently meant the default directory; --dt nan got past the option check.
  EXPECT_NE(drumsim("run x.toml --out ''").output.find("--out: must not be empty"),
            std::string::npos);
  for (const char* dt : {"nan", "inf", "0", "-1"})
    EXPECT_NE(drumsim(std::string("analyze x.csv --dt ") + dt)
                  .output.find("--dt: expected a finite number > 0"),
              std::string::npos)
        << dt;
  // Repeated or empty choices (the last --set won; dem,dem and "dem," ran; walls ignored).
  EXPECT_NE(drumsim("run x.toml --set drum.rpm=10 --set drum.rpm=20")
                .output.find("command line (--set drum.rpm): given twice"),
            std::string::npos);
  EXPECT_NE(drumsim("compare x.toml --backends dem,dem").output.find("'dem' given twice"),
            std::string::npos);
  EXPECT_NE(drumsim("compare x.toml --backends dem,").output.find("an empty name"),
            std::string::npos);
  EXPECT_NE(drumsim("run x.toml --backend bullet --liggghts-walls mesh")
                .output.find("--liggghts-walls is for --backend liggghts"),
            std::string::npos);
  // An unknown backend, or LIGGGHTS without its program, is refused before the bed settles
  // (it was found after settling; 3.2 M tablet-steps for the default scene), writing nothing.
  const fs::path d = scratch("badbackend");
  const std::string scene = std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml";
  const Result foo = drumsim("run " + scene + " --backend foo --out " + (d / "o").string());
  EXPECT_EQ(foo.code, 2) << foo.output;
  EXPECT_NE(foo.output.find("--backend foo: not built into this drumsim (its backends: dem"),
            std::string::npos)
      << foo.output;
  EXPECT_EQ(foo.output.find("settled"), std::string::npos) << foo.output;
  const Result lig = drumsim::test::run_drumsim(
      "run " + scene + " --backend liggghts --out " + (d / "o").string(),
      "DRUMSIM_LIGGGHTS=/nonexistent/liggghts");
  EXPECT_EQ(lig.code, 2) << lig.output;
  EXPECT_NE(lig.output.find("DRUMSIM_LIGGGHTS=/nonexistent/liggghts is not an executable"),
            std::string::npos)
      << lig.output;
  EXPECT_EQ(lig.output.find("settled"), std::string::npos) << lig.output;
  EXPECT_FALSE(fs::exists(d / "o"));
}

// A run ends with its statistics on stderr (a user read only "wrote summary.json"), the same
// numbers as the summary's; --quiet keeps it quiet.
TEST(Cli, ARunPrintsItsResults) {
  const fs::path d = scratch("results");
  const std::string args = "run " + std::string(DRUMSIM_SOURCE_DIR) +
                           "/scenes/small_drum.toml --set simulation.settle=0.2 "
                           "--set simulation.duration=1.0 --out ";
  const Result r = drumsim(args + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(d / "out" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  auto g = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return std::string(text);
  };
  for (const std::string& line :
       {"surface time T_s      " + g(s["surface_time_mean_s"]) + " s per tablet (mean), sigma " +
            g(s["surface_time_std_s"]) + " s over tablets, CoV " + g(s["cov"]),
        "never sprayed         " + g(100 * s["fraction_never_sprayed"].get<double>()) + " %",
        "repose angle          " + g(s["repose_angle_deg"]) + " deg"})
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  const Result quiet = drumsim(args + (d / "quiet").string() + " --quiet");
  ASSERT_EQ(quiet.code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("surface time"), std::string::npos) << quiet.output;
}

TEST(Cli, ShortRunWritesEveryOutput) {
  const fs::path d = scratch("ok");
  const Result r =
      drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) +
              "/scenes/yamane1995.toml --quiet --set tablets.count=60 --set simulation.settle=0.1 "
              "--set simulation.duration=0.1 --out " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"summary.json", "scene.resolved.toml", "trajectory.csv", "initial.csv"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  std::ifstream in(d / "out" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  for (const char* k : {"backend", "n_tablets", "dt_s", "steps", "simulated_s", "wall_s",
                        "particle_steps_per_s", "settled_fill_fraction", "max_overlap_ratio"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["n_tablets"], 60);
  EXPECT_GT(s["steps"].get<int>(), 100);
  // The build that made it, as `drumsim --version` prints it.
  const Result version = drumsim("--version");
  ASSERT_EQ(version.code, 0) << version.output;
  const std::string v = s["drumsim_version"].get<std::string>();
  EXPECT_EQ(version.output, "drumsim " + v + "\n");
  EXPECT_TRUE(std::regex_match(v, std::regex(R"(\d+\.\d+\.\d+ \((git [0-9a-f]{12}(\+dirty)?|no git)\))")))
      << v;
  // The resolved scene is itself a valid scene, with the run's settings (the text round trip
  // is IoScene's).
  const drumsim::Scene resolved = drumsim::load_scene((d / "out" / "scene.resolved.toml").string());
  EXPECT_EQ(resolved.tablets.count, 60);
  EXPECT_EQ(resolved.simulation.duration, 0.1);
  // No temporaries left behind.
  for (const auto& e : fs::directory_iterator(d / "out"))
    EXPECT_EQ(e.path().extension(), e.path().extension() == ".tmp" ? ".none" : e.path().extension());
}

}  // namespace
