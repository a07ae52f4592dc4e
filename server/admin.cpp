#include "server/admin.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <google/protobuf/util/json_util.h>
#include <openssl/crypto.h>
#include <openssl/rand.h>
#include <spdlog/spdlog.h>

#include "server/protocol/codec.h"

namespace hoi::srv {

namespace fs = std::filesystem;

namespace {

unsigned http_status(StatusCode code) {
  switch (code) {
    case StatusCode::kInvalidArgument: case StatusCode::kOutOfRange: return 400;
    case StatusCode::kNotFound: return 404;
    case StatusCode::kAlreadyExists: return 409;
    case StatusCode::kFailedPrecondition: return 412;
    case StatusCode::kResourceExhausted: return 429;
    case StatusCode::kUnavailable: return 503;
    case StatusCode::kDeadlineExceeded: return 408;
    case StatusCode::kUnimplemented: return 501;
    default: return 500;
  }
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

HttpReply error_reply(unsigned status, const char* code, const std::string& msg) {
  return HttpReply{status, "application/json", std::string("{\"code\":\"") + code + "\",\"msg\":\"" + json_escape(msg) + "\"}"};
}

bool token_matches(const std::string& header, const std::string& token) {
  static constexpr char kPrefix[] = "Bearer ";
  if (token.empty() || header.size() != sizeof(kPrefix) - 1 + token.size()) return false;
  if (header.compare(0, sizeof(kPrefix) - 1, kPrefix) != 0) return false;
  return CRYPTO_memcmp(header.data() + sizeof(kPrefix) - 1, token.data(), token.size()) == 0;
}

}  // namespace

HttpReply twirp_error(const Status& status) {
  return error_reply(http_status(status.code()), std::string(status_code_name(status.code())).c_str(), status.message());
}

Result<std::string> load_admin_token(const std::string& file, const std::string& store, std::string* created_path) {
  const std::string path = file.empty() ? store + "/admin.token" : file;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    std::ifstream in(path);
    std::string token;
    std::getline(in, token);
    while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
    if (token.size() < 16) return invalid_argument("the admin token in " + path + " is shorter than 16 characters");
    return token;
  }
  if (!file.empty()) return not_found("admin token file " + file + " does not exist");
  unsigned char raw[32];
  if (RAND_bytes(raw, sizeof raw) != 1) return internal_error("no randomness for the admin token");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (unsigned char b : raw) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  fs::create_directories(store, ec);
  HOI_RETURN_IF_ERROR(write_file_atomically(path, token + "\n", 0600));
  ::chmod(path.c_str(), 0600);
  *created_path = path;
  return token;
}

int AdminService::restore() {
  auto entries = registry_->load();
  if (!entries.ok()) {
    spdlog::error("{}", entries.status().message());
    return 0;
  }
  int restored = 0;
  for (const auto& e : *entries) {
    PairConfig pc;
    pc.id = e.pair().pair_id();
    pc.map = registry_->map_path(e.map_sha256());
    pc.target_object = e.pair().target_object();
    pc.source_object = e.pair().source_object();
    pc.preset = e.pair().preset().empty() ? "chair" : e.pair().preset();
    if (e.pair().follow() > 0) pc.follow = e.pair().follow();
    if (e.pair().contact_distance_m() > 0) pc.contact_distance_m = e.pair().contact_distance_m();
    pc.latest_frame_wins = e.pair().latest_frame_wins();
    auto rt = PairRuntime::load(pc, *ctx_->config);
    if (!rt.ok()) {
      spdlog::error("registered pair '{}' not restored: {}", pc.id, rt.status().message());
      continue;
    }
    auto mutable_rt = std::const_pointer_cast<PairRuntime>(*rt);
    mutable_rt->from_registry = true;
    mutable_rt->map_sha256 = e.map_sha256();
    if (Status s = ctx_->room->add_pair(*rt); !s.ok()) {
      spdlog::error("registered pair '{}' not restored: {}", pc.id, s.message());
      continue;
    }
    spdlog::info("registered pair '{}' restored from {}", pc.id, pc.map);
    ++restored;
  }
  return restored;
}

namespace {

void fill_pair(const Room::PairView& v, hoi::v1::Pair* out) {
  const PairRuntime& p = *v.pair;
  out->set_pair_id(p.config.id);
  out->set_target_object(p.config.target_object);
  out->set_source_object(p.config.source_object);
  out->set_preset(p.config.preset);
  out->set_origin(p.from_registry ? "registry" : "config");
  out->set_map_sha256(p.map_sha256);
  out->set_map_path(p.config.map);
  out->set_map_tets(p.map->data().tets.size());
  out->set_map_vertices(p.map->data().source_positions.size());
  out->set_performers(v.performers);
  out->set_latest_frame_wins(p.config.latest_frame_wins);
}

}  // namespace

HttpReply AdminService::handle(const std::string& path, const std::string& content_type,
                               const std::string& authorization, const std::string& body) {
  ctx_->counters->admin_requests.fetch_add(1, std::memory_order_relaxed);
  if (!token_matches(authorization, token_)) {
    ctx_->counters->auth_failures.fetch_add(1, std::memory_order_relaxed);
    ctx_->warn.warn("admin_auth", "admin RPC call without a valid bearer token");
    return error_reply(401, "unauthenticated", "a valid 'Authorization: Bearer <admin token>' header is required");
  }
  static constexpr char kPrefix[] = "/twirp/hoi.v1.Admin/";
  if (path.rfind(kPrefix, 0) != 0) return error_reply(404, "bad_route", "no such route: " + path);
  const std::string method = path.substr(sizeof(kPrefix) - 1);
  const bool json = content_type.rfind("application/json", 0) == 0;
  const bool binary = content_type.rfind("application/protobuf", 0) == 0;
  if (!json && !binary) {
    return error_reply(400, "malformed", "Content-Type must be application/json or application/protobuf");
  }
  auto parse = [&](google::protobuf::Message* m) -> Status {
    if (json) {
      google::protobuf::util::JsonParseOptions opt;
      const auto st = google::protobuf::util::JsonStringToMessage(body.empty() ? "{}" : body, m, opt);
      if (!st.ok()) return invalid_argument("the request body is not a valid " + m->GetTypeName() + ": " + std::string(st.message()));
      return Status();
    }
    if (!m->ParseFromString(body)) return invalid_argument("the request body is not a valid " + m->GetTypeName());
    return Status();
  };
  auto reply = [&](const google::protobuf::Message& m) {
    HttpReply r;
    if (json) {
      google::protobuf::util::JsonPrintOptions opt;
      opt.preserve_proto_field_names = true;
      opt.always_print_primitive_fields = true;
      (void)google::protobuf::util::MessageToJsonString(m, &r.body, opt);
    } else {
      r.content_type = "application/protobuf";
      m.SerializeToString(&r.body);
    }
    return r;
  };
  auto malformed = [](const Status& s) { return error_reply(400, "malformed", s.message()); };
  Room& room = *ctx_->room;

  if (method == "ListPairs") {
    hoi::v1::ListPairsRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    hoi::v1::ListPairsResponse res;
    for (const auto& v : room.pairs()) fill_pair(v, res.add_pairs());
    return reply(res);
  }
  if (method == "GetPair") {
    hoi::v1::GetPairRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    for (const auto& v : room.pairs()) {
      if (v.pair->config.id == req.pair_id()) {
        hoi::v1::Pair res;
        fill_pair(v, &res);
        return reply(res);
      }
    }
    return twirp_error(not_found("pair '" + req.pair_id() + "' is not loaded"));
  }
  if (method == "RegisterPair") {
    hoi::v1::RegisterPairRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    if (!proto::valid_name(req.pair_id())) {
      return twirp_error(invalid_argument("pair_id must be 1-64 characters of [A-Za-z0-9_.-]"));
    }
    if (req.map_path().empty()) {
      return twirp_error(Status(StatusCode::kUnimplemented,
                                "registering from meshes and a pair spec is not implemented yet; give map_path"));
    }
    for (const auto& v : room.pairs()) {
      if (v.pair->config.id == req.pair_id()) {
        return twirp_error(Status(StatusCode::kAlreadyExists, "pair '" + req.pair_id() + "' already exists"));
      }
    }
    const std::string preset = req.preset().empty() ? "chair" : req.preset();
    if (preset != "chair" && preset != "bike" && preset != "hand-glass") {
      return twirp_error(invalid_argument("preset must be chair, bike or hand-glass"));
    }
    if (req.follow() < 0 || req.follow() > 1 || req.contact_distance_m() < 0 || req.contact_distance_m() > 1) {
      return twirp_error(invalid_argument("follow must lie in (0, 1] and contact_distance_m in [0, 1]"));
    }
    if (!req.target_object().empty() && ctx_->config->find_object(req.target_object()) == nullptr) {
      return twirp_error(not_found("object '" + req.target_object() + "' is not in the room"));
    }
    auto sha = registry_->store_map(req.map_path());
    if (!sha.ok()) return twirp_error(sha.status());
    PairConfig pc;
    pc.id = req.pair_id();
    pc.map = registry_->map_path(*sha);
    pc.target_object = req.target_object();
    pc.source_object = req.source_object();
    pc.preset = preset;
    if (req.follow() > 0) pc.follow = req.follow();
    if (req.contact_distance_m() > 0) pc.contact_distance_m = req.contact_distance_m();
    pc.latest_frame_wins = req.latest_frame_wins();
    auto rt = PairRuntime::load(pc, *ctx_->config);
    if (!rt.ok()) return twirp_error(rt.status());
    auto mutable_rt = std::const_pointer_cast<PairRuntime>(*rt);
    mutable_rt->from_registry = true;
    mutable_rt->map_sha256 = *sha;
    hoi::v1::RegistryEntry entry;
    *entry.mutable_pair() = req;
    entry.mutable_pair()->set_preset(preset);
    entry.set_map_sha256(*sha);
    // The registry first: a pair is served only once it will survive a restart.
    if (Status s = registry_->add(entry); !s.ok()) return twirp_error(s);
    if (Status s = room.add_pair(*rt); !s.ok()) {
      (void)registry_->remove(req.pair_id());
      return twirp_error(s);
    }
    spdlog::info("admin: pair '{}' registered (map {}, {} tets)", pc.id, pc.map, (*rt)->map->data().tets.size());
    for (const auto& v : room.pairs()) {
      if (v.pair->config.id == pc.id) {
        hoi::v1::Pair res;
        fill_pair(v, &res);
        return reply(res);
      }
    }
    return twirp_error(internal_error("the pair vanished"));
  }
  if (method == "RemovePair") {
    hoi::v1::RemovePairRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    bool from_registry = false, found = false;
    for (const auto& v : room.pairs()) {
      if (v.pair->config.id == req.pair_id()) {
        found = true;
        from_registry = v.pair->from_registry;
      }
    }
    if (!found) return twirp_error(not_found("pair '" + req.pair_id() + "' is not loaded"));
    if (!from_registry) {
      return twirp_error(failed_precondition("pair '" + req.pair_id() + "' comes from the room config; edit room.yaml"));
    }
    if (Status s = registry_->remove(req.pair_id()); !s.ok()) return twirp_error(s);
    (void)room.remove_pair(req.pair_id());
    spdlog::info("admin: pair '{}' removed", req.pair_id());
    return reply(hoi::v1::RemovePairResponse());
  }
  if (method == "ListSessions") {
    hoi::v1::ListSessionsRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    hoi::v1::ListSessionsResponse res;
    for (const auto& p : room.performers()) {
      auto* o = res.add_performers();
      o->set_performer(p.name);
      o->set_pair_id(p.pair_id);
      o->set_attached(p.attached);
      o->set_frames(p.stats.frames);
      o->set_solved(p.stats.solved);
      o->set_dropped(p.stats.dropped);
      o->set_last_solve_us(p.stats.last_solve_us);
    }
    res.set_subscribers(static_cast<std::uint32_t>(room.subscriber_count()));
    res.set_connections(static_cast<std::uint32_t>(ctx_->session_count()));
    return reply(res);
  }
  return error_reply(404, "bad_route", "no such method: " + method);
}

}  // namespace hoi::srv
