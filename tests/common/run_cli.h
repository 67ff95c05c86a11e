// Runs the drumsim binary for CLI tests: exit code and combined stdout + stderr.
#pragma once
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace drumsim::test {

struct CliResult {
  int code;
  std::string output;
};

// `env` is prepended to the command line (e.g. "env -u DISPLAY" or "PATH=/x:$PATH").
inline CliResult run_drumsim(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + std::string(DRUMSIM_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace drumsim::test
