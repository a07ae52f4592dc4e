#include "tests/server/daemon_harness.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

namespace hoi::test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
std::string temp_root() {
  const char* t = std::getenv("TMPDIR");
  return t != nullptr && *t != '\0' ? t : "/tmp";
}
}  // namespace

bool wait_until(const std::function<bool()>& done, double timeout_s, double poll_s) {
  const auto deadline =
      Clock::now() + std::chrono::microseconds(static_cast<long long>(timeout_s * 1e6));
  for (;;) {
    if (done()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long long>(poll_s * 1e6)));
  }
}

srv::ChildProcess spawn_process(const std::vector<std::string>& args, const std::string& log_path) {
  srv::ChildOptions options;
  if (!log_path.empty()) {
    options.output = srv::ChildOptions::Output::kLogFile;
    options.log_path = log_path;
  }
  auto child = srv::ChildProcess::spawn(args, options);
  EXPECT_TRUE(child.ok()) << child.status().to_string();
  return child.ok() ? std::move(*child) : srv::ChildProcess();
}

int wait_process(srv::ChildProcess& child, double timeout_s) {
  if (!child.running()) return child.exit_code();
  if (child.wait_for(timeout_s)) return child.exit_code();
  child.kill(SIGKILL);
  child.wait_for();
  return -1000;
}

int run_process(const std::vector<std::string>& args, double timeout_s,
                const std::string& log_path) {
  srv::ChildProcess child = spawn_process(args, log_path);
  return child.running() ? wait_process(child, timeout_s) : -1000;
}

const TestAssets& test_assets() {
  static TestAssets assets;
  static std::once_flag once;
  std::call_once(once, [] {
    // Built once per build of hoi-preprocess and shared by every test process (ctest runs each
    // test in its own process, several at a time): a lock file serializes the first build.
    std::error_code ec;
    const auto stamp = fs::last_write_time(HOI_PREPROCESS_BIN, ec).time_since_epoch().count();
    assets.dir = std::string(HOI_BINARY_DIR) + "/tests/daemon_assets_" + std::to_string(stamp);
    fs::create_directories(assets.dir);
    const int lock = ::open((assets.dir + ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    struct Unlock {
      int fd;
      ~Unlock() {
        if (fd >= 0) ::close(fd);  // releases the flock
      }
    } unlock{lock};
    assets.remote_chair = assets.dir + "/remote_chair.obj";
    assets.local_chair = assets.dir + "/local_chair.obj";
    assets.map = assets.dir + "/chairs.hoimap";
    assets.sit_bvh = assets.dir + "/sit.bvh";
    assets.identity_map = assets.dir + "/identity.hoimap";
    if (fs::exists(assets.dir + "/complete")) return;
    const std::string log = assets.dir + "/preprocess.log";
    const std::string bin = HOI_PREPROCESS_BIN;
    run_process({bin, "template", "chair", "--out", assets.remote_chair}, 60, log);
    run_process({bin, "template", "chair", "--out", assets.local_chair, "--seat-height", "0.38",
                 "--seat-width", "0.56", "--back-angle", "0.3"},
                60, log);
    run_process({bin, "build-map", "--source", assets.remote_chair, "--target", assets.local_chair,
                 "--floor", "--out", assets.map},
                300, log);
    run_process({bin, "build-map", "--source", assets.remote_chair, "--target", assets.remote_chair,
                 "--floor", "--out", assets.identity_map},
                300, log);
    if (run_process(
            {bin, "template", "sit-motion", "--out", assets.sit_bvh, "--seat-height", "0.45"}, 60,
            log) == 0 &&
        fs::exists(assets.map) && fs::exists(assets.identity_map)) {
      std::ofstream(assets.dir + "/complete") << "ok\n";
    }
  });
  return assets;
}

std::string http_exchange(const std::string& host_port, const std::string& request) {
  namespace asio = boost::asio;
  try {
    asio::io_context io;
    asio::ip::tcp::socket s(io);
    const auto colon = host_port.rfind(':');
    s.connect(asio::ip::tcp::endpoint(
        asio::ip::make_address(host_port.substr(0, colon)),
        static_cast<std::uint16_t>(std::stoi(host_port.substr(colon + 1)))));
    asio::write(s, asio::buffer(request));
    std::string out;
    boost::system::error_code ec;
    asio::read(s, asio::dynamic_buffer(out), ec);
    return out;
  } catch (const std::exception&) {
    return "";
  }
}

std::string http_get(const std::string& host_port, const std::string& target) {
  return http_exchange(host_port, "GET " + target + " HTTP/1.1\r\nHost: " + host_port +
                                      "\r\nConnection: close\r\n\r\n");
}

HttpResponse http_call(const std::string& host_port, const std::string& method,
                       const std::string& target, const std::vector<std::string>& headers,
                       const std::string& body) {
  std::string req =
      method + " " + target + " HTTP/1.1\r\nHost: " + host_port + "\r\nConnection: close\r\n";
  for (const auto& h : headers) req += h + "\r\n";
  req += "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
  const std::string out = http_exchange(host_port, req);
  HttpResponse r;
  const auto end = out.find("\r\n\r\n");
  if (out.rfind("HTTP/1.1 ", 0) != 0 || end == std::string::npos) return r;
  r.status = std::stoi(out.substr(9, 3));
  std::istringstream head(out.substr(0, end));
  std::string line;
  while (std::getline(head, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::string lower = line;
    for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (lower.rfind("content-type:", 0) == 0) r.content_type = line.substr(line.find(':') + 2);
  }
  r.body = out.substr(end + 4);
  return r;
}

Result<std::unique_ptr<Daemon>> Daemon::start(const std::string& name, const std::string& yaml,
                                              double timeout_s, bool fresh) {
  std::unique_ptr<Daemon> d(new Daemon());
  d->dir_ =
      (fs::path(temp_root()) / ("hoi_daemon_" + name + "_" + std::to_string(getpid()))).string();
  if (fresh) fs::remove_all(d->dir_);
  fs::create_directories(d->dir_);
  fs::remove(d->dir_ + "/ready");
  const std::string config = d->dir_ + "/room.yaml";
  {
    std::ofstream out(config);
    out << "listen:\n  ingest_tcp: 127.0.0.1:0\n  ingest_udp: 127.0.0.1:0\n  subscribe_tcp: "
           "127.0.0.1:0\n"
           "  http: 127.0.0.1:0\nstore: store\n"
        << yaml;
  }
  d->log_path_ = d->dir_ + "/daemon.log";
  const std::string ready = d->dir_ + "/ready";
  // The daemon's jobs and demo bootstrap run the same hoi-preprocess as the tests.
  ::setenv("HOI_PREPROCESS", HOI_PREPROCESS_BIN, 1);
  d->child_ =
      spawn_process({HOI_SERVERD_BIN, "--config", config, "--ready-file", ready}, d->log_path_);
  if (!d->child_.running())
    return Status(StatusCode::kUnavailable, "cannot start " + std::string(HOI_SERVERD_BIN));
  // The daemon writes the ready file (by rename, so it appears whole) once every listener is up.
  const bool ready_or_exited =
      wait_until([&] { return fs::exists(ready) || d->child_.try_wait(); }, timeout_s, 0.005);
  if (!d->child_.running()) {
    return Status(StatusCode::kUnavailable, "the daemon exited before it was ready: " + d->log());
  }
  if (!ready_or_exited)
    return Status(StatusCode::kDeadlineExceeded, "the daemon was not ready in time: " + d->log());
  std::ifstream in(ready);
  std::string role, ep;
  while (in >> role >> ep) d->endpoints_[role] = ep;
  return d;
}

Daemon::~Daemon() = default;  // the ChildProcess kills and reaps a daemon still running

std::uint16_t Daemon::port(const std::string& role) const {
  const std::string& e = endpoints_.at(role);
  return static_cast<std::uint16_t>(std::stoi(e.substr(e.rfind(':') + 1)));
}

int Daemon::stop(double timeout_s) {
  if (!child_.running()) return -1;
  child_.kill(SIGTERM);
  return wait_process(child_, timeout_s);
}

void Daemon::kill_hard() {
  child_.kill(SIGKILL);
  child_.wait_for();
}

void Daemon::signal(int sig) const { child_.kill(sig); }

bool Daemon::alive() { return !child_.try_wait(); }

std::string Daemon::log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double Daemon::metric(const std::string& name) const {
  const std::string text = http_get(endpoints_.at("http"), "/metrics");
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.size() > name.size() && line.compare(0, name.size(), name) == 0 &&
        line[name.size()] == ' ') {
      return std::stod(line.substr(name.size() + 1));
    }
  }
  return -1;
}

bool Daemon::wait_metric(const std::string& name, double value, double timeout_s) const {
  return wait_until([&] { return metric(name) >= value; }, timeout_s);
}

}  // namespace hoi::test
