#include "server/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

#include "core/common/errno_text.h"

namespace hoi::srv {

namespace {

void close_fd(int* fd) {
  if (*fd >= 0) ::close(*fd);
  *fd = -1;
}

int decode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status); }

// Debian 12's <sys/pidfd.h> declares pidfd_open without C linkage; the system call is direct.
int open_pidfd(pid_t pid) { return static_cast<int>(::syscall(SYS_pidfd_open, pid, 0)); }

}  // namespace

Result<ChildProcess> ChildProcess::spawn(const std::vector<std::string>& args,
                                         const ChildOptions& options) {
  if (args.empty()) return invalid_argument("no program to run");
  // Everything the child needs is made before fork: after it, only async-signal-safe calls.
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  argv.reserve(copy.size() + 1);
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  int out[2] = {-1, -1}, err[2] = {-1, -1};
  auto close_all = [&] {
    for (int* fd : {&out[0], &out[1], &err[0], &err[1]}) close_fd(fd);
  };
  if (options.output == ChildOptions::Output::kPipe &&
      (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0)) {
    const std::string why = errno_text(errno);
    close_all();
    return Status(StatusCode::kUnavailable, "pipe: " + why);
  }
  int log_fd = -1;
  if (options.output == ChildOptions::Output::kLogFile) {
    log_fd = ::open(options.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0)
      return Status(StatusCode::kUnavailable,
                    "cannot open " + options.log_path + ": " + errno_text(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (options.own_process_group) ::setpgid(0, 0);
    if (options.die_with_parent) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
    }
    sigset_t none;
    sigemptyset(&none);
    // NOLINTNEXTLINE(concurrency-mt-unsafe): the forked child has one thread
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    ::sigaction(SIGPIPE, &dfl, nullptr);
    if (options.niceness != 0) ::setpriority(PRIO_PROCESS, 0, options.niceness);
    if (options.stdin_null) {
      const int null_fd = ::open("/dev/null", O_RDONLY);
      if (null_fd >= 0) ::dup2(null_fd, 0);
    }
    if (out[1] >= 0) ::dup2(out[1], 1);
    if (err[1] >= 0) ::dup2(err[1], 2);
    if (log_fd >= 0) {
      ::dup2(log_fd, 1);
      ::dup2(log_fd, 2);
    }
    if (!options.working_dir.empty() && ::chdir(options.working_dir.c_str()) != 0) ::_exit(126);
    if (options.search_path) {
      ::execvp(argv[0], argv.data());
    } else {
      ::execv(argv[0], argv.data());
    }
    static constexpr char kMsg[] = "cannot execute the program\n";
    (void)!::write(2, kMsg, sizeof kMsg - 1);
    ::_exit(127);
  }
  const int fork_errno = errno;
  close_fd(&out[1]);
  close_fd(&err[1]);
  close_fd(&log_fd);
  if (pid < 0) {
    close_all();
    return Status(StatusCode::kUnavailable, std::string("fork: ") + errno_text(fork_errno));
  }
  // Also here, so a kill of the group right away cannot miss it.
  if (options.own_process_group) ::setpgid(pid, pid);
  ChildProcess c;
  c.pid_ = pid;
  c.group_ = options.own_process_group;
  c.out_fd_ = out[0];
  c.err_fd_ = err[0];
  // Not reaped yet, so the pid cannot have been reused: the pidfd names this child.
  c.pid_fd_ = open_pidfd(pid);
  if (c.pid_fd_ < 0) {
    const std::string why = errno_text(errno);
    return Status(StatusCode::kUnavailable, "pidfd_open: " + why);  // the destructor kills it
  }
  return c;
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept { *this = std::move(other); }

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    reset();
    pid_ = std::exchange(other.pid_, -1);
    pid_fd_ = std::exchange(other.pid_fd_, -1);
    out_fd_ = std::exchange(other.out_fd_, -1);
    err_fd_ = std::exchange(other.err_fd_, -1);
    group_ = other.group_;
    exit_code_ = other.exit_code_;
  }
  return *this;
}

ChildProcess::~ChildProcess() { reset(); }

void ChildProcess::reset() {
  if (pid_ > 0) {
    kill(SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
  close_fd(&pid_fd_);
  close_output();
}

void ChildProcess::close_output() {
  close_fd(&out_fd_);
  close_fd(&err_fd_);
}

void ChildProcess::kill(int sig) const {
  if (pid_ <= 0) return;
  if (group_) ::kill(-pid_, sig);
  ::kill(pid_, sig);
}

bool ChildProcess::wait_for(double timeout_s) {
  if (pid_ <= 0) return true;
  using Clock = std::chrono::steady_clock;
  const bool forever = !std::isfinite(timeout_s);
  const auto deadline = Clock::now() + std::chrono::microseconds(
                                           forever ? 0 : static_cast<long long>(timeout_s * 1e6));
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exit_code_ = decode(status);
      pid_ = -1;
      close_fd(&pid_fd_);
      return true;
    }
    if (r < 0 && errno != EINTR) {  // not our child any more (reaped elsewhere)
      pid_ = -1;
      close_fd(&pid_fd_);
      return true;
    }
    int wait_ms = -1;
    if (!forever) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return false;
      wait_ms = static_cast<int>(std::min<long long>(left, 1 << 30));
    }
    pollfd p{pid_fd_, POLLIN, 0};
    if (::poll(&p, 1, wait_ms) < 0 && errno != EINTR) return false;
  }
}

Result<int> run_child(const std::vector<std::string>& args, const ChildOptions& options,
                      double timeout_s) {
  HOI_ASSIGN_OR_RETURN(ChildProcess child, ChildProcess::spawn(args, options));
  if (!child.wait_for(timeout_s)) {
    child.kill(SIGKILL);
    child.wait_for();
    return Status(StatusCode::kDeadlineExceeded, args[0] + " did not finish within " +
                                                     std::to_string(static_cast<int>(timeout_s)) +
                                                     " s and was killed");
  }
  return child.exit_code();
}

}  // namespace hoi::srv
