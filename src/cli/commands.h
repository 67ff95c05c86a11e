// Subcommands of `drumsim`. Each adds itself to the app and returns the action to run when it
// was selected.
#pragma once
#include <functional>
#include <utility>

#include <CLI/CLI.hpp>

namespace drumsim {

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
