// ChildProcess: exit codes and signals come back, a wait ends at its deadline (and not
// before the child does), output reaches pipes or a log file, a group kill reaches the
// grandchildren, and an unstartable program shows as 127.
#include "server/child_process.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hoi::srv {
namespace {

using Clock = std::chrono::steady_clock;

std::string read_all(int fd) {
  std::string out;
  char buf[256];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  return out;
}

bool process_exists(pid_t pid) { return ::kill(pid, 0) == 0 || errno != ESRCH; }

TEST(ChildProcess, ExitCodesAndSignals) {
  EXPECT_EQ(*run_child({"/bin/sh", "-c", "exit 3"}, {}, 10), 3);
  EXPECT_EQ(*run_child({"/bin/sh", "-c", "true"}, {}, 10), 0);
  EXPECT_EQ(*run_child({"/bin/sh", "-c", "kill -TERM $$"}, {}, 10), -SIGTERM);
  EXPECT_EQ(*run_child({"/nonexistent/tool"}, {}, 10), 127);
  ChildOptions path;
  path.search_path = true;
  EXPECT_EQ(*run_child({"sh", "-c", "exit 4"}, path, 10), 4);
  EXPECT_FALSE(ChildProcess::spawn({}).ok());
}

TEST(ChildProcess, WaitEndsAtTheDeadlineOrWhenTheChildExits) {
  auto c = ChildProcess::spawn({"/bin/sleep", "1000"});
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  const pid_t pid = c->pid();
  EXPECT_FALSE(c->try_wait());
  const auto t0 = Clock::now();
  EXPECT_FALSE(c->wait_for(0.2));
  EXPECT_GE(Clock::now() - t0, std::chrono::milliseconds(150));
  EXPECT_TRUE(c->running());
  c->kill(SIGTERM);
  EXPECT_TRUE(c->wait_for(10));
  EXPECT_EQ(c->exit_code(), -SIGTERM);
  EXPECT_FALSE(c->running());
  EXPECT_FALSE(process_exists(pid));
  auto r = run_child({"/bin/sleep", "1000"}, {}, 0.1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded);
}

TEST(ChildProcess, OutputToPipesOrALogFile) {
  ChildOptions pipes;
  pipes.output = ChildOptions::Output::kPipe;
  pipes.stdin_null = true;
  auto c = ChildProcess::spawn({"/bin/sh", "-c", "echo out; echo err >&2; cat; pwd"}, pipes);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(read_all(c->stdout_fd()), "out\n" + std::filesystem::current_path().string() + "\n");
  EXPECT_EQ(read_all(c->stderr_fd()), "err\n");
  EXPECT_TRUE(c->wait_for(10));
  EXPECT_EQ(c->exit_code(), 0);

  const std::string dir =
      ::testing::TempDir() + "/child_process_test_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  ChildOptions log;
  log.output = ChildOptions::Output::kLogFile;
  log.log_path = dir + "/log.txt";
  log.working_dir = dir;
  EXPECT_EQ(*run_child({"/bin/sh", "-c", "echo one; echo two >&2; pwd"}, log, 10), 0);
  EXPECT_EQ(*run_child({"/bin/sh", "-c", "echo three"}, log, 10), 0);
  std::ifstream in(log.log_path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "one\ntwo\n" + std::filesystem::canonical(dir).string() + "\nthree\n");
  ChildOptions nowhere = log;
  nowhere.working_dir = dir + "/missing";
  EXPECT_EQ(*run_child({"/bin/true"}, nowhere, 10), 126);
  std::filesystem::remove_all(dir);
}

TEST(ChildProcess, GroupKillReachesGrandchildren) {
  ChildOptions group;
  group.own_process_group = true;
  group.output = ChildOptions::Output::kPipe;
  auto c = ChildProcess::spawn({"/bin/sh", "-c", "sleep 1000 & echo $!; wait"}, group);
  ASSERT_TRUE(c.ok());
  std::string line;
  char ch = 0;
  while (::read(c->stdout_fd(), &ch, 1) == 1 && ch != '\n') line += ch;
  const pid_t grandchild = static_cast<pid_t>(std::stol(line));
  EXPECT_EQ(::getpgid(grandchild), c->pid());
  // A pidfd of the grandchild turns readable when it ends (whoever its parent is).
  const int grandchild_fd = static_cast<int>(::syscall(SYS_pidfd_open, grandchild, 0));
  ASSERT_GE(grandchild_fd, 0);
  c->kill(SIGKILL);
  EXPECT_TRUE(c->wait_for(10));
  EXPECT_EQ(c->exit_code(), -SIGKILL);
  pollfd p{grandchild_fd, POLLIN, 0};
  EXPECT_EQ(::poll(&p, 1, 10000), 1) << "the grandchild outlived its group's kill";
  ::close(grandchild_fd);
}

TEST(ChildProcess, DestructorKillsAndReaps) {
  pid_t pid = -1;
  {
    auto c = ChildProcess::spawn({"/bin/sleep", "1000"});
    ASSERT_TRUE(c.ok());
    pid = c->pid();
    ChildProcess moved = std::move(*c);
    EXPECT_FALSE(c->running());
    EXPECT_TRUE(moved.running());
  }
  EXPECT_FALSE(process_exists(pid));
}

}  // namespace
}  // namespace hoi::srv
