#pragma once
/// \file
/// A child process: started with fork/exec, its output to pipes, a log file or inherited,
/// signalled (alone or with its whole process group), and waited for with a deadline on a
/// pidfd, so a wait is an event wait and never a sleep. The daemon runs hoi-preprocess through
/// it (background jobs, the demo bootstrap), and the integration tests run the daemon and the
/// tools through it.
///
/// Thread safety: one ChildProcess is used from one thread at a time; kill() may be called
/// from another thread while a wait is under way (it only sends a signal).

#include <sys/types.h>

#include <limits>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace hoi::srv {

struct ChildOptions {
  /// Where the child's stdout and stderr go.
  enum class Output {
    kInherit,  ///< the parent's
    kPipe,     ///< two pipes, read through stdout_fd() / stderr_fd()
    kLogFile,  ///< both appended to `log_path`
  };
  Output output = Output::kInherit;
  std::string log_path;      ///< kLogFile: the file (created if missing)
  bool stdin_null = false;   ///< stdin from /dev/null (else the parent's)
  std::string working_dir;   ///< empty: the parent's
  bool search_path = false;  ///< args[0] is looked up in PATH (execvp); else it is a path
  /// The child leads its own process group, and kill() signals the whole group (a shell and
  /// what it started).
  bool own_process_group = false;
  bool die_with_parent = false;  ///< SIGKILL when the parent dies (PR_SET_PDEATHSIG)
  int niceness = 0;              ///< setpriority of the child, 0-19
};

class ChildProcess {
 public:
  /// Starts `args` (args[0] the program). The child's exec failing shows as exit code 127.
  static Result<ChildProcess> spawn(const std::vector<std::string>& args,
                                    const ChildOptions& options = {});

  ChildProcess() = default;
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// A child still running is killed (SIGKILL, with its group if it leads one) and reaped.
  ~ChildProcess();

  /// The child's pid, or -1 once reaped (or for a default-constructed one).
  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }
  /// The read ends of the child's stdout and stderr (Output::kPipe), else -1. Owned here:
  /// close_output() or the destructor closes them.
  int stdout_fd() const { return out_fd_; }
  int stderr_fd() const { return err_fd_; }
  void close_output();
  /// The pidfd: readable once the child has exited (for a caller's own poll()), or -1.
  int exit_fd() const { return pid_fd_; }

  /// Sends `sig` to the child (and its group with own_process_group). No-op once reaped.
  void kill(int sig) const;
  /// Waits until the child exits, at most `timeout_s`; true if it exited (and was reaped).
  bool wait_for(double timeout_s = std::numeric_limits<double>::infinity());
  /// Reaps the child if it has exited; true if it has.
  bool try_wait() { return wait_for(0.0); }
  /// After a successful wait: the exit status (0-255), or -N when killed by signal N.
  int exit_code() const { return exit_code_; }

 private:
  void reset();
  pid_t pid_ = -1;
  int pid_fd_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  bool group_ = false;
  int exit_code_ = -1;
};

/// Runs `args` to completion within `timeout_s` (else killed): its exit code (as exit_code()),
/// or an error when it could not be started or did not finish in time.
Result<int> run_child(const std::vector<std::string>& args, const ChildOptions& options,
                      double timeout_s);

}  // namespace hoi::srv
