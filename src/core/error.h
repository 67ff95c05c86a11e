// Errors the user can act on. Each carries the process exit code the CLI returns.
#pragma once
#include <stdexcept>
#include <string>
#include <utility>

namespace drumsim {

// Exit codes of the `drumsim` command.
enum ExitCode : int {
  kExitOk = 0,
  kExitRuntime = 1,    // the simulation failed (instability guard, I/O failure while running)
  kExitBadInput = 2,   // bad scene, bad option, missing or malformed input file
  kExitInterrupted = 130,
};

// An error in what the user gave us: scene, CSV, command line. Message names file:line and key.
// One raised where the file is not known (a backend checks its Model) names the scene key it is
// about in key(), for the caller to say where that key was given (where_given).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  InputError(const std::string& message, std::string key)
      : std::runtime_error(message), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// A failure while running: instability, write failure. Message names step and tablet.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The user asked to stop (SIGINT, SIGTERM) before anything worth keeping was made (e.g. while
// settling). The CLI exits with kExitInterrupted.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace drumsim
