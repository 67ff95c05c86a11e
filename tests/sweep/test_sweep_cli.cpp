// `drumsim sweep` end to end on a tiny study (2 x 2 grid, a few dozen tablets in a short drum,
// a fraction of a second of rotation): results, plots, interrupt and resume, missing matplotlib.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "common/files.h"
#include "common/run_cli.h"

using drumsim::test::read_text;

extern char** environ;

namespace {

namespace fs = std::filesystem;

using Result = drumsim::test::CliResult;
Result drumsim(const std::string& args, const std::string& env = "") {
  return drumsim::test::run_drumsim(args, env);
}

// A fresh directory with the tiny study: 50 and 150 rpm x 40 and 60 tablets of 4 mm in a
// 12 mm long drum, settled for 0.2 s, rotated for `duration` s; `backends` as in study.backends.
fs::path tiny_study(const std::string& name, double duration,
                    const std::string& backends = "\"dem\"") {
  const fs::path d = fs::temp_directory_path() / ("drumsim_sweep_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "tiny.toml") << "[study]\nscene = \"" << DRUMSIM_SOURCE_DIR
                                 << "/scenes/yamane1995.toml\"\nbackends = [" << backends << "]\n"
                                 << "[set]\noutput.trajectory_interval = 0.0\n"
                                 << "simulation.duration = " << duration << "\n"
                                 << "simulation.settle = 0.2\ndrum.length = 0.012\n" << R"(
[[series]]
name = "loading"
title = "tiny"
[[series.vary]]
key = "drum.rpm"
values = [50.0, 150.0]
[[series.vary]]
key = "tablets.count"
values = [40, 60]
)";
  return d;
}

// results.csv as rows of column -> value (no quoted commas in this study).
std::vector<std::map<std::string, std::string>> read_results(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
    if (!s.empty() && s.back() == ',') v.emplace_back();
    return v;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

std::vector<fs::path> run_dirs(const fs::path& out) {
  std::vector<fs::path> dirs;
  for (const auto& c : fs::directory_iterator(out / "runs"))
    for (const auto& r : fs::directory_iterator(c.path())) dirs.push_back(r.path());
  return dirs;
}

// The plots a study with one two-axis series named "loading" must produce.
void expect_every_plot(const fs::path& out) {
  for (const char* f : {"alpha_trace.png", "ts_loading.png", "sigma_loading.png", "tc_loading.png",
                        "repose_loading.png", "cov_loading.png"})
    EXPECT_GT(fs::exists(out / "plots" / f) ? fs::file_size(out / "plots" / f) : 0u, 1000u) << f;
  EXPECT_NE(read_text(out / "trends.md").find("T_c falls as rotation speed rises"),
            std::string::npos);
}

TEST(Sweep, TinyStudyRunsEndToEndWithResultsAndEveryPlot) {
  const fs::path d = tiny_study("e2e", 0.3);
  const Result r = drumsim("sweep " + (d / "tiny.toml").string() + " --jobs 2 --out " +
                           (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rows = read_results(d / "out/results.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("status"), "done");
    EXPECT_EQ(row.at("backend"), "dem");
    EXPECT_FALSE(row.at("state_hash").empty());  // a summary field
    EXPECT_EQ(row.at("n_tablets"), row.at("tablets.count"));
  }
  EXPECT_TRUE(fs::exists(d / "out/study.json"));
  expect_every_plot(d / "out");

  // A sweep run is the same as `drumsim run` of its scene (shared settled packing included).
  const fs::path one = d / "out/runs/rpm150-count60/dem-seed1";
  const Result single = drumsim("run " + (one / "scene.resolved.toml").string() + " -q --out " +
                                (d / "single").string());
  ASSERT_EQ(single.code, 0) << single.output;
  EXPECT_EQ(nlohmann::json::parse(read_text(one / "summary.json"))["state_hash"],
            nlohmann::json::parse(read_text(d / "single/summary.json"))["state_hash"]);

  // Redrawing the plots of the directory; a second sweep finds everything done.
  fs::remove_all(d / "out/plots");
  const Result redraw = drumsim("sweep --plots-only " + (d / "out").string());
  ASSERT_EQ(redraw.code, 0) << redraw.output;
  expect_every_plot(d / "out");
  const Result again = drumsim("sweep " + (d / "tiny.toml").string() + " --out " +
                               (d / "out").string() + " --no-plots");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("4 of 4 runs done (0 now, 0 resumed, 4 from before)"),
            std::string::npos)
      << again.output;
  // A changed study does not reuse the old results, and --list says so first (it listed them
  // as done; 2026-12-17 walkthrough).
  const Result listed = drumsim("sweep " + (d / "tiny.toml").string() + " --out " +
                                (d / "out").string() + " --set simulation.duration=0.2 --list");
  ASSERT_EQ(listed.code, 0) << listed.output;
  EXPECT_EQ(listed.output.find("  done\n"), std::string::npos) << listed.output;
  EXPECT_NE(listed.output.find("done, but not this run"), std::string::npos) << listed.output;
  EXPECT_NE(listed.output.find("4 run directories in " + (d / "out").string() +
                               " hold another scene or backend"),
            std::string::npos)
      << listed.output;
  const Result changed = drumsim("sweep " + (d / "tiny.toml").string() + " --out " +
                                 (d / "out").string() + " --set simulation.duration=0.2");
  EXPECT_EQ(changed.code, 2) << changed.output;
  EXPECT_NE(changed.output.find("was run with another scene"), std::string::npos);
}

TEST(Sweep, ResumesAfterInterruptWithoutRedoingFinishedRuns) {
  const fs::path d = tiny_study("resume", 0.6);
  const fs::path out = d / "out";
  const std::string study = (d / "tiny.toml").string(), out_s = out.string();
  std::vector<std::string> args = {DRUMSIM_BINARY, "sweep", study, "--jobs", "1", "--out", out_s,
                                   "--no-plots", "--quiet"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);

  // Interrupt as soon as the first run is done.
  auto done_runs = [&]() {
    int n = 0;
    if (fs::exists(out / "runs"))
      for (const auto& r : run_dirs(out)) n += fs::exists(r / "summary.json");
    return n;
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (done_runs() == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(90))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  // Preferably while the next run rotates (it has written its scene), so that it checkpoints.
  auto started_runs = [&]() {
    int n = 0;
    for (const auto& r : run_dirs(out)) n += fs::exists(r / "scene.resolved.toml");
    return n;
  };
  const auto t1 = std::chrono::steady_clock::now();
  while (started_runs() < 2 && std::chrono::steady_clock::now() - t1 < std::chrono::seconds(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);

  // Some runs done, not all; results.csv already lists them.
  std::map<fs::path, std::string> finished;
  std::vector<fs::path> checkpointed;
  for (const auto& r : run_dirs(out)) {
    if (fs::exists(r / "summary.json")) finished[r] = read_text(r / "summary.json");
    if (fs::exists(r / "checkpoint.bin")) checkpointed.push_back(r);
  }
  ASSERT_GE(finished.size(), 1u);
  ASSERT_LT(finished.size(), 4u);
  int done_rows = 0;
  for (const auto& row : read_results(out / "results.csv")) done_rows += row.at("status") == "done";
  EXPECT_EQ(done_rows, static_cast<int>(finished.size()));

  // The second sweep does only what is left; finished runs are untouched.
  const Result r = drumsim("sweep " + study + " --jobs 2 --out " + out_s);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(std::to_string(finished.size()) + " from before"), std::string::npos)
      << r.output;
  for (const auto& [dir, text] : finished) EXPECT_EQ(read_text(dir / "summary.json"), text) << dir;
  for (const auto& dir : checkpointed)
    EXPECT_TRUE(nlohmann::json::parse(read_text(dir / "summary.json"))["resumed"].get<bool>())
        << dir;
  const auto rows = read_results(out / "results.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) EXPECT_EQ(row.at("status"), "done");
  expect_every_plot(out);
}

TEST(Sweep, WithoutMatplotlibSaysSoAndStillWritesResults) {
  const fs::path d = tiny_study("nompl", 0.1);
  const Result r = drumsim("sweep " + (d / "tiny.toml").string() + " --jobs 2 --out " +
                               (d / "out").string(),
                           "DRUMSIM_PYTHON=/nonexistent/python3");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: plots skipped: /nonexistent/python3 not found"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(read_results(d / "out/results.csv").size(), 4u);
  EXPECT_FALSE(fs::exists(d / "out/plots"));
  const Result only = drumsim("sweep --plots-only " + (d / "out").string(),
                              "DRUMSIM_PYTHON=/nonexistent/python3");
  EXPECT_EQ(only.code, 1) << only.output;
}

// A study backend this machine cannot run (here: no liggghts executable) is skipped with a
// warning and recorded in study.json, and the rest runs (it failed every such run, exit 1);
// asked for explicitly with --backend, it is an error.
TEST(Sweep, SkipsABackendWhoseProgramIsMissing) {
  const fs::path d = tiny_study("noliggghts", 0.05, "\"dem\", \"liggghts\"");
  const std::string env = "DRUMSIM_LIGGGHTS=/nonexistent/liggghts";
  const Result r =
      drumsim("sweep " + (d / "tiny.toml").string() + " -q --no-plots --out " + (d / "out").string(),
              env);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: skipping backend 'liggghts': DRUMSIM_LIGGGHTS=/nonexistent/"
                          "liggghts is not an executable"),
            std::string::npos)
      << r.output;
  const auto rows = read_results(d / "out/results.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) EXPECT_EQ(row.at("backend"), "dem");
  const auto study = nlohmann::json::parse(read_text(d / "out/study.json"));
  ASSERT_TRUE(study["skipped_backends"].contains("liggghts")) << study.dump();
  EXPECT_NE(study["skipped_backends"]["liggghts"].get<std::string>().find("apt-get install liggghts"),
            std::string::npos);
  const Result asked = drumsim("sweep " + (d / "tiny.toml").string() +
                                   " -q --no-plots --backend liggghts --out " + (d / "out2").string(),
                               env);
  EXPECT_EQ(asked.code, 2) << asked.output;
  EXPECT_NE(asked.output.find("--backend liggghts: DRUMSIM_LIGGGHTS="), std::string::npos)
      << asked.output;
  EXPECT_FALSE(fs::exists(d / "out2"));
}

// --list prints the runs in the order the sweep starts them: the most work first (the 60-tablet
// cases, same steps), study order among equals; it printed study order (rpm50-count40 first).
TEST(Sweep, ListPrintsTheRunsInTheOrderTheyStart) {
  const fs::path d = tiny_study("list", 0.05);
  const Result r = drumsim("sweep " + (d / "tiny.toml").string() + " --list --out " +
                           (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<std::string> cases;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("rpm", 0) == 0) cases.push_back(line.substr(0, line.find(' ')));
  EXPECT_EQ(cases, (std::vector<std::string>{"rpm50-count60", "rpm150-count60", "rpm50-count40",
                                             "rpm150-count40"}))
      << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_EQ(r.output.find("Bullet steps at its own"), std::string::npos) << r.output;
  // With Bullet runs the listed steps are said to be the DEM's (they read as Bullet's own).
  const fs::path b = tiny_study("list_bullet", 0.05, "\"dem\", \"bullet\"");
  const Result both = drumsim("sweep " + (b / "tiny.toml").string() + " --list");
  ASSERT_EQ(both.code, 0) << both.output;
  EXPECT_NE(both.output.find("steps and work are at the DEM kernel's dt for every backend"),
            std::string::npos)
      << both.output;
}

// trends.md on runs in which no tablet was sprayed (T_s = 0 all along a sequence): "no data",
// not "does not hold", and no "+nan %" (plot_study.py's verdict and describe, run directly).
TEST(Sweep, TrendsOfRunsThatSprayedNobodyAreNoData) {
  const std::string script =
      "import importlib.util as u\n"
      "s = u.spec_from_file_location('p', '" + std::string(DRUMSIM_SOURCE_DIR) +
      "/tools/plot_study.py')\n"
      "m = u.module_from_spec(s); s.loader.exec_module(m)\n"
      "assert m.verdict([('a', '', [(1, 0.0), (2, 0.0)])], 1)[0] == 'no data'\n"
      "assert m.verdict([('a', '', [(1, 0.1), (2, 0.2)])], 1)[0] == 'holds'\n"
      "assert 'nan' not in m.describe([(1, 0.0), (2, 0.0)], 'surface_time_mean_s')\n"
      "print('ok')\n";
  const fs::path d = fs::temp_directory_path() / "drumsim_trends_zero.py";
  std::ofstream(d) << script;
  FILE* p = popen(("/usr/bin/python3 " + d.string() + " 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  std::array<char, 512> buf;
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  EXPECT_EQ(pclose(p), 0) << out;
  EXPECT_EQ(out, "ok\n");
}

// --out into another study's sweep (it rewrote study.json and results.csv, exit 0), or into a
// run's directory, is refused; the same study again reuses its runs.
TEST(Sweep, AnotherStudysDirectoryIsRefused) {
  const fs::path d = tiny_study("otherstudy", 0.05);
  fs::copy_file(d / "tiny.toml", d / "other.toml");
  const std::string out = (d / "out").string();
  ASSERT_EQ(drumsim("sweep " + (d / "tiny.toml").string() + " -q --no-plots --out " + out).code, 0);
  const std::string before = read_text(d / "out" / "study.json");
  const Result other = drumsim("sweep " + (d / "other.toml").string() + " -q --no-plots --out " + out);
  EXPECT_EQ(other.code, 2) << other.output;
  EXPECT_NE(other.output.find("holds the sweep of study 'tiny', not of 'other'"), std::string::npos)
      << other.output;
  EXPECT_EQ(read_text(d / "out" / "study.json"), before);
  EXPECT_EQ(drumsim("sweep " + (d / "tiny.toml").string() + " -q --no-plots --out " + out).code, 0);
  fs::create_directories(d / "run");
  std::ofstream(d / "run" / "scene.resolved.toml") << "";
  const Result run = drumsim("sweep " + (d / "tiny.toml").string() + " -q --no-plots --out " +
                             (d / "run").string());
  EXPECT_EQ(run.code, 2) << run.output;
  EXPECT_NE(run.output.find("a run's directory"), std::string::npos) << run.output;
}

// A run's checkpoint that cannot be resumed (damaged, or of a changed study) is dropped and the
// run starts over: that is a warning, also with --quiet (it was silent with -q).
TEST(Sweep, ADroppedCheckpointIsWarnedAboutEvenQuietly) {
  const fs::path d = tiny_study("dropped", 0.05);
  const fs::path run = d / "out" / "runs" / "rpm50-count40" / "dem-seed1";
  fs::create_directories(run);
  std::ofstream(run / "checkpoint.bin") << "not a checkpoint";
  const Result r = drumsim("sweep " + (d / "tiny.toml").string() + " -q --no-plots --out " +
                           (d / "out").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("drumsim sweep: warning: runs/rpm50-count40/dem-seed1: checkpoint not "
                          "usable, starting over"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(run / "summary.json"));
}

// A finished run of an earlier sweep whose scene differs only in analysis.alpha_trace_ids (the
// default was [0, 1, 2] until 2026-12-17) is this run, done: it aborted the sweep as "another
// scene" (and dropped checkpoints). A real change of the scene still is another run.
TEST(Sweep, AnEarlierRunWithOtherTraceIdsIsDone) {
  const fs::path d = tiny_study("traceids", 0.05);
  const std::string sweep =
      "sweep " + (d / "tiny.toml").string() + " -q --no-plots --out " + (d / "out").string();
  ASSERT_EQ(drumsim(sweep).code, 0);
  const fs::path run = d / "out" / "runs" / "rpm50-count40" / "dem-seed1";
  std::string scene = read_text(run / "scene.resolved.toml");
  const std::size_t at = scene.find("alpha_trace_ids = []");
  ASSERT_NE(at, std::string::npos) << scene;
  scene.replace(at, 20, "alpha_trace_ids = [0, 1, 2]");
  std::ofstream(run / "scene.resolved.toml") << scene;
  const std::string before = read_text(run / "summary.json");
  const Result again = drumsim(sweep);
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(read_text(run / "summary.json"), before);  // not run again
  scene.replace(scene.find("rpm = 50.0"), 10, "rpm = 51.0");
  std::ofstream(run / "scene.resolved.toml") << scene;
  const Result other = drumsim(sweep);
  EXPECT_EQ(other.code, 2) << other.output;
  EXPECT_NE(other.output.find("was run with another scene or backend"), std::string::npos)
      << other.output;
}

// --plots-only on a damaged sweep directory: an input error naming the file, not a traceback
// from plot_study.py (exit 1).
TEST(Sweep, PlotsOnlyOnDamagedFilesNamesTheFile) {
  const fs::path d = fs::temp_directory_path() / "drumsim_sweep_damaged";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "results.csv") << "case,series,backend,seed,status,dir,error\n";
  const std::array<std::array<const char*, 2>, 3> cases = {{
      {"garbage", "study.json: not a JSON object"},
      {"{\"series\": 5}", "study.json: no \"series\" array"},
      {"{\"series\": [{\"title\": \"x\"}]}", "study.json: a series without a \"name\""},
  }};
  for (const auto& [json, expected] : cases) {
    std::ofstream(d / "study.json") << json;
    const Result r = drumsim("sweep --plots-only " + d.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
  }
  std::ofstream(d / "study.json") << "{\"series\": []}";
  std::ofstream(d / "results.csv") << "\x89PNG\r\n";
  const Result r = drumsim("sweep --plots-only " + d.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("results.csv: line 1: not the results header"), std::string::npos)
      << r.output;
  // What the script itself finds, also with -q (a traceback, or plots drawn from a cut-off
  // row, before): a row cut short or with extra fields, a study.json without its name, a file
  // where plots/ goes.
  const std::string header = "case,series,backend,seed,status,dir,error\n";
  const std::string study = "{\"name\": \"s\", \"seeds\": [1], \"backends\": [\"dem\"], "
                            "\"series\": []}";
  struct Damage {
    std::string study, results, expect;
  };
  const Damage damages[] = {
      {study, header + "a,b,dem,1,done\n", "results.csv: line 2: 5 fields where the header has 7"},
      {study, header + "a,b,dem,1,done,d,,x\n", "results.csv: line 2: 8 fields where the header has 7"},
      {"{\"series\": []}", header, "is not as drumsim sweep writes it: no field 'name'"},
  };
  for (const Damage& x : damages) {
    std::ofstream(d / "study.json") << x.study;
    std::ofstream(d / "results.csv") << x.results;
    const Result bad = drumsim("sweep -q --plots-only " + d.string());
    EXPECT_EQ(bad.code, 2) << bad.output;
    EXPECT_NE(bad.output.find(x.expect), std::string::npos) << bad.output;
    EXPECT_EQ(bad.output.find("Traceback"), std::string::npos) << bad.output;
  }
  // Directories where files belong, and a header cut off (was: plots of nothing, exit 0); each
  // was an internal error or a Python traceback (2026-12-17 audit).
  std::ofstream(d / "study.json") << study;
  std::ofstream(d / "results.csv") << "case,series,backend,seed,status,dir,error,surface_ti";
  const Result cut = drumsim("sweep -q --plots-only " + d.string());
  EXPECT_EQ(cut.code, 2) << cut.output;
  EXPECT_NE(cut.output.find("results.csv: line 1: the file ends in its header line"),
            std::string::npos)
      << cut.output;
  std::ofstream(d / "results.csv") << header;
  fs::create_directory(d / "trends.md");
  const Result trends = drumsim("sweep -q --plots-only " + d.string());
  EXPECT_EQ(trends.code, 2) << trends.output;
  EXPECT_NE(trends.output.find("trends.md: is a directory"), std::string::npos) << trends.output;
  fs::remove(d / "trends.md");
  fs::remove(d / "study.json");
  fs::create_directory(d / "study.json");
  const Result dir = drumsim("sweep -q --plots-only " + d.string());
  EXPECT_EQ(dir.code, 2) << dir.output;
  EXPECT_NE(dir.output.find("study.json: is a directory"), std::string::npos) << dir.output;
  fs::remove(d / "study.json");
  std::ofstream(d / "study.json") << study;
  fs::remove_all(d / "plots");
  std::ofstream(d / "plots") << "a file";
  const Result file = drumsim("sweep -q --plots-only " + d.string());
  EXPECT_EQ(file.code, 2) << file.output;
  EXPECT_NE(file.output.find("plots: exists and is not a directory"), std::string::npos)
      << file.output;
}

TEST(Sweep, BadStudyExitsTwoAndWritesNothing) {
  const fs::path d = tiny_study("bad", 0.1);
  std::ofstream(d / "bad.toml") << "[study]\nscene = \"" << DRUMSIM_SOURCE_DIR
                                << "/scenes/yamane1995.toml\"\n[[series]]\nname = \"x\"\n"
                                << "[[series.vary]]\nkey = \"drum.rpm\"\nvalues = [\"fast\"]\n";
  const Result r = drumsim("sweep " + (d / "bad.toml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.toml:7: series 'x': key 'drum.rpm': expected a number"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  // --list with --plots-only was ignored (it redrew); they exclude each other.
  const Result both = drumsim("sweep --plots-only " + d.string() + " --list");
  EXPECT_EQ(both.code, 2) << both.output;
  EXPECT_NE(both.output.find("--plots-only excludes --list"), std::string::npos) << both.output;
}

}  // namespace
