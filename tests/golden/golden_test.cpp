// Golden statistics: the default scene's whole job (settle, 10 s of rotation, analysis), as the
// README's quick start runs it (seed 1), against tests/golden/yamane1995.json. Each statistic
// there is the mean over seeds 1-6 of the build that wrote the file, with a tolerance of 5.5
// sample standard deviations over those seeds: a prediction bound for one more seed (t with 5
// degrees of freedom, times sqrt(1 + 1/6)) that holds for all seven statistics together about
// 99 % of the time (4 sds failed one of the seven ~5-9 % of the time after a bit-level change;
// 2026-12-17 review). A change of the physics or the analysis that moves a statistic by more than
// the seed-to-seed noise fails here; a bit-level change, which reshuffles the chaotic
// trajectories, should not.
//
// Regenerate only on purpose, and review the diff: DRUMSIM_UPDATE_GOLDEN=1 ctest -R Golden
// runs seeds 1-6 (about 1.5 min) and rewrites the file's values and tolerances.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/run_cli.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kSds = 5.5;  // the tolerance in sample standard deviations over the seeds

json read_json(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

// The summary of the golden scene's run with `seed`.
json run_seed(const json& golden, int seed) {
  const fs::path out = fs::temp_directory_path() / ("drumsim_golden_seed" + std::to_string(seed) +
                                                    "_" + std::to_string(getpid()));
  fs::remove_all(out);
  const auto r = test::run_drumsim("run " + std::string(DRUMSIM_SOURCE_DIR) + "/" +
                                   golden["scene"].get<std::string>() + " --quiet --set " +
                                   "simulation.seed=" + std::to_string(seed) + " --out " +
                                   out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  const json summary = r.code == 0 ? read_json(out / "summary.json") : json::object();
  fs::remove_all(out);
  return summary;
}

// Rounded up to two significant digits.
double round_up(double x) {
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - 1);
  return std::ceil(x / unit) * unit;
}

void regenerate(json& golden, const fs::path& path) {
  constexpr int kSeeds = 6;
  std::vector<json> runs;
  for (int seed = 1; seed <= kSeeds; ++seed) runs.push_back(run_seed(golden, seed));
  for (auto& [key, entry] : golden["values"].items()) {
    double sum = 0, sum2 = 0;
    for (const json& s : runs) sum += s[key].get<double>();
    const double mean = sum / kSeeds;
    for (const json& s : runs) sum2 += std::pow(s[key].get<double>() - mean, 2);
    const double sd = std::sqrt(sum2 / (kSeeds - 1));
    std::printf("%-26s %.6g -> %.6g (sd %.3g)\n", key.c_str(), entry["value"].get<double>(),
                mean, sd);
    entry = {{"value", mean}, {"tolerance", round_up(kSds * sd)}, {"seed_sd", sd}};
  }
  golden["n_tablets"] = runs[0]["n_tablets"];
  golden["steps"] = runs[0]["steps"];
  golden["measured"] = "seeds 1-" + std::to_string(kSeeds) + " with drumsim " +
                       runs[0]["drumsim_version"].get<std::string>();
  std::ofstream(path) << golden.dump(2) << "\n";
  std::printf("wrote %s: review its diff\n", path.c_str());
}

TEST(Golden, DefaultSceneStatisticsStayWithinTheSeedSpread) {
  const fs::path path = fs::path(DRUMSIM_SOURCE_DIR) / "tests/golden/yamane1995.json";
  json golden = read_json(path);
  if (std::getenv("DRUMSIM_UPDATE_GOLDEN")) return regenerate(golden, path);
  const json summary = run_seed(golden, 1);
  ASSERT_FALSE(summary.empty());
  EXPECT_EQ(summary["n_tablets"], golden["n_tablets"]);
  EXPECT_EQ(summary["steps"], golden["steps"]);
  for (const auto& [key, entry] : golden["values"].items()) {
    ASSERT_TRUE(summary.contains(key)) << key;
    const double now = summary[key].get<double>(), mean = entry["value"].get<double>();
    const double tol = entry["tolerance"].get<double>();
    std::printf("%-26s golden %.6g +- %.2g  now %.6g  (%+.2f seed sd)\n", key.c_str(), mean, tol,
                now, (now - mean) / entry["seed_sd"].get<double>());
    EXPECT_NEAR(now, mean, tol) << key << ": regenerate only on purpose (see the test's head)";
  }
}

}  // namespace
}  // namespace drumsim
