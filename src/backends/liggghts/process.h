// The LIGGGHTS child process: finding the executables, the command line (through mpirun for
// more than one process), starting it in the work directory, polling and stopping it.
#pragma once
#include <string>
#include <vector>

namespace drumsim::liggghts {

// The liggghts executable: $DRUMSIM_LIGGGHTS, else `liggghts` on PATH. Empty when not found.
std::string find_liggghts();
// The MPI launcher: $DRUMSIM_MPIRUN, else `mpirun` on PATH. Empty when not found.
std::string find_mpirun();

// argv of one run of `deck` in the work directory: liggghts alone for procs = 1, else
// mpirun -np procs [--oversubscribe --allow-run-as-root for Open MPI] liggghts ...
std::vector<std::string> command_line(const std::string& liggghts, const std::string& mpirun,
                                      int procs, const std::string& deck, const std::string& log);

// Variables added to (or replacing those in) the child's environment for a run on `procs`
// processes. For 1 process, OMPI_MCA_ess_singleton_isolated=1: Open MPI's singleton start
// otherwise forks an `orted` daemon it does not need (LIGGGHTS spawns nothing), and that start
// failed now and then under the test suite's load ("Unable to start a daemon on the local
// node", about once in ten `ctest -j2` runs; docs/liggghts.md). Harmless for other MPIs.
std::vector<std::string> launch_environment(int procs);

class Process {
 public:
  Process() = default;
  ~Process();  // stops a process still running
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // Starts argv in `dir` with stdout and stderr appended to `screen_file`, in its own process
  // group, with this process's environment plus `env` ("NAME=value" entries, replacing a
  // variable of the same name). Throws RunError when it cannot start.
  void start(const std::vector<std::string>& argv, const std::string& dir,
             const std::string& screen_file, const std::vector<std::string>& env = {});
  // True while running; after it ended, exit_code() tells how (-signal for a signal).
  bool running();
  int exit_code() const { return exit_code_; }
  // Blocks until it ends; returns exit_code().
  int wait();
  // SIGTERM to its process group, SIGKILL after a grace period; reaps it.
  void stop();

 private:
  int pid_ = -1;
  int exit_code_ = 0;
};

// The last `lines` lines of a text file ("" when unreadable), for error messages.
std::string tail_of_file(const std::string& path, int lines);

}  // namespace drumsim::liggghts
