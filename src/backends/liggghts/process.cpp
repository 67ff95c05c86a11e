#include "backends/liggghts/process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <string_view>
#include <thread>

#include "core/error.h"

namespace drumsim::liggghts {
namespace {

// An executable named by an environment variable, else found on PATH.
std::string find_executable(const char* env, const char* name) {
  if (const char* p = std::getenv(env); p && *p) return access(p, X_OK) == 0 ? p : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? end : end - start);
    const std::string cand = (dir.empty() ? "." : dir) + "/" + name;
    if (access(cand.c_str(), X_OK) == 0) return cand;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

// True when `mpirun --version` names Open MPI (which needs flags for root and for more
// processes than cores).
bool is_open_mpi(const std::string& mpirun) {
  const std::string cmd = "'" + mpirun + "' --version 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) return false;
  char buf[256];
  std::string out;
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out.find("Open MPI") != std::string::npos || out.find("OpenRTE") != std::string::npos;
}

}  // namespace

std::string find_liggghts() { return find_executable("DRUMSIM_LIGGGHTS", "liggghts"); }
std::string find_mpirun() { return find_executable("DRUMSIM_MPIRUN", "mpirun"); }

std::vector<std::string> command_line(const std::string& liggghts, const std::string& mpirun,
                                      int procs, const std::string& deck,
                                      const std::string& log) {
  std::vector<std::string> argv;
  if (procs > 1) {
    argv = {mpirun, "-np", std::to_string(procs)};
    if (is_open_mpi(mpirun)) {
      argv.push_back("--oversubscribe");
      if (geteuid() == 0) argv.push_back("--allow-run-as-root");
    }
  }
  for (const std::string& a : {liggghts, std::string("-in"), deck, std::string("-log"), log,
                               std::string("-echo"), std::string("none")})
    argv.push_back(a);
  return argv;
}

std::vector<std::string> launch_environment(int procs) {
  if (procs == 1) return {"OMPI_MCA_ess_singleton_isolated=1"};
  return {};
}

void Process::start(const std::vector<std::string>& argv, const std::string& dir,
                    const std::string& screen_file, const std::vector<std::string>& env) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // The child's environment, built before fork (the child only calls async-signal-safe
  // functions): ours without the names env sets, then env.
  auto name_of = [](std::string_view entry) { return entry.substr(0, entry.find('=')); };
  std::vector<char*> envp;
  for (char** e = environ; e && *e; ++e) {
    const std::string_view name = name_of(*e);
    if (std::none_of(env.begin(), env.end(),
                     [&](const std::string& x) { return name_of(x) == name; }))
      envp.push_back(*e);
  }
  for (const std::string& x : env) envp.push_back(const_cast<char*>(x.c_str()));
  envp.push_back(nullptr);
  const std::string screen = dir + "/" + screen_file;
  const int fd = open(screen.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError(screen + ": cannot create: " + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd);
    throw RunError(std::string("cannot start liggghts: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: own process group (so stop() reaches mpirun's children), files, exec.
    setpgid(0, 0);
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, STDIN_FILENO);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    if (chdir(dir.c_str()) != 0) _exit(126);
    execve(args[0], args.data(), envp.data());
    const char msg[] = "drumsim: cannot execute the LIGGGHTS command\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  close(fd);
  setpgid(pid, pid);  // also from the parent, so there is no window before the child's call
  pid_ = pid;
  exit_code_ = 0;
}

bool Process::running() {
  if (pid_ < 0) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  exit_code_ = r < 0 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  pid_ = -1;
  return false;
}

int Process::wait() {
  if (pid_ < 0) return exit_code_;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  pid_ = -1;
  return exit_code_;
}

void Process::stop() {
  if (!running()) return;
  kill(-pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (running() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (pid_ >= 0) {
    kill(-pid_, SIGKILL);
    wait();
  }
}

Process::~Process() { stop(); }

std::string tail_of_file(const std::string& path, int lines) {
  std::ifstream in(path);
  std::deque<std::string> last;
  for (std::string l; std::getline(in, l);) {
    last.push_back(l);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const std::string& l : last) out += "  | " + l + "\n";
  return out;
}

}  // namespace drumsim::liggghts
