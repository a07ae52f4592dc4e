// Fuzz target: the admin RPC's request handling — Twirp routing, JSON and binary protobuf
// bodies of every method, validation — on a real room and store (a temp directory). With
// the right token, since a wrong one stops at the door (tested elsewhere). Nothing may crash
// and every reply is a status the Twirp mapping knows, with a JSON error body on failure.
#include <google/protobuf/stubs/logging.h>
#include <unistd.h>

#include <array>
#include <boost/asio/thread_pool.hpp>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "server/admin.h"
#include "tests/fuzz/fuzz_driver.h"

namespace {

constexpr char kToken[] = "fuzz-admin-token-0123456789abcdef";

struct World {
  hoi::srv::RoomConfig config;
  std::unique_ptr<hoi::srv::LiveConfig> live;
  hoi::srv::Counters counters;
  boost::asio::thread_pool workers{1};
  std::unique_ptr<hoi::srv::Room> room;
  hoi::srv::ServerContext ctx;
  std::unique_ptr<hoi::srv::Registry> registry;
  std::unique_ptr<hoi::srv::PlacementStore> placements;
  std::unique_ptr<hoi::srv::AdminService> admin;
  hoi::srv::HttpRouter router;
  World() {
    google::protobuf::SetLogHandler(nullptr);
    config.store = hoi_fuzz_temp_dir("admin");
    hoi::srv::ObjectConfig obj;
    obj.id = "chair";
    config.objects.push_back(obj);
    live = std::make_unique<hoi::srv::LiveConfig>(config);
    room = std::make_unique<hoi::srv::Room>(live.get(), &counters, &workers);
    ctx.config = live.get();
    ctx.room = room.get();
    ctx.counters = &counters;
    registry = std::make_unique<hoi::srv::Registry>(config.store);
    (void)registry->load();
    placements = std::make_unique<hoi::srv::PlacementStore>(config.store);
    (void)placements->load();
    admin = std::make_unique<hoi::srv::AdminService>(&ctx, registry.get(), placements.get(), kToken,
                                                     "");
    admin->add_routes(&router);
  }
};

World& world() {
  static World* w = new World();  // outlives every input; never torn down mid-run
  return *w;
}

constexpr std::array<const char*, 16> kMethods = {"RegisterPair",       "GetJob",
                                                  "CancelJob",          "ListJobs",
                                                  "ListPairs",          "GetPair",
                                                  "RemovePair",         "ListSessions",
                                                  "ReloadConfig",       "ListVmcReceivers",
                                                  "AddVmcReceiver",     "RemoveVmcReceiver",
                                                  "SetObjectPlacement", "ClearObjectPlacement",
                                                  "NoSuchMethod",       ""};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  World& w = world();
  const std::string method = kMethods[data[0] % kMethods.size()];
  const char* type = (data[1] & 1) != 0 ? "application/protobuf" : "application/json";
  const std::string body(reinterpret_cast<const char*>(data) + 2, size - 2);
  hoi::srv::HttpRequest req(boost::beast::http::verb::post, "/twirp/hoi.v1.Admin/" + method, 11);
  req.set(boost::beast::http::field::content_type, type);
  req.set(boost::beast::http::field::authorization, std::string("Bearer ") + kToken);
  req.body() = body;
  // Through the route table, as the daemon's HTTP session runs it (routing included).
  const hoi::srv::HttpResponse r = w.router.respond(req);
  const unsigned status = r.result_int();
  static const std::array<unsigned, 12> kKnown = {200, 400, 401, 403, 404, 408,
                                                  409, 412, 429, 500, 501, 503};
  bool ok = false;
  for (unsigned s : kKnown) ok = ok || status == s;
  if (!ok) __builtin_trap();
  if (status != 200 && (r[boost::beast::http::field::content_type] != "application/json" ||
                        r.body().rfind("{\"code\":\"", 0) != 0)) {
    __builtin_trap();
  }
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  auto seed = [](int method, bool binary, const std::string& body) {
    return std::string(1, static_cast<char>(method)) + std::string(1, binary ? '\1' : '\0') + body;
  };
  return {
      seed(
          0, false,
          R"({"pair_id":"p","map_path":"/nonexistent.hoimap","target_object":"chair","preset":"bike"})"),
      seed(0, false,
           R"({"pair_id":"q","spec_yaml":"version: 1\n","allow_folds":true,"replace":true})"),
      seed(0, false, R"({"pair_id":"r","spec_path":"/tmp","follow":0.5,"contact_distance_m":0.1})"),
      seed(1, false, R"({"job_id":"job-1"})"),
      seed(2, false, R"({"job_id":"job-2"})"),
      seed(4, false, "{}"),
      seed(5, false, R"({"pair_id":"p"})"),
      seed(6, false, R"({"pair_id":"p"})"),
      seed(7, false, ""),
      seed(8, false, "{}"),
      seed(5, true, std::string("\x0a\x01p", 3)),
      seed(0, true, std::string("\x0a\x01q\x12\x05/tmp/", 10)),
  };
}
