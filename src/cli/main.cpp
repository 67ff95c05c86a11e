// drumsim: tablets tumbling in a rotating coating drum (Yamane et al. 1995, and beyond).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
  using namespace drumsim;
  CLI::App app{"drumsim: DEM simulation of tablets in a rotating coating drum"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("drumsim ") + version());
  std::vector<Command> commands = {add_run_command(app), add_schema_command(app)};
  commands.push_back(add_analyze_command(app));
#ifdef DRUMSIM_HAVE_RENDER
  commands.push_back(add_render_command(app));
#endif
  commands.push_back(add_compare_command(app));
  commands.push_back(add_sweep_command(app));
  // An unknown command word: CLI11 would only say "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const auto& [sub, action] : commands) {
      found = found || sub->get_name() == argv[1];
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found) {
      std::fprintf(stderr, "drumsim: unknown command '%s' (commands: %s; drumsim --help)\n",
                   argv[1], known.c_str());
      return kExitBadInput;
    }
  }
  // Output to a full disk or a closed pipe (schema > /dev/full, --version > /dev/full) used to
  // exit 0.
  auto output_failed = [] {
    errno = 0;
    if (std::fflush(stdout) == 0 && !std::ferror(stdout)) return false;
    std::fprintf(stderr, "drumsim: error: cannot write the output: %s\n",
                 errno ? std::strerror(errno) : "write error");
    return true;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // --help and --version print here, with code 0
    if (output_failed()) return kExitRuntime;
    return code == 0 ? 0 : kExitBadInput;
  }
  for (auto& [sub, action] : commands) {
    if (!sub->parsed()) continue;
    try {
      const int code = action();
      if (output_failed()) return kExitRuntime;
      return code;
    } catch (const InputError& e) {
      std::fprintf(stderr, "\ndrumsim: error: %s\n", e.what());
      return kExitBadInput;
    } catch (const Interrupted& e) {
      std::fprintf(stderr, "\ndrumsim: interrupted %s\n", e.what());
      return kExitInterrupted;
    } catch (const RunError& e) {
      std::fprintf(stderr, "\ndrumsim: %s failed: %s\n", sub->get_name().c_str(), e.what());
      return kExitRuntime;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "\ndrumsim: internal error: %s\n", e.what());
      return kExitRuntime;
    }
  }
  return kExitBadInput;
}
