#include "sweep/plots.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <vector>

extern char** environ;

namespace drumsim {
namespace {

// Exit code of tools/plot_study.py when matplotlib cannot be imported.
constexpr int kScriptNoMatplotlib = 3, kScriptBadInput = 4;

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// Runs argv, stdout and stderr to our stderr (quiet: stdout to /dev/null; the script's errors
// still show); returns the exit code or -1.
int run(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (quiet) {
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  } else {
    posix_spawn_file_actions_adddup2(&fa, 2, 1);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

PlotResult make_plots(const std::string& sweep_dir, bool quiet) {
  namespace fs = std::filesystem;
  const std::string python = env_or("DRUMSIM_PYTHON", "/usr/bin/python3");
  const std::string script =
      env_or("DRUMSIM_PLOT_SCRIPT", std::string(DRUMSIM_TOOLS_DIR) + "/plot_study.py");
  if (access(python.c_str(), X_OK) != 0)
    return {PlotStatus::kNoPython, python + " not found: plots need Python 3 with matplotlib "
                                            "(apt-get install python3-matplotlib, or set "
                                            "DRUMSIM_PYTHON)"};
  if (!fs::exists(script))
    return {PlotStatus::kFailed, script + ": plot script not found (set DRUMSIM_PLOT_SCRIPT)"};
  const int code = run({python, script, sweep_dir}, quiet);
  if (code == 0) return {};
  if (code == kScriptNoMatplotlib)
    return {PlotStatus::kNoMatplotlib,
            python + " cannot import matplotlib: install it (apt-get install python3-matplotlib) "
                     "and rerun with: drumsim sweep --plots-only " + sweep_dir};
  if (code == kScriptBadInput)
    return {PlotStatus::kBadInput, "the sweep directory " + sweep_dir +
                                       " is damaged (the reason is on the line above)"};
  return {PlotStatus::kFailed, script + " failed (exit code " + std::to_string(code) + ")"};
}

}  // namespace drumsim
