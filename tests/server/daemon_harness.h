#pragma once
// Runs the real hoi-serverd binary for integration tests: writes a room.yaml with port 0
// everywhere, starts the daemon with --ready-file, waits for that file (with a deadline), and
// reads the kernel-chosen ports back. Also runs the other tools as child processes.
#include <sys/types.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "server/child_process.h"

namespace hoi::test {

/// Waits until `done()` is true or `timeout_s` has passed; true if it became true. For what the
/// test can only observe by asking (a metric over HTTP, a job's state): `done` is asked every
/// `poll_s`. Every wait of the daemon tests goes through here or through a blocking read with
/// a deadline; none sleeps a fixed time hoping that something has happened.
bool wait_until(const std::function<bool()>& done, double timeout_s, double poll_s = 0.01);

/// Runs `args` to completion (stdout and stderr to `log_path` if given); the exit code (-N
/// when killed by signal N), or -1000 when it did not finish within `timeout_s` (it is
/// killed) or could not be started.
int run_process(const std::vector<std::string>& args, double timeout_s,
                const std::string& log_path = "");
/// Starts `args` in the background (stdout and stderr to `log_path`); a test failure if it
/// cannot be started. A child the test forgets is killed when its ChildProcess goes.
srv::ChildProcess spawn_process(const std::vector<std::string>& args, const std::string& log_path);
/// Waits for `child`; its exit code, or -1000 on timeout (then it is killed).
int wait_process(srv::ChildProcess& child, double timeout_s);

/// Template chairs and their map, built once per test binary with hoi-preprocess.
struct TestAssets {
  std::string dir, remote_chair, local_chair, map, sit_bvh;
  std::string identity_map;  ///< the remote chair onto itself (a second, different map)
};
const TestAssets& test_assets();

/// Sends `request` (a whole HTTP/1.1 request, sent as is) to 127.0.0.1 and returns everything
/// the server answered until it closed, or "" if it could not connect.
std::string http_exchange(const std::string& host_port, const std::string& request);
/// A plain HTTP GET on 127.0.0.1; the status line + headers + body, or "" on failure.
std::string http_get(const std::string& host_port, const std::string& target);

struct HttpResponse {
  int status = 0;  ///< 0: no response
  std::string content_type, body;
};
/// One HTTP/1.1 request with `headers` ("Name: value"); the parsed response.
HttpResponse http_call(const std::string& host_port, const std::string& method,
                       const std::string& target, const std::vector<std::string>& headers,
                       const std::string& body);

class Daemon {
 public:
  /// `yaml` is the room config minus `listen:` and `store:` (added here with port 0).
  /// `fresh`: start from an empty directory; false keeps the directory (and store) of an
  /// earlier daemon of the same name, to test restarts.
  static Result<std::unique_ptr<Daemon>> start(const std::string& name, const std::string& yaml,
                                               double timeout_s = 30.0, bool fresh = true);
  ~Daemon();

  /// "ingest_tcp", "ingest_udp", "subscribe_tcp", "http" → "127.0.0.1:PORT".
  std::string endpoint(const std::string& role) const { return endpoints_.at(role); }
  std::uint16_t port(const std::string& role) const;
  /// SIGTERM, then waits; the exit code or -1.
  int stop(double timeout_s = 15.0);
  bool alive();
  void signal(int sig) const;
  /// SIGKILL and reap (a crash).
  void kill_hard();
  std::string log() const;
  /// A metric's value from /metrics (the full name with labels), or -1 if absent.
  double metric(const std::string& name) const;
  /// Waits until metric(name) >= value or the deadline; true if reached.
  bool wait_metric(const std::string& name, double value, double timeout_s = 20.0) const;
  const std::string& dir() const { return dir_; }

 private:
  Daemon() = default;
  srv::ChildProcess child_;
  std::string dir_, log_path_;
  std::map<std::string, std::string> endpoints_;
};

}  // namespace hoi::test
