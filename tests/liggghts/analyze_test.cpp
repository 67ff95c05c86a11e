// The cluster workflow end to end: `drumsim run --backend liggghts --keep-dumps` on a short,
// half-length drum (~450 tablets, 2 s), then `drumsim analyze` of LIGGGHTS' own dump files, as a
// user would after running the exported deck elsewhere. The run's observers saw exactly those
// frames, so the offline statistics equal the online ones bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "liggghts_test_util.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;

nlohmann::json load_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

bool is_timing(const std::string& key) {
  return key == "analysis_wall_s" || key == "analysis_cpu_s" || key == "analysis_ms_per_sample";
}

TEST(LiggghtsAnalyze, StatisticsFromTheDumpsEqualTheRunsOwn) {
  DRUMSIM_REQUIRE_LIGGGHTS();
  test::TempDir dir("analyze");
  const fs::path run = dir.path / "run";
  const std::string sets =
      " --set drum.length=0.03 --set simulation.duration=2 --set output.sample_interval=0.01"
      " --set output.trajectory_interval=0.01";
  const std::string bin = DRUMSIM_BINARY;
  ASSERT_EQ(std::system((bin + " run " + DRUMSIM_SOURCE_DIR + "/scenes/yamane1995.toml -q" +
                         sets + " --backend liggghts --keep-dumps --out " + run.string() +
                         " 2> " + (dir.path / "run.err").string())
                            .c_str()),
            0);
  const nlohmann::json on = load_json(run / "summary.json");
  const double dt = on["dt_s"];

  // One multi-frame dump, as `cat post/dump.*.liggghts` makes it, of the frames the analysis
  // sampled (every sample_interval, and the run's last step, which the analysis samples too
  // when the interval does not divide the run).
  const long long every = std::llround(0.01 / dt), last = on["steps"].get<long long>();
  std::map<long long, fs::path> frames;
  for (const auto& e : fs::directory_iterator(run / "liggghts" / "post")) {
    const std::string name = e.path().filename().string();  // dump.<step>.liggghts
    const long long step = std::stoll(name.substr(5, name.size() - 5 - 9));
    if (step % every == 0 || step == last) frames[step] = e.path();
  }
  ASSERT_EQ(static_cast<long long>(frames.size()), on["analysis_samples"].get<long long>());
  const fs::path dump = dir.path / "dump.liggghts";
  {
    std::ofstream out(dump);
    for (const auto& [step, path] : frames) out << std::ifstream(path).rdbuf();
  }
  char dt_arg[64];
  std::snprintf(dt_arg, sizeof dt_arg, " --dt %.17g", dt);
  const fs::path off_dir = dir.path / "offline";
  ASSERT_EQ(std::system((bin + " analyze " + dump.string() + " --scene " +
                         (run / "scene.resolved.toml").string() + dt_arg + " -q --out " +
                         off_dir.string() + " 2> " + (dir.path / "analyze.err").string())
                            .c_str()),
            0);
  const nlohmann::json off = load_json(off_dir / "summary.json");
  int compared = 0;
  for (auto it = off.begin(); it != off.end(); ++it) {
    if (!on.contains(it.key()) || is_timing(it.key()) || it.key() == "scene") continue;
    if (it.key() == "alpha_trace_ids") {  // the same tablets, in the dump's ids: tablet id + 1
      ASSERT_EQ(it.value().size(), on[it.key()].size());
      for (std::size_t k = 0; k < it.value().size(); ++k)
        EXPECT_EQ(it.value()[k].get<int>(), on[it.key()][k].get<int>() + 1) << k;
      continue;
    }
    EXPECT_EQ(on[it.key()], it.value()) << it.key();
    ++compared;
  }
  EXPECT_GT(compared, 30);
  EXPECT_GT(on["repose_angle_deg"].get<double>(), 10.0);
}

}  // namespace
}  // namespace drumsim
