// hoi-ctl: the operator's command line for hoi-serverd's admin RPC (proto/hoi/v1/admin.proto,
// Twirp over the daemon's HTTP port). Every command is one RPC (jobs wait polls GetJob).
//
//   hoi-ctl [--server HOST:PORT] [--token-file F] [--json] COMMAND ...
//     pairs list | pairs show ID | pairs remove ID
//     pairs register ID (--map F | --spec F | --spec-text F) [--target-object O] [--preset P]
//                       [--source-object TEXT] [--replace] [--allow-folds] [--lossless] [--wait]
//     jobs list | jobs show ID | jobs wait ID [--timeout S] | jobs cancel ID
//     sessions | reload
//     objects place ID X Y Z YAW_DEG | objects clear ID
// The token: --token-file, else $HOI_ADMIN_TOKEN, else ./store/admin.token.
// Exit codes: 0 ok, 1 the RPC failed (its Twirp code and message on stderr), 2 usage, 3 a
// waited-for job failed or was cancelled, 4 the daemon could not be reached.
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

#include "hoi/v1/admin.pb.h"
#include "protocol/host_port.h"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;

struct Options {
  std::string server = "127.0.0.1:7480";
  std::string token_file;
  bool json = false;
};

struct RpcError {
  int exit_code;
  std::string message;
};

std::string read_token(const Options& o) {
  std::string path = o.token_file;
  if (path.empty()) {
    // NOLINTNEXTLINE(concurrency-mt-unsafe): read before any thread starts
    if (const char* env = std::getenv("HOI_ADMIN_TOKEN"); env != nullptr && *env != '\0')
      return env;
    path = "store/admin.token";
  }
  std::ifstream in(path);
  if (!in)
    throw RpcError{2,
                   "no admin token: give --token-file, set HOI_ADMIN_TOKEN, or run where "
                   "store/admin.token is"};
  std::string token;
  std::getline(in, token);
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  return token;
}

std::string to_json(const google::protobuf::Message& m) {
  google::protobuf::util::JsonPrintOptions opt;
  opt.add_whitespace = true;
  opt.preserve_proto_field_names = true;
  opt.always_print_primitive_fields = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(m, &out, opt);
  return out;
}

// One RPC in binary protobuf; throws RpcError.
void rpc(const Options& o, const std::string& method, const google::protobuf::Message& req,
         google::protobuf::Message* res) {
  const std::string token = read_token(o);
  const auto hp = hoi::wire::parse_host_port(o.server, hoi::wire::PortZero::kRefused);
  if (!hp.ok()) throw RpcError{2, "--server " + hp.status().message()};
  try {
    asio::io_context io;
    asio::ip::tcp::resolver resolver(io);
    beast::tcp_stream stream(io);
    stream.expires_after(std::chrono::seconds(30));
    stream.connect(resolver.resolve(hp->host, std::to_string(hp->port)));
    http::request<http::string_body> r(http::verb::post, "/twirp/hoi.v1.Admin/" + method, 11);
    r.set(http::field::host, o.server);
    r.set(http::field::content_type, "application/protobuf");
    r.set(http::field::authorization, "Bearer " + token);
    r.body() = req.SerializeAsString();
    r.prepare_payload();
    http::write(stream, r);
    beast::flat_buffer buf;
    http::response<http::string_body> reply;
    http::read(stream, buf, reply);
    if (reply.result() != http::status::ok) {
      hoi::v1::TwirpError err;
      std::string code = "http " + std::to_string(reply.result_int()), msg = reply.body();
      google::protobuf::util::JsonParseOptions opt;
      opt.ignore_unknown_fields = true;
      if (google::protobuf::util::JsonStringToMessage(reply.body(), &err, opt).ok() &&
          !err.code().empty()) {
        code = err.code();
        msg = err.msg();
      }
      throw RpcError{1, method + ": " + code + ": " + msg};
    }
    if (!res->ParseFromString(reply.body()))
      throw RpcError{1, method + ": the daemon's reply does not parse"};
  } catch (const boost::system::system_error& e) {
    throw RpcError{4, "cannot reach hoi-serverd at " + o.server + ": " + e.code().message()};
  }
}

std::string state_name(hoi::v1::Job::State s) {
  std::string n = hoi::v1::Job::State_Name(s);
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return n;
}

void print_pair(const hoi::v1::Pair& p) {
  std::printf("%-20s %-8s %-16s %-10s %8llu tets  %2u performer(s)  %s\n", p.pair_id().c_str(),
              p.origin().c_str(), p.target_object().empty() ? "-" : p.target_object().c_str(),
              p.preset().c_str(), static_cast<unsigned long long>(p.map_tets()), p.performers(),
              p.map_sha256().empty() ? p.map_path().c_str() : p.map_sha256().substr(0, 12).c_str());
}

void print_job(const hoi::v1::Job& j) {
  std::printf("%-8s %-20s %-10s %-13s %5.1f%%  %s\n", j.job_id().c_str(), j.pair_id().c_str(),
              state_name(j.state()).c_str(), j.stage().empty() ? "-" : j.stage().c_str(),
              100.0 * j.fraction(), j.error().empty() ? j.message().c_str() : j.error().c_str());
}

bool finished(const hoi::v1::Job& j) {
  return j.state() == hoi::v1::Job::SUCCEEDED || j.state() == hoi::v1::Job::FAILED ||
         j.state() == hoi::v1::Job::CANCELLED;
}

// Polls GetJob until the job ends; a progress line on stderr when it is a terminal.
int wait_job(const Options& o, const std::string& id, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  const bool tty = ::isatty(2) != 0;
  hoi::v1::GetJobRequest req;
  req.set_job_id(id);
  hoi::v1::Job job;
  std::string last;
  for (;;) {
    rpc(o, "GetJob", req, &job);
    const std::string line = state_name(job.state()) + " " + job.stage() + " " +
                             std::to_string(static_cast<int>(100 * job.fraction())) + "% " +
                             job.message();
    if (line != last) {
      if (tty) {
        std::fprintf(stderr, "\r\033[K%s %s", id.c_str(), line.c_str());
      } else {
        std::fprintf(stderr, "%s %s\n", id.c_str(), line.c_str());
      }
      last = line;
    }
    if (finished(job)) break;
    if (std::chrono::steady_clock::now() > deadline) {
      if (tty) std::fprintf(stderr, "\n");
      throw RpcError{3, "job " + id + " still " + state_name(job.state()) + " after " +
                            std::to_string(timeout_s) + " s"};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  if (tty) std::fprintf(stderr, "\n");
  if (o.json) {
    std::printf("%s\n", to_json(job).c_str());
  } else {
    print_job(job);
    for (const auto& l : job.log_tail()) std::fprintf(stderr, "  | %s\n", l.c_str());
  }
  return job.state() == hoi::v1::Job::SUCCEEDED ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hoi-ctl: operate hoi-serverd over its admin RPC"};
  Options o;
  app.add_option("--server", o.server, "The daemon's HTTP endpoint HOST:PORT")
      ->capture_default_str();
  app.add_option("--token-file", o.token_file,
                 "File holding the admin token (default: $HOI_ADMIN_TOKEN, store/admin.token)");
  app.add_flag("--json", o.json, "Print replies as JSON (protobuf's JSON mapping)");
  app.require_subcommand(1);

  auto* pairs = app.add_subcommand("pairs", "Object pairs: list, show, register, remove");
  pairs->require_subcommand(1);
  auto* pairs_list = pairs->add_subcommand("list", "Every pair the daemon serves");
  std::string pair_id;
  auto* pairs_show = pairs->add_subcommand("show", "One pair");
  pairs_show->add_option("id", pair_id)->required();
  auto* pairs_remove = pairs->add_subcommand("remove", "Remove a registered pair");
  pairs_remove->add_option("id", pair_id)->required();
  auto* pairs_register =
      pairs->add_subcommand("register", "Register a pair from a map, or build it from a pair spec");
  hoi::v1::RegisterPairRequest reg;
  std::string map, spec, spec_text, target, preset, source;
  bool replace = false, allow_folds = false, lossless = false, wait = false;
  double timeout_s = 3600;
  pairs_register->add_option("id", pair_id)->required();
  auto* opt_map =
      pairs_register->add_option("--map", map, ".hoimap on the daemon's host (absolute path)");
  auto* opt_spec = pairs_register->add_option(
      "--spec", spec, "Pair spec on the daemon's host (absolute path): a job");
  auto* opt_text = pairs_register->add_option(
      "--spec-text", spec_text,
      "Local pair spec file sent as text (mesh paths absolute on the daemon's host): a job");
  opt_map->excludes(opt_spec)->excludes(opt_text);
  opt_spec->excludes(opt_text);
  pairs_register->add_option("--target-object", target, "Local object id of the room");
  pairs_register->add_option("--source-object", source, "Free text: the object at the remote site");
  pairs_register->add_option("--preset", preset, "chair | bike | hand-glass");
  pairs_register->add_flag("--replace", replace, "Give an existing registered pair this map");
  pairs_register->add_flag("--allow-folds", allow_folds, "Jobs: accept a map with inverted tets");
  pairs_register->add_flag("--lossless", lossless,
                           "Solve every frame in order (latest_frame_wins: false)");
  pairs_register->add_flag("--wait", wait, "Jobs: wait for the job and exit with its outcome");
  pairs_register->add_option("--timeout", timeout_s,
                             "With --wait: give up after this many seconds");

  auto* jobs = app.add_subcommand("jobs", "Background preprocessing jobs");
  jobs->require_subcommand(1);
  std::string job_id;
  auto* jobs_list = jobs->add_subcommand("list", "The last jobs");
  auto* jobs_show = jobs->add_subcommand("show", "One job");
  jobs_show->add_option("id", job_id)->required();
  auto* jobs_wait =
      jobs->add_subcommand("wait", "Wait for a job; exit 0 if it succeeded, 3 otherwise");
  jobs_wait->add_option("id", job_id)->required();
  jobs_wait->add_option("--timeout", timeout_s, "Give up after this many seconds");
  auto* jobs_cancel = jobs->add_subcommand("cancel", "Cancel a queued or running job");
  jobs_cancel->add_option("id", job_id)->required();
  auto* sessions = app.add_subcommand("sessions", "Performers, subscribers and connections");
  auto* reload = app.add_subcommand("reload", "Re-read the daemon's room.yaml (ReloadConfig)");
  auto* objects = app.add_subcommand("objects", "Where the room's objects stand");
  objects->require_subcommand(1);
  std::string object_id;
  double place_x = 0, place_y = 0, place_z = 0, place_yaw = 0;
  auto* objects_place = objects->add_subcommand(
      "place", "Store an object's placement; it wins over room.yaml's (SetObjectPlacement)");
  objects_place->add_option("id", object_id)->required();
  objects_place->add_option("x", place_x, "metres, room frame")->required();
  objects_place->add_option("y", place_y, "metres (0: on the floor)")->required();
  objects_place->add_option("z", place_z, "metres")->required();
  objects_place->add_option("yaw_deg", place_yaw, "turn of its front (+Z) about +Y")->required();
  auto* objects_clear = objects->add_subcommand(
      "clear", "Drop the stored placement: back to room.yaml's (ClearObjectPlacement)");
  objects_clear->add_option("id", object_id)->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    auto show = [&](const google::protobuf::Message& m) {
      std::printf("%s\n", to_json(m).c_str());
    };
    if (pairs_list->parsed()) {
      hoi::v1::ListPairsResponse res;
      rpc(o, "ListPairs", hoi::v1::ListPairsRequest(), &res);
      if (o.json) {
        show(res);
      } else {
        for (const auto& p : res.pairs()) print_pair(p);
      }
    } else if (pairs_show->parsed()) {
      hoi::v1::GetPairRequest req;
      req.set_pair_id(pair_id);
      hoi::v1::Pair res;
      rpc(o, "GetPair", req, &res);
      show(res);
    } else if (pairs_remove->parsed()) {
      hoi::v1::RemovePairRequest req;
      req.set_pair_id(pair_id);
      hoi::v1::RemovePairResponse res;
      rpc(o, "RemovePair", req, &res);
      if (!o.json) std::printf("removed %s\n", pair_id.c_str());
    } else if (pairs_register->parsed()) {
      reg.set_pair_id(pair_id);
      reg.set_map_path(map);
      reg.set_spec_path(spec);
      if (!spec_text.empty()) {
        std::ifstream in(spec_text);
        if (!in) throw RpcError{2, "cannot read " + spec_text};
        std::stringstream ss;
        ss << in.rdbuf();
        reg.set_spec_yaml(ss.str());
      }
      reg.set_target_object(target);
      reg.set_source_object(source);
      reg.set_preset(preset);
      reg.set_replace(replace);
      reg.set_allow_folds(allow_folds);
      reg.set_latest_frame_wins(!lossless);
      hoi::v1::RegisterPairResponse res;
      rpc(o, "RegisterPair", reg, &res);
      if (!res.job_id().empty()) {
        if (!o.json) std::printf("%s building %s\n", res.job_id().c_str(), pair_id.c_str());
        if (wait) return wait_job(o, res.job_id(), timeout_s);
        if (o.json) show(res);
      } else if (o.json) {
        show(res);
      } else {
        print_pair(res.pair());
      }
    } else if (jobs_list->parsed()) {
      hoi::v1::ListJobsResponse res;
      rpc(o, "ListJobs", hoi::v1::ListJobsRequest(), &res);
      if (o.json) {
        show(res);
      } else {
        for (const auto& j : res.jobs()) print_job(j);
      }
    } else if (jobs_show->parsed()) {
      hoi::v1::GetJobRequest req;
      req.set_job_id(job_id);
      hoi::v1::Job res;
      rpc(o, "GetJob", req, &res);
      show(res);
    } else if (jobs_wait->parsed()) {
      return wait_job(o, job_id, timeout_s);
    } else if (jobs_cancel->parsed()) {
      hoi::v1::CancelJobRequest req;
      req.set_job_id(job_id);
      hoi::v1::Job res;
      rpc(o, "CancelJob", req, &res);
      if (o.json) {
        show(res);
      } else {
        print_job(res);
      }
    } else if (sessions->parsed()) {
      hoi::v1::ListSessionsResponse res;
      rpc(o, "ListSessions", hoi::v1::ListSessionsRequest(), &res);
      if (o.json) {
        show(res);
      } else {
        std::printf("%u connection(s), %u subscriber(s)\n", res.connections(), res.subscribers());
        for (const auto& p : res.performers()) {
          std::printf("%-20s %-20s %-9s %8llu frames %8llu solved %6llu dropped  %.0f us\n",
                      p.performer().c_str(), p.pair_id().c_str(),
                      p.attached() ? "attached" : "lingering",
                      static_cast<unsigned long long>(p.frames()),
                      static_cast<unsigned long long>(p.solved()),
                      static_cast<unsigned long long>(p.dropped()), p.last_solve_us());
        }
      }
    } else if (reload->parsed()) {
      hoi::v1::ReloadConfigResponse res;
      rpc(o, "ReloadConfig", hoi::v1::ReloadConfigRequest(), &res);
      show(res);
      if (res.errors_size() > 0) return 1;
    } else if (objects_place->parsed() || objects_clear->parsed()) {
      hoi::v1::ObjectPlacementResponse res;
      if (objects_place->parsed()) {
        hoi::v1::SetObjectPlacementRequest req;
        auto* p = req.mutable_placement();
        p->set_object_id(object_id);
        p->set_x(place_x);
        p->set_y(place_y);
        p->set_z(place_z);
        p->set_yaw_deg(place_yaw);
        rpc(o, "SetObjectPlacement", req, &res);
      } else {
        hoi::v1::ClearObjectPlacementRequest req;
        req.set_object_id(object_id);
        rpc(o, "ClearObjectPlacement", req, &res);
      }
      show(res);
      if (res.errors_size() > 0) return 1;
    }
  } catch (const RpcError& e) {
    std::fprintf(stderr, "hoi-ctl: %s\n", e.message.c_str());
    return e.exit_code;
  }
  return 0;
}
