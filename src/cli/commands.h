// Subcommands of `drumsim`. Each adds itself to the app and returns the action to run when it
// was selected.
#pragma once
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/error.h"

namespace drumsim {

// Option checks CLI11 lacks: a finite number > 0 (CLI::PositiveNumber lets "nan" and "inf"
// through), a finite number >= 0, and a non-empty string (for paths).
inline double parse_finite(const std::string& s, bool& ok) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  ok = used == s.size() && std::isfinite(v);
  return v;
}
inline const CLI::Validator kFinitePositive(
    [](std::string& s) -> std::string {
      bool ok = false;
      const double v = parse_finite(s, ok);
      return ok && v > 0 ? "" : "expected a finite number > 0, got '" + s + "'";
    },
    "NUMBER > 0");
inline const CLI::Validator kFiniteNonNegative(
    [](std::string& s) -> std::string {
      bool ok = false;
      const double v = parse_finite(s, ok);
      return ok && v >= 0 ? "" : "expected a finite number >= 0, got '" + s + "'";
    },
    "NUMBER >= 0");
inline const CLI::Validator kNonEmpty(
    [](std::string& s) -> std::string { return s.empty() ? "must not be empty" : ""; }, "TEXT");

// --threads past the CPUs this process may run on: each step would wait for preempted threads
// (256 threads on 2 cores took minutes for what 2 do in a second). Capped, with a warning; the
// DEM kernel's results are the same at any thread count.
inline int usable_threads(int requested) {
  cpu_set_t set;
  const int cpus = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : requested;
  if (requested <= std::max(1, cpus)) return requested;
  std::fprintf(stderr,
               "drumsim: warning: --threads %d is more than the %d CPUs this process may use; "
               "using %d (results are the same at any thread count)\n",
               requested, cpus, cpus);
  return cpus;
}

// `--set k=a --set k=b`: an error, as a key given twice in a file is (the last one won).
inline void refuse_repeated_sets(const std::vector<std::string>& sets) {
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const std::string key = sets[i].substr(0, sets[i].find('='));
    for (std::size_t j = 0; j < i; ++j)
      if (sets[j].substr(0, sets[j].find('=')) == key)
        throw InputError("command line (--set " + key + "): given twice ('" + sets[j] +
                         "' and '" + sets[i] + "')");
  }
}

using Action = std::function<int()>;
using Command = std::pair<CLI::App*, Action>;

Command add_run_command(CLI::App& app);
Command add_schema_command(CLI::App& app);
Command add_analyze_command(CLI::App& app);
#ifdef DRUMSIM_HAVE_RENDER
Command add_render_command(CLI::App& app);
#endif
Command add_compare_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);

}  // namespace drumsim
