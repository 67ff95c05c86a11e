// Runs the drumsim binary for CLI tests: exit code and combined stdout + stderr, or as a child
// process to signal and wait for.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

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

// Starts the drumsim binary with `args` in a child process (stderr to /dev/null) and returns
// at once: for tests that signal a run while it is going. 126: stderr could not be redirected,
// 127: exec failed.
inline pid_t spawn_drumsim(std::vector<std::string> args) {
  const pid_t pid = fork();
  if (pid == 0) {
    static std::string bin = DRUMSIM_BINARY;
    std::vector<char*> argv{bin.data()};
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!std::freopen("/dev/null", "w", stderr)) _exit(126);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// The child's exit code, or 128 + the signal that ended it (as a shell reports it).
inline int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace drumsim::test
