// A study file (TOML): one base scene and the grid of cases to run through it (issue 7).
//
// The grid is a list of series; each series varies one key (a 1-D curve) or two keys (the x
// axis and a family of curves) over the base scene, with its own fixed settings. The paper
// varies one factor pair at a time — speed x loading at 4 mm, speed x size at 30 % fill — so the
// study is the union of its series, not their cross product. A scene reached by several series
// (4 mm at 30 % is both 911 tablets and "fill 0.30") runs once: scenes are compared after the
// fill has been turned into its tablet count. Every point then runs for each backend and seed.
// Format reference: docs/study-format.md.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/scene.h"

namespace drumsim {

// A scene key set by the study, "key.path=value" with the value as TOML text.
struct StudySetting {
  std::string key, value;
  std::string where;  // "study.toml:12" or "command line (--set ...)"
};

// A key a series varies.
struct StudyAxis {
  std::string key;                  // scene key path, e.g. "drum.rpm"
  std::vector<std::string> values;  // TOML value text
  std::vector<std::string> labels;  // legend labels, one per value (empty: "key = value")
  std::string where;                // of the values (value errors)
  std::string key_where;            // of the key (unknown-key errors)
};

struct StudySeries {
  std::string name, title;
  std::vector<StudyAxis> vary;        // 1 or 2 axes: the x axis, then the curves
  std::vector<StudySetting> set;      // fixed for this series
  std::vector<std::string> backends;  // empty: the study's
  std::string where;
};

// One scene of the grid (shared by every series that reaches it).
struct StudyPoint {
  std::string id;                           // directory-safe label, e.g. "rpm50-count911-diameter0.004"
  std::vector<std::string> series;          // names of the series containing it
  std::map<std::string, std::string> factors;  // factor key -> value in this scene (TOML text)
  std::vector<std::string> backends;        // union over its series
  Scene scene;                              // resolved; tablets.count explicit; name = id
  std::string where;                        // the first series' location, for messages
};

// One run: a point, a backend, a seed.
struct StudyRun {
  int point = 0;
  std::string backend;
  std::uint64_t seed = 1;
  Scene scene;          // the point's scene with this seed
  std::string dir;      // relative to the sweep's output directory
  double cost = 0;      // estimated work: tablets x rotation steps [particle-steps]
};

// Whether a sweep starts run a before run b: the longer estimated work first (under a stable
// sort, study order among equals), so the last minutes do not wait on one long run. The runner
// schedules by it and `sweep --list` prints in it.
inline bool scheduled_before(const StudyRun& a, const StudyRun& b) { return a.cost > b.cost; }

struct Study {
  std::string path;                      // the study file
  std::string name, title;
  std::string base_scene;                // path of the base scene
  std::vector<std::string> backends;
  std::vector<std::uint64_t> seeds;
  std::vector<StudySetting> set;         // applied to every case (file, then --set)
  std::vector<StudySeries> series;
  std::vector<std::string> factor_keys;  // every key a series sets or varies, in study order
  std::vector<StudyPoint> points;
  std::vector<StudyRun> runs;            // points x backends x seeds, in study order
  int trace_point = 0;                   // the point whose alpha trace is the Fig. 3 plot
};

// The backends a study may name (whether or not this build or machine has them).
const std::vector<std::string>& known_backends();

// Reads, validates and expands a study. `sets` are "key=value" overrides: keys under "study."
// change the [study] table (seeds, backends), every other key is a scene key applied to every
// case (a key a series varies cannot be overridden). `backends`, when non-empty, replaces the
// study's backend list. Throws InputError naming file:line and key.
Study load_study(const std::string& path, const std::vector<std::string>& sets = {},
                 const std::vector<std::string>& backends = {});

// The value of a factor key in a resolved scene, as TOML text ("" when the scene does not use
// the key). "tablets.fill" of a scene given by count is its nominal fill N V_tablet/(V_drum phi).
std::string factor_value(const Scene& scene, const std::string& key);

}  // namespace drumsim
