// hoi-serverd: the real-time daemon. See README "hoi-serverd" and config/room.yaml.
//   hoi-serverd [--config room.yaml] [--check] [--ready-file F] [--store DIR]
// Without --config it serves the embedded demo room, building its two template chairs and
// their map into STORE/demo on first start (through hoi-preprocess, as a child process:
// TetGen stays out of this binary).
#include <google/protobuf/stubs/logging.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "server/child_process.h"
#include "server/config.h"
#include "server/server.h"

namespace {

namespace fs = std::filesystem;

std::string find_preprocess() {
  if (const char* env = std::getenv("HOI_PREPROCESS"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& p : {self.parent_path() / "hoi-preprocess",
                              self.parent_path() / ".." / "preprocess" / "hoi-preprocess"}) {
      if (fs::exists(p, ec)) return p.lexically_normal().string();
    }
  }
  return "hoi-preprocess";  // from PATH
}

// Runs a child process to completion; true on exit status 0.
bool run_child(const std::vector<std::string>& args) {
  std::string line;
  for (const auto& a : args) line += (line.empty() ? "" : " ") + a;
  spdlog::info("running: {}", line);
  hoi::srv::ChildOptions options;
  options.search_path = true;  // HOI_PREPROCESS may name a program on PATH
  auto code = hoi::srv::run_child(args, options, std::numeric_limits<double>::infinity());
  if (!code.ok()) spdlog::error("{}", code.status().message());
  return code.ok() && *code == 0;
}

// The demo room's assets: the remote person's template chair and a lower, wider, more
// reclined local chair, and their map (as scripts/demo.sh makes them).
bool bootstrap_demo(const std::string& store) {
  const fs::path dir = fs::path(store) / "demo";
  const fs::path map = dir / "demo_chairs.hoimap";
  std::error_code ec;
  if (fs::exists(map, ec) && fs::exists(dir / "local_chair.obj", ec)) return true;
  fs::create_directories(dir, ec);
  if (ec) {
    spdlog::critical("cannot create the store directory {}: {}", dir.string(), ec.message());
    return false;
  }
  spdlog::info("first start: building the demo room into {}", dir.string());
  const std::string bin = find_preprocess();
  const std::string remote = (dir / "remote_chair.obj").string(),
                    local = (dir / "local_chair.obj").string();
  if (!run_child({bin, "template", "chair", "--out", remote}) ||
      !run_child({bin, "template", "chair", "--out", local, "--seat-height", "0.38", "--seat-width",
                  "0.56", "--back-angle", "0.3"}) ||
      !run_child({bin, "build-map", "--source", remote, "--target", local, "--floor", "--out",
                  map.string(), "--report", (dir / "demo_chairs_report.json").string()})) {
    spdlog::critical(
        "building the demo room failed (is hoi-preprocess built? set HOI_PREPROCESS to its path)");
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hoi-serverd: retargets streamed skeleton frames onto local objects and serves avatar poses"};
  std::string config_path, ready_file, store = "store";
  bool check = false;
  app.add_option("--config", config_path, "room.yaml (default: the embedded demo room)");
  app.add_flag("--check", check, "Validate the configuration and exit");
  app.add_option("--ready-file", ready_file,
                 "Write 'ROLE HOST:PORT' lines here once every listener is up");
  app.add_option("--store", store, "Store directory of the embedded demo room (default ./store)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  (void)hoi::srv::setup_logging(hoi::srv::LogConfig{});
  // protobuf logs one line per message whose string fields hold invalid UTF-8: a client could
  // flood the log with them. Such messages are refused anyway; their lines go to debug.
  google::protobuf::SetLogHandler(
      [](google::protobuf::LogLevel, const char*, int, const std::string& message) {
        spdlog::debug("protobuf: {}", message);
      });
  hoi::Result<hoi::srv::RoomConfig> config = hoi::invalid_argument("unset");
  if (config_path.empty()) {
    // The embedded room keeps its assets under --store.
    const std::string text =
        hoi::srv::embedded_default_config(fs::absolute(store).lexically_normal().string());
    if (!check && !bootstrap_demo(fs::absolute(store).string())) return 1;
    config = hoi::srv::parse_room_config(text, fs::current_path().string(), "<embedded default>",
                                         !check);
  } else {
    config = hoi::srv::load_room_config(config_path);
  }
  if (!config.ok()) {
    spdlog::critical("{}", config.status().message());
    return 2;
  }
  if (check) {
    std::printf("%s: OK (%zu objects, %zu pairs, %zu performers)\n", config->source_path.c_str(),
                config->objects.size(), config->pairs.size(), config->performers.size());
    return 0;
  }
  if (hoi::Status s = hoi::srv::setup_logging(config->log); !s.ok()) {
    spdlog::critical("{}", s.message());
    return 2;
  }
  spdlog::info("hoi-serverd starting with {}", config->source_path);
  hoi::srv::ServerOptions options;
  options.ready_file = ready_file;
  options.config_path = config_path.empty() ? "" : fs::absolute(config_path).string();
  options.preprocess =
      config->jobs.preprocess.empty() ? find_preprocess() : config->jobs.preprocess;
  hoi::srv::Server server(std::move(config).value(), options);
  return server.run();
}
