// The study's plots: tools/plot_study.py (matplotlib, Agg) run on a sweep directory.
// The interpreter is $DRUMSIM_PYTHON or /usr/bin/python3 (not the `python3` on PATH, which may
// be a pyenv build without Debian's matplotlib); the script is $DRUMSIM_PLOT_SCRIPT or the one in
// the source tree this drumsim was built from.
#pragma once
#include <string>

namespace drumsim {

enum class PlotStatus { kOk, kNoPython, kNoMatplotlib, kBadInput, kFailed };

struct PlotResult {
  PlotStatus status = PlotStatus::kOk;
  std::string message;  // what went wrong and how to fix it
};

// Runs the plot script on `sweep_dir` (its study.json and results.csv); the script writes
// sweep_dir/plots/*.png and sweep_dir/trends.md. Its output goes to stderr unless quiet.
PlotResult make_plots(const std::string& sweep_dir, bool quiet);

}  // namespace drumsim
