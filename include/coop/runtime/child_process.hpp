#pragma once
// The one way this project starts another program: fork and exec, with only async-signal-safe
// calls between them (Fast DDS may have started threads in the parent), an exec failure
// reported back as an error rather than as a child that exits 127, a parent-death signal so
// that no child outlives the thread that started it, and a handle that stops and reaps its
// child should it go away while the child still runs. No shell is involved: arguments are
// passed as they are, whatever quotes or spaces they hold.

#include <sys/types.h>

#include <csignal>
#include <stdexcept>
#include <string>
#include <vector>

namespace coop::runtime {

struct ChildOptions {
  std::string output_path;  // stdout (and stderr with with_stderr) go here; "": this program's
  bool with_stderr = false;
  /// Sent to the child by the kernel when the thread that started it ends, even by SIGKILL.
  int parent_death_signal = SIGTERM;
};

/// The program could not be started (not found, not executable, ...): its name and why.
class SpawnError : public std::runtime_error {
 public:
  SpawnError(const std::string& program, int error);
};

class ChildProcess {
 public:
  /// Seconds between SIGTERM and SIGKILL when a running child's handle goes away.
  static constexpr double kStopGrace_s = 2.0;

  /// Starts argv[0] (looked up on PATH when it has no '/') with the rest as its arguments.
  /// Throws SpawnError when it cannot be started, std::runtime_error when the output file
  /// cannot be written.
  explicit ChildProcess(const std::vector<std::string>& argv, const ChildOptions& options = {});
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  pid_t pid() const noexcept { return pid_; }
  /// Sends `signal_number` while the child runs; nothing once it has ended.
  void signal(int signal_number) const noexcept;
  /// Non-blocking: true once the child has ended (and been reaped).
  bool ended() noexcept;
  /// Waits up to timeout_s for the end; true if it came.
  bool waitFor(double timeout_s) noexcept;
  /// Blocks until the child has ended (and been reaped).
  void wait() noexcept;
  /// SIGTERM, then SIGKILL after grace_s; returns once the child is reaped.
  void stop(double grace_s) noexcept;

  /// As a shell reports it: the exit status, or 128 + the signal that killed it.
  int exitCode() const noexcept;
  bool succeeded() const noexcept { return exitCode() == 0; }
  /// True when `signal_number` killed it.
  bool killedBy(int signal_number) const noexcept;
  /// "exited with status 3", "was killed by signal Killed".
  std::string describeEnd() const;

 private:
  pid_t pid_ = -1;
  bool running_ = false;
  int status_ = 0;  // waitpid's, once ended
};

/// Runs argv to its end and returns its exit code (as ChildProcess::exitCode).
int runToEnd(const std::vector<std::string>& argv, const ChildOptions& options = {});

}  // namespace coop::runtime
