#include "coop/runtime/child_process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>
#include <utility>

namespace coop::runtime {
namespace {

// In the child between fork and exec: async-signal-safe calls only. An exec failure goes back
// to the parent as its errno through report_fd, which closes on a successful exec.
[[noreturn]] void execInChild(char* const* argv, int output_fd, const ChildOptions& options,
                              int report_fd, pid_t parent) {
  prctl(PR_SET_PDEATHSIG, options.parent_death_signal);
  if (getppid() != parent) {
    _exit(127);  // the parent died before the line above
  }
  if (output_fd >= 0) {
    dup2(output_fd, STDOUT_FILENO);
    if (options.with_stderr) {
      dup2(output_fd, STDERR_FILENO);
    }
  }
  execvp(argv[0], argv);
  const int error = errno;
  const ssize_t written = write(report_fd, &error, sizeof(error));
  static_cast<void>(written);
  _exit(127);
}

// Forks and execs; returns the child's pid, or throws SpawnError with the exec's errno.
pid_t forkExec(const std::vector<std::string>& argv, int output_fd, const ChildOptions& options) {
  if (argv.empty()) {
    throw std::invalid_argument("ChildProcess: no program to start");
  }
  std::vector<char*> args;
  for (const std::string& a : argv) {
    args.push_back(const_cast<char*>(a.c_str()));
  }
  args.push_back(nullptr);
  int exec_report[2];
  if (pipe2(exec_report, O_CLOEXEC) != 0) {
    throw SpawnError(argv[0], errno);
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    execInChild(args.data(), output_fd, options, exec_report[1], parent);
  }
  const int fork_error = errno;
  close(exec_report[1]);
  if (pid < 0) {
    close(exec_report[0]);
    throw SpawnError(argv[0], fork_error);
  }
  int error = 0;
  ssize_t got = 0;
  do {
    got = read(exec_report[0], &error, sizeof(error));
  } while (got < 0 && errno == EINTR);
  close(exec_report[0]);
  if (got == static_cast<ssize_t>(sizeof(error))) {
    waitpid(pid, nullptr, 0);
    throw SpawnError(argv[0], error);
  }
  return pid;
}

}  // namespace

SpawnError::SpawnError(const std::string& program, int error)
    : std::runtime_error("cannot start " + program + ": " + std::strerror(error)) {}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const ChildOptions& options) {
  int output_fd = -1;
  if (!options.output_path.empty()) {
    output_fd = open(options.output_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (output_fd < 0) {
      throw std::runtime_error("cannot write " + options.output_path + ": " + std::strerror(errno));
    }
  }
  try {
    pid_ = forkExec(argv, output_fd, options);
  } catch (...) {
    if (output_fd >= 0) {
      close(output_fd);
    }
    throw;
  }
  if (output_fd >= 0) {
    close(output_fd);
  }
  running_ = true;
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)),
      running_(std::exchange(other.running_, false)),
      status_(other.status_) {}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    stop(kStopGrace_s);
    pid_ = std::exchange(other.pid_, -1);
    running_ = std::exchange(other.running_, false);
    status_ = other.status_;
  }
  return *this;
}

ChildProcess::~ChildProcess() {
  stop(kStopGrace_s);
}

void ChildProcess::signal(int signal_number) const noexcept {
  if (running_) {
    kill(pid_, signal_number);
  }
}

bool ChildProcess::ended() noexcept {
  if (running_) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      running_ = false;
      status_ = status;
    }
  }
  return !running_;
}

bool ChildProcess::waitFor(double timeout_s) noexcept {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(timeout_s));
  while (!ended() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return !running_;
}

void ChildProcess::wait() noexcept {
  if (!running_) {
    return;
  }
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  running_ = false;
  status_ = status;
}

void ChildProcess::stop(double grace_s) noexcept {
  if (!running_) {
    return;
  }
  signal(SIGTERM);
  if (!waitFor(grace_s)) {
    signal(SIGKILL);
    wait();
  }
}

int ChildProcess::exitCode() const noexcept {
  if (running_ || pid_ < 0) {
    return -1;
  }
  return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
}

bool ChildProcess::killedBy(int signal_number) const noexcept {
  return !running_ && pid_ >= 0 && WIFSIGNALED(status_) && WTERMSIG(status_) == signal_number;
}

std::string ChildProcess::describeEnd() const {
  if (running_) {
    return "is still running";
  }
  if (WIFEXITED(status_)) {
    return "exited with status " + std::to_string(WEXITSTATUS(status_));
  }
  if (WIFSIGNALED(status_)) {
    return std::string("was killed by signal ") + strsignal(WTERMSIG(status_));
  }
  return "stopped";
}

int runToEnd(const std::vector<std::string>& argv, const ChildOptions& options) {
  ChildProcess child(argv, options);
  child.wait();
  return child.exitCode();
}

}  // namespace coop::runtime
