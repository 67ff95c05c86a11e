// Study files: how the grid expands, and errors that name file:line and key.
#include <gtest/gtest.h>

#include <algorithm>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "core/error.h"
#include "sweep/study.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;

const std::string kSource = DRUMSIM_SOURCE_DIR;

// Writes a study next to a copy-free reference of the default scene.
std::string write_study(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / "drumsim_study_tests";
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".toml");
  std::ofstream(p) << "[study]\nscene = \"" << kSource << "/scenes/yamane1995.toml\"\n" << body;
  return p.string();
}

std::string error_of(const std::string& path, const std::vector<std::string>& sets = {}) {
  try {
    load_study(path, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kTwoByTwo = R"(
[[series]]
name = "loading"
[[series.vary]]
key = "drum.rpm"
values = [50.0, 150.0]
[[series.vary]]
key = "tablets.count"
values = [60, 100]
)";

TEST(Study, ThePaperStudyIsTwoSeriesSharingTheBaseCases) {
  const Study s = load_study(kSource + "/scenes/studies/yamane1995.toml");
  ASSERT_EQ(s.series.size(), 2u);
  // 5 x 3 + 5 x 3, the five 4 mm / 30 % cases counted once.
  EXPECT_EQ(s.points.size(), 25u);
  // The loading series runs every backend, the size series the DEM only (its 2 mm cases would
  // take Bullet and LIGGGHTS hours): 25 DEM runs, 15 of each other backend, per seed.
  std::map<std::string, std::size_t> per_backend;
  for (const StudyRun& r : s.runs) ++per_backend[r.backend];
  EXPECT_EQ(per_backend["dem"], 25u * s.seeds.size());
  for (const std::string& b : s.backends) {
    if (b != "dem") {
      EXPECT_EQ(per_backend[b], 15u * s.seeds.size()) << b;
    }
  }
  EXPECT_EQ(s.runs.size(), (25u + 15u * (s.backends.size() - 1)) * s.seeds.size());
  int shared = 0;
  for (const StudyPoint& p : s.points) {
    EXPECT_GT(p.scene.tablets.count, 0) << p.id;
    if (p.series.size() == 2) {
      ++shared;
      EXPECT_EQ(p.scene.tablets.count, 911) << p.id;
      EXPECT_DOUBLE_EQ(p.scene.tablets.diameter, 0.004);
    }
  }
  EXPECT_EQ(shared, 5);
  // Fig. 3's case: 50 rpm, 911 tablets of 4 mm.
  EXPECT_EQ(s.points[s.trace_point].id, "rpm50-count911-diameter0.004");
  // Every run's scene reads as the factors say; the trajectory is off for the study.
  for (const StudyRun& r : s.runs) {
    EXPECT_EQ(r.scene.output.trajectory_interval, 0.0);
    EXPECT_GT(r.cost, 0);
  }
}

TEST(Study, FillAndItsTabletCountAreOneCase) {
  const std::string p = write_study("merge", R"(
[[series]]
name = "a"
[[series.vary]]
key = "tablets.count"
values = [911]
[[series]]
name = "b"
[[series.vary]]
key = "tablets.fill"
values = [0.30, 0.20]
)");
  const Study s = load_study(p);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[0].series, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(s.points[1].scene.tablets.count, 607);
  EXPECT_EQ(factor_value(s.points[1].scene, "tablets.fill"), "0.2");
}

// A study that varies the fill but not the count: the fill names the cases (every fill got the
// id 'base', and a grid over speed and fill 'rpm30' twice: refused as two scenes with one id;
// 2026-12-17 walkthrough). With a count factor the fill stays out of the ids, as above.
TEST(Study, AFillOnlyStudyNamesItsCasesByTheFill) {
  const std::string p = write_study("fillgrid", R"(
[[series]]
name = "grid"
[[series.vary]]
key = "drum.rpm"
values = [30.0, 60.0]
[[series.vary]]
key = "tablets.fill"
values = [0.15, 0.3]
)");
  const Study s = load_study(p);
  std::vector<std::string> ids;
  for (const StudyPoint& q : s.points) ids.push_back(q.id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"rpm30-fill0.15", "rpm30-fill0.3", "rpm60-fill0.15",
                                           "rpm60-fill0.3"}));
}

// A run's work counts the steps of its smallest tablet: a size spread (truncated at -2 sigma)
// needs d / (d - 2 sigma) as many (the step scales with the radius); 5/3 for 0.8 mm of 4 mm.
TEST(Study, ASizeSpreadsWorkCountsItsSmallestTablet) {
  const std::string p = write_study("spreadwork", R"(
[[series]]
name = "spread"
[[series.vary]]
key = "tablets.diameter_std"
values = [0.0, 0.0008]
)");
  const Study s = load_study(p);
  ASSERT_EQ(s.runs.size(), 2u);
  EXPECT_NEAR(s.runs[1].cost / s.runs[0].cost, 0.004 / (0.004 - 2 * 0.0008), 1e-3);
}

TEST(Study, BackendsAndSeedsMultiplyAndCanBeOverridden) {
  const std::string p = write_study("seeds", "backends = [\"dem\", \"bullet\"]\nseeds = [1, 2]\n" +
                                                 std::string(kTwoByTwo));
  EXPECT_EQ(load_study(p).runs.size(), 4u * 2 * 2);
  const Study three = load_study(p, {"study.seeds=[3,4,5]"}, {"dem"});
  ASSERT_EQ(three.runs.size(), 4u * 3);
  EXPECT_EQ(three.runs[0].scene.simulation.seed, 3u);
  EXPECT_EQ(three.runs[0].dir, "runs/rpm50-count60/dem-seed3");
}

// --backend picks among the study's backends (it replaced them: a dem study ran bullet), and a
// series' backends must be the study's (such a series ran nothing, "no runs left").
TEST(Study, BackendFiltersMustBeTheStudysBackends) {
  const std::string p = write_study("filters", "backends = [\"dem\"]\n" + std::string(kTwoByTwo));
  try {
    load_study(p, {}, {"bullet"});
    ADD_FAILURE() << "--backend bullet accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--backend bullet: not one of the study's backends (dem)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(load_study(p, {"study.backends=[\"dem\", \"bullet\"]"}, {"bullet"}).runs.size(), 4u);
  try {
    load_study(p, {}, {"dem", "dem"});
    ADD_FAILURE() << "--backend dem twice accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--backend dem given twice"), std::string::npos);
  }
  std::string two = kTwoByTwo;
  two.insert(two.find("name = \"loading\"\n") + 17, "backends = [\"bullet\"]\n");
  const std::string series = write_study("series_backend", "backends = [\"dem\"]\n" + two);
  EXPECT_NE(error_of(series).find("series_backend.toml:7: key 'series[0].backends': backend "
                                  "'bullet' is not one of study.backends (dem)"),
            std::string::npos)
      << error_of(series);
}

TEST(Study, UnknownKeyNamesFileLineAndSuggests) {
  const std::string p = write_study("unknown", "seeds = [1]\nsedes = [2]\n" + std::string(kTwoByTwo));
  EXPECT_NE(error_of(p).find("unknown.toml:4: key 'study.sedes': unknown key (did you mean "
                             "'study.seeds'?)"),
            std::string::npos)
      << error_of(p);
}

TEST(Study, BadSceneValueNamesTheStudyLine) {
  const std::string p = write_study("range", R"(
[[series]]
name = "speed"
[[series.vary]]
key = "drum.rpm"
values = [50.0, 1e6]
)");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("range.toml:8: series 'speed': key 'drum.rpm': 1e+06 is out of range"),
            std::string::npos)
      << e;
}

TEST(Study, UnknownSceneKeyInASeriesIsAnError) {
  const std::string p = write_study("scenekey", R"(
[[series]]
name = "speed"
set = { "drum.rmp" = 3.0 }
[[series.vary]]
key = "drum.rpm"
values = [50.0]
)");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("scenekey.toml:6: series 'speed': key 'drum.rmp': unknown key"),
            std::string::npos)
      << e;
}

// An unknown varied key names the key's line, not the values' (line 9, not 7; 2026-12-16
// walkthrough); a value given twice in one axis is refused (its runs merged into one point and
// trends.md compared it with itself: "does not hold").
TEST(Study, UnknownVariedKeyNamesItsLineAndRepeatedValuesAreErrors) {
  const std::string p = write_study("varykey", R"(
[[series]]
name = "speed"
[[series.vary]]
values = [30.0, 60.0]
labels = ["slow", "fast"]
key = "drum.rpmm"
)");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("varykey.toml:9: series 'speed': key 'drum.rpmm': unknown key"),
            std::string::npos)
      << e;
  const std::string twice = write_study("varytwice", R"(
[[series]]
name = "speed"
[[series.vary]]
key = "drum.rpm"
values = [30.0, 50.0, 30.0]
)");
  EXPECT_NE(error_of(twice).find("varytwice.toml:8: key 'series[0].vary[0].values': value 30.0 "
                                 "given twice"),
            std::string::npos)
      << error_of(twice);
}

// A point whose tablets the random fill cannot place is a study error, with the series and
// its values (it passed --list and failed as runs, exit 1; 2026-12-16 walkthrough).
TEST(Study, APointTheFillCannotPlaceIsAnError) {
  const std::string p = write_study("nofit", R"(
[[series]]
name = "big"
[[series.vary]]
key = "tablets.count"
values = [911, 5000]
)");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("series 'big' (tablets.count = 5000)"), std::string::npos) << e;
  EXPECT_NE(e.find("do not fit into the drum"), std::string::npos) << e;
}

// So is a point a backend of its series refuses (here Bullet's step, too short for the run's):
// its runs failed after the shared packing had settled.
TEST(Study, APointABackendRefusesIsAnError) {
  const std::string p = write_study("bulletdt", R"(backends = ["dem", "bullet"]
[[series]]
name = "speed"
set = { "backend.bullet.dt" = 1e-9 }
[[series.vary]]
key = "drum.rpm"
values = [50.0, 100.0]
)");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("series 'speed' (drum.rpm = 50.0): backend.bullet.dt = 1e-09 s is too short"),
            std::string::npos)
      << e;
}

TEST(Study, AVariedKeyCannotBeSetForTheWholeStudy) {
  const std::string p = write_study("varied", kTwoByTwo);
  const std::string e = error_of(p, {"drum.rpm=60"});
  EXPECT_NE(e.find("command line (--set drum.rpm): key 'drum.rpm': a series varies this key"),
            std::string::npos)
      << e;
}

// A key given twice in one [set] (quoted "drum.length" and dotted drum.length: the first won),
// or varied and also set by its own series (the varied values won), is an error.
TEST(Study, AKeyGivenTwiceOrVariedAndSetIsAnError) {
  const std::string twice = write_study("set_twice", "[set]\n\"drum.length\" = 0.02\n"
                                                     "drum.length = 0.03\n" + std::string(kTwoByTwo));
  EXPECT_NE(error_of(twice).find("key 'set.drum.length': given twice (also at "),
            std::string::npos)
      << error_of(twice);
  const std::string both = write_study("set_and_vary", R"(
[[series]]
name = "x"
set = { "drum.rpm" = 5.0 }
[[series.vary]]
key = "drum.rpm"
values = [50.0, 60.0]
)");
  EXPECT_NE(error_of(both).find("key 'series[0].vary[0].key': 'drum.rpm' is varied and also set "
                                "by the series"),
            std::string::npos)
      << error_of(both);
}

TEST(Study, StructuralErrors) {
  EXPECT_NE(error_of(write_study("noseries", "")).find("expected one or more [[series]]"),
            std::string::npos);
  const std::string three = write_study("three", R"(
[[series]]
name = "x"
[[series.vary]]
key = "drum.rpm"
values = [50.0]
[[series.vary]]
key = "tablets.count"
values = [60]
[[series.vary]]
key = "tablets.diameter"
values = [0.004]
)");
  EXPECT_NE(error_of(three).find("one or two [[series.vary]]"), std::string::npos)
      << error_of(three);
  const std::string labels = write_study("labels", R"(
[[series]]
name = "x"
[[series.vary]]
key = "drum.rpm"
values = [50.0, 60.0]
labels = ["one"]
)");
  EXPECT_NE(error_of(labels).find("labels.toml:9: key 'series[0].vary[0].labels': expected one "
                                  "label per value"),
            std::string::npos)
      << error_of(labels);
  EXPECT_NE(error_of(write_study("backend", "backends = [\"dme\"]\n" + std::string(kTwoByTwo)))
                .find("unknown backend 'dme'"),
            std::string::npos);
  EXPECT_NE(error_of("/nonexistent/study.toml").find("study file not found"), std::string::npos);
}

// What would have run the same thing twice, or silently something else: an empty backend list
// (it became ["dem"]), a seed or a backend given twice (two runs in one directory at once), a
// series name that is not a plain directory name.
TEST(Study, EmptyOrRepeatedListsAndPathLikeNamesAreErrors) {
  const std::string series = kTwoByTwo;
  std::string evil = series;
  evil.replace(evil.find("\"loading\""), 9, "\"../evil\"");
  std::string none = series;
  none.replace(none.find("name = \"loading\""), 16, "name = \"loading\"\nbackends = []");
  // study file name, its body after [study] scene = ..., and what the error must say.
  const std::array<std::array<std::string, 3>, 6> cases = {{
      {"nobackends", "backends = []\n" + series,
       "nobackends.toml:3: key 'study.backends': expected a non-empty array"},
      {"twobackends", "backends = [\"dem\", \"dem\"]\n" + series, "backend 'dem' given twice"},
      {"twoseeds", "seeds = [1, 1]\n" + series, "key 'study.seeds': seed 1 given twice"},
      {"pathname", evil, "key 'series[0].name': '../evil': use letters, digits"},
      // A missing initial CSV is found when the study is read, not when its run starts.
      {"missingcsv",
       "[[series]]\nname = \"csv\"\n[[series.vary]]\n"
       "key = \"tablets.initial\"\nvalues = [\"/nonexistent.csv\"]\n",
       "tablets.initial = \"/nonexistent.csv\": cannot open"},
      {"seriesnobackends", none, "key 'series[0].backends': expected a non-empty array"},
  }};
  for (const auto& [name, body, expected] : cases) {
    const std::string e = error_of(write_study(name, body));
    EXPECT_NE(e.find(expected), std::string::npos) << name << ": " << e;
  }
}

}  // namespace
}  // namespace drumsim
