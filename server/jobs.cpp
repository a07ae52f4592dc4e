#include "server/jobs.h"

#include <google/protobuf/util/json_util.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/child_process.h"
#include "server/registry.h"

namespace hoi::srv {

namespace fs = std::filesystem;
using hoi::v1::Job;

namespace {

constexpr std::size_t kKeep = 100;           // finished jobs remembered
constexpr std::size_t kLogLines = 20;        // stderr lines kept per job
constexpr std::size_t kLineBytes = 300;      // ... each at most this long
constexpr std::size_t kMaxLine = 64 * 1024;  // a longer stdout line is not a progress event
constexpr std::size_t kMaxReport = 256 * 1024;
constexpr double kTermGraceS = 2.0;

std::int64_t unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
double mono_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool terminal(Job::State s) {
  return s == Job::SUCCEEDED || s == Job::FAILED || s == Job::CANCELLED;
}

/// Splits what a pipe delivered into lines; `partial` carries an unfinished line over.
template <class F>
void split_lines(std::string* partial, const char* data, std::size_t n, std::size_t cap,
                 F&& on_line) {
  for (std::size_t i = 0; i < n; ++i) {
    if (data[i] == '\n') {
      on_line(*partial);
      partial->clear();
    } else if (partial->size() < cap) {
      partial->push_back(data[i]);
    }
  }
}

std::string clip(std::string s) {
  if (s.size() > kLineBytes) {
    s.resize(kLineBytes);
    s += "...";
  }
  return s;
}

}  // namespace

JobRunner::JobRunner(JobsConfig config, std::string preprocess, std::string work_dir,
                     InstallFn install)
    : config_(std::move(config)),
      preprocess_(std::move(preprocess)),
      work_dir_(std::move(work_dir)),
      install_(std::move(install)) {
  // Leftovers of a daemon that died mid-job: their pairs were never registered.
  std::error_code ec;
  fs::remove_all(work_dir_, ec);
  fs::create_directories(work_dir_, ec);
  thread_ = std::thread([this] { run_loop(); });
}

JobRunner::~JobRunner() { shutdown(); }

void JobRunner::shutdown() {
  {
    std::lock_guard lock(mu_);
    if (stop_ && !thread_.joinable()) return;
    stop_ = true;
    for (const std::string& id : queue_) {
      if (Entry* e = find_locked(id)) {
        e->job.set_state(Job::CANCELLED);
        e->job.set_error("the daemon shut down before the job started");
        e->job.set_finished_unix_ms(unix_ms());
      }
    }
    queue_.clear();
    if (child_ > 0) ::kill(-child_, SIGKILL);  // the child leads its process group
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

JobRunner::Entry* JobRunner::find_locked(const std::string& id) {
  for (Entry& e : jobs_) {
    if (e.job.job_id() == id) return &e;
  }
  return nullptr;
}
const JobRunner::Entry* JobRunner::find_locked(const std::string& id) const {
  for (const Entry& e : jobs_) {
    if (e.job.job_id() == id) return &e;
  }
  return nullptr;
}

Result<std::string> JobRunner::submit(const hoi::v1::RegisterPairRequest& req) {
  std::lock_guard lock(mu_);
  if (stop_) return Status(StatusCode::kUnavailable, "the daemon is shutting down");
  for (const Entry& e : jobs_) {
    if (!terminal(e.job.state()) && e.job.pair_id() == req.pair_id()) {
      return Status(StatusCode::kAlreadyExists,
                    "job " + e.job.job_id() + " is already building pair '" + req.pair_id() + "'");
    }
  }
  const bool busy = child_ > 0 || !queue_.empty();
  if (busy && static_cast<int>(queue_.size()) >= config_.max_queued) {
    return Status(StatusCode::kResourceExhausted,
                  std::to_string(queue_.size()) + " jobs are already waiting (jobs.max_queued)");
  }
  // Forget the oldest finished jobs beyond kKeep.
  while (jobs_.size() >= kKeep) {
    auto it = jobs_.begin();
    while (it != jobs_.end() && !terminal(it->job.state())) ++it;
    if (it == jobs_.end()) break;
    jobs_.erase(it);
  }
  Entry e;
  e.req = req;
  e.job.set_job_id("job-" + std::to_string(next_id_++));
  e.job.set_pair_id(req.pair_id());
  e.job.set_state(Job::QUEUED);
  e.job.set_created_unix_ms(unix_ms());
  const std::string id = e.job.job_id();
  jobs_.push_back(std::move(e));
  queue_.push_back(id);
  cv_.notify_all();
  return id;
}

Result<Job> JobRunner::get(const std::string& id) const {
  std::lock_guard lock(mu_);
  const Entry* e = find_locked(id);
  if (e == nullptr)
    return not_found("no job '" + id + "' (jobs are forgotten when the daemon restarts)");
  return e->job;
}

Result<Job> JobRunner::cancel(const std::string& id) {
  std::lock_guard lock(mu_);
  Entry* e = find_locked(id);
  if (e == nullptr) return not_found("no job '" + id + "'");
  if (e->job.state() == Job::QUEUED) {
    std::erase(queue_, id);
    e->job.set_state(Job::CANCELLED);
    e->job.set_error("cancelled before it started");
    e->job.set_finished_unix_ms(unix_ms());
  } else if (e->job.state() == Job::RUNNING) {
    e->cancel_requested = true;  // the runner signals the child and reports the end
  }
  return e->job;
}

std::vector<Job> JobRunner::list() const {
  std::lock_guard lock(mu_);
  std::vector<Job> out;
  for (const Entry& e : jobs_) out.push_back(e.job);
  return out;
}

std::map<Job::State, int> JobRunner::counts() const {
  std::lock_guard lock(mu_);
  std::map<Job::State, int> out{{Job::QUEUED, 0},
                                {Job::RUNNING, 0},
                                {Job::SUCCEEDED, 0},
                                {Job::FAILED, 0},
                                {Job::CANCELLED, 0}};
  for (const Entry& e : jobs_) ++out[e.job.state()];
  return out;
}

void JobRunner::run_loop() {
  for (;;) {
    std::string id;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      id = queue_.front();
      queue_.pop_front();
    }
    run_one(id);
  }
}

void JobRunner::run_one(const std::string& id) {
  hoi::v1::RegisterPairRequest req;
  {
    std::lock_guard lock(mu_);
    Entry* e = find_locked(id);
    if (e == nullptr || e->job.state() != Job::QUEUED) return;
    e->job.set_state(Job::RUNNING);
    e->job.set_started_unix_ms(unix_ms());
    req = e->req;
  }
  const std::string dir = work_dir_ + "/" + id;
  std::error_code ec;
  fs::create_directories(dir, ec);
  auto finish = [&](Job::State state, const std::string& error) {
    std::lock_guard lock(mu_);
    if (Entry* e = find_locked(id)) {
      e->job.set_state(state);
      if (!error.empty()) e->job.set_error(error);
      e->job.set_finished_unix_ms(unix_ms());
    }
  };
  if (ec) {
    finish(Job::FAILED, "cannot create the job directory " + dir + ": " + ec.message());
    return;
  }
  spdlog::info("job {}: building pair '{}' with {}", id, req.pair_id(), preprocess_);
  supervise(id, req, dir);

  // The report, whatever happened (a failed stage still writes what it measured).
  if (std::ifstream in(dir + "/report.json", std::ios::binary); in) {
    std::string report(kMaxReport, '\0');
    in.read(report.data(), static_cast<std::streamsize>(report.size()));
    report.resize(static_cast<std::size_t>(in.gcount()));
    std::lock_guard lock(mu_);
    if (Entry* e = find_locked(id)) e->job.set_report_json(report);
  }
  Job snapshot;
  bool cancelled = false, stopping = false;
  {
    std::lock_guard lock(mu_);
    Entry* e = find_locked(id);
    snapshot = e->job;
    cancelled = e->cancel_requested;
    stopping = stop_;
  }
  if (cancelled || stopping) {
    finish(Job::CANCELLED, stopping ? "the daemon shut down while the job ran" : "cancelled");
  } else if (!snapshot.error().empty()) {
    finish(Job::FAILED, "");
  } else {
    auto pair = install_(req, dir + "/out.hoimap");
    if (!pair.ok()) {
      finish(Job::FAILED, "the finished map was not installed: " + pair.status().message());
    } else {
      {
        std::lock_guard lock(mu_);
        if (Entry* e = find_locked(id)) *e->job.mutable_pair() = *pair;
      }
      finish(Job::SUCCEEDED, "");
    }
  }
  fs::remove_all(dir, ec);
  const Job done = *get(id);
  if (done.state() == Job::SUCCEEDED) {
    spdlog::info("job {}: pair '{}' built and installed ({:.1f} s)", id, req.pair_id(),
                 static_cast<double>(done.finished_unix_ms() - done.started_unix_ms()) / 1000.0);
  } else {
    spdlog::warn("job {}: pair '{}' {}: {}", id, req.pair_id(), Job::State_Name(done.state()),
                 done.error());
  }
}

void JobRunner::supervise(const std::string& id, const hoi::v1::RegisterPairRequest& req,
                          const std::string& dir) {
  auto set_error = [&](const std::string& error, int exit_code) {
    std::lock_guard lock(mu_);
    if (Entry* e = find_locked(id)) {
      e->job.set_error(error);
      e->job.set_exit_code(exit_code);
    }
  };
  std::string spec = req.spec_path();
  if (!req.spec_yaml().empty()) {
    spec = dir + "/spec.yaml";
    if (Status s = write_file_atomically(spec, req.spec_yaml()); !s.ok()) {
      set_error(s.message(), 0);
      return;
    }
  }
  std::vector<std::string> args = {preprocess_,      "pair",
                                   "--spec",         spec,
                                   "--out",          dir + "/out.hoimap",
                                   "--report",       dir + "/report.json",
                                   "--progress=json"};
  if (req.allow_folds()) args.push_back("--allow-folds");
  if (req.allow_unfaithful()) args.push_back("--allow-unfaithful");
  ChildOptions options;
  options.output = ChildOptions::Output::kPipe;
  options.stdin_null = true;
  options.working_dir = dir;
  options.own_process_group = true;  // cancelling reaches whatever the tool starts
  options.die_with_parent = true;
  options.niceness = config_.nice;
  auto spawned = ChildProcess::spawn(args, options);
  if (!spawned.ok()) {
    set_error(spawned.status().message(), 0);
    return;
  }
  ChildProcess& child = *spawned;
  {
    std::lock_guard lock(mu_);
    child_ = child.pid();
    if (stop_) child.kill(SIGKILL);
  }

  const double start = mono_s();
  const double deadline = start + config_.time_limit_s;
  double term_sent = -1;
  bool timed_out = false, killed = false;
  std::string out_partial, err_partial, tool_error;
  std::deque<std::string> tail;
  // The child's two pipes and its exit, in one poll: nothing waits by sleeping.
  pollfd fds[3] = {
      {child.stdout_fd(), POLLIN, 0}, {child.stderr_fd(), POLLIN, 0}, {child.exit_fd(), POLLIN, 0}};
  int open_fds = 2;
  char buf[4096];
  auto on_stdout = [&](const std::string& line) {
    // A typed message, not google.protobuf.Struct: Struct's Map is header code whose layout
    // differs between sanitizer-instrumented code and the uninstrumented libprotobuf.
    hoi::v1::PreprocessProgress ev;
    google::protobuf::util::JsonParseOptions opt;
    opt.ignore_unknown_fields = true;
    if (line.empty() || !google::protobuf::util::JsonStringToMessage(line, &ev, opt).ok()) return;
    std::lock_guard lock(mu_);
    Entry* e = find_locked(id);
    if (e == nullptr) return;
    if (ev.stage() == "error") {
      tool_error =
          ev.failed_stage().empty() ? ev.message() : ev.failed_stage() + ": " + ev.message();
      return;
    }
    e->job.set_stage(clip(ev.stage()));
    e->job.set_fraction(std::clamp(ev.fraction(), 0.0, 1.0));
    e->job.set_message(clip(ev.message()));
  };
  auto on_stderr = [&](const std::string& line) {
    if (line.empty()) return;
    // The progress bar redraws with \r; keep the last state of the line.
    const std::size_t cr = line.rfind('\r');
    tail.push_back(clip(cr == std::string::npos ? line : line.substr(cr + 1)));
    while (tail.size() > kLogLines) tail.pop_front();
    std::lock_guard lock(mu_);
    if (Entry* e = find_locked(id)) {
      e->job.clear_log_tail();
      for (const std::string& l : tail) e->job.add_log_tail(l);
    }
  };
  bool reaped = false;
  while (!reaped) {
    const double now = mono_s();
    bool cancel = false;
    {
      std::lock_guard lock(mu_);
      const Entry* e = find_locked(id);
      cancel = (e != nullptr && e->cancel_requested) || stop_;
    }
    if (cancel && term_sent < 0) {
      child.kill(SIGTERM);
      term_sent = now;
    }
    if (!killed && ((term_sent >= 0 && now - term_sent > kTermGraceS) || now > deadline)) {
      timed_out = now > deadline && term_sent < 0;
      child.kill(SIGKILL);
      killed = true;
    }
    // Woken by output, the child's exit, or every 100 ms to look at cancel requests and the
    // time limit.
    const int n = ::poll(fds, 3, 100);
    if (n < 0 && errno != EINTR) break;
    for (int k = 0; k < 2 && n > 0; ++k) {
      if (fds[k].fd < 0 || (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t got = ::read(fds[k].fd, buf, sizeof buf);
      if (got > 0) {
        if (k == 0) {
          split_lines(&out_partial, buf, static_cast<std::size_t>(got), kMaxLine, on_stdout);
        } else {
          split_lines(&err_partial, buf, static_cast<std::size_t>(got), kMaxLine, on_stderr);
        }
      } else if (got == 0 || (errno != EINTR && errno != EAGAIN)) {
        fds[k].fd = -1;  // closed by close_output() below
        --open_fds;
      }
    }
    // Once it has exited, its exit no longer wakes the poll (the pipes may still be draining).
    if (n > 0 && (fds[2].revents & POLLIN) != 0) fds[2].fd = -1;
    // Reaped once its output is drained (or it was killed: a grandchild may hold the pipes).
    if ((open_fds == 0 || killed) && child.try_wait()) reaped = true;
  }
  child.close_output();
  if (!err_partial.empty()) on_stderr(err_partial);
  {
    std::lock_guard lock(mu_);
    child_ = -1;
  }
  if (!reaped) {
    child.kill(SIGKILL);
    child.wait_for();
  }
  const int code = child.exit_code();
  if (timed_out) {
    set_error("hoi-preprocess exceeded the time limit of " +
                  std::to_string(static_cast<int>(config_.time_limit_s)) +
                  " s (jobs.time_limit_s) and was killed",
              code);
  } else if (code != 0) {
    std::string why = tool_error;
    if (why.empty() && !tail.empty()) why = tail.back();
    if (code < 0) {
      why = std::string("hoi-preprocess was killed by signal ") + std::to_string(-code) + " (" +
            ::strsignal(-code) + ")" + (why.empty() ? "" : "; last words: " + why);
    } else if (code == 3 && why.empty()) {
      why = "the map has inverted tets (RegisterPair.allow_folds writes it anyway)";
    } else if (code == 4 && why.empty()) {
      why =
          "the map does not follow the raw target where people touch it "
          "(RegisterPair.allow_unfaithful writes it "
          "anyway)";
    } else if (why.empty()) {
      why = "hoi-preprocess exited with code " + std::to_string(code);
    }
    set_error(why, code);
  } else {
    std::lock_guard lock(mu_);
    if (Entry* e = find_locked(id)) e->job.set_exit_code(0);
  }
}

}  // namespace hoi::srv
