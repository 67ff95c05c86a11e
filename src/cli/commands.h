// Subcommands of `drumsim`. Each adds itself to the app and returns the action to run when it
// was selected.
#pragma once
#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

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
