// What a sweep writes next to its runs: study.json (the grid, for the plot script and for
// people) and results.csv (one row per run: the factors, then every summary field).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sweep/study.h"
#include "sweep/sweep_runner.h"

namespace drumsim {

// Flattens a summary into (column, value) pairs: nested objects as "a.b", arrays by index
// ("spray_center.0"); numbers at full precision, null as "".
std::vector<std::pair<std::string, std::string>> flatten_summary(const nlohmann::json& summary);

// The study as JSON: series (axes, values, labels), points, runs (dir, backend, seed), the
// trace point, and backends skipped on this machine with the reason.
nlohmann::json study_manifest(const Study& study, const std::vector<int>& selected,
                              const std::vector<std::pair<std::string, std::string>>& skipped);

// results.csv, atomically: columns case, series, backend, seed, status, dir, error, the
// study's factor keys, then the union of every summary field (sorted). Runs not done have
// only the first columns filled.
void write_results_csv(const std::string& path, const Study& study,
                       const std::vector<int>& selected, const SweepReport& report);

}  // namespace drumsim
