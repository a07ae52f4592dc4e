#include "server/admin.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <google/protobuf/util/json_util.h>
#include <openssl/crypto.h>
#include <openssl/rand.h>
#include <spdlog/spdlog.h>

#include "core/common/check.h"
#include "core/retarget/preset.h"
#include "server/json_reply.h"
#include "protocol/codec.h"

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
    case StatusCode::kUnauthenticated: return 401;
    case StatusCode::kPermissionDenied: return 403;
    case StatusCode::kCancelled: return 408;
    default: return 500;
  }
}

// Twirp's JSON error object, through protobuf's JSON mapping like every other reply.
HttpReply error_reply(unsigned status, const char* code, const std::string& msg) {
  hoi::v1::TwirpError error;
  error.set_code(code);
  error.set_msg(utf8_or_replaced(msg));  // may quote a client's bytes (a method name, a path)
  auto json = to_json(error);
  HOI_CHECK_MSG(json.ok(), "a UTF-8 TwirpError always prints");
  return HttpReply{status, "application/json", std::move(*json)};
}

bool token_matches(const std::string& header, const std::string& token) {
  static constexpr char kPrefix[] = "Bearer ";
  if (token.empty() || header.size() != sizeof(kPrefix) - 1 + token.size()) return false;
  if (header.compare(0, sizeof(kPrefix) - 1, kPrefix) != 0) return false;
  return token_equal(std::string_view(header).substr(sizeof(kPrefix) - 1), token);
}

}  // namespace

HttpReply twirp_error(const Status& status) {
  return error_reply(http_status(status.code()), std::string(status_code_name(status.code())).c_str(), status.message());
}

Result<std::string> load_admin_token(const std::string& file, const std::string& store, std::string* created_path) {
  const std::string path = file.empty() ? store + "/admin.token" : file;
  std::error_code ec;
  if (fs::exists(path, ec)) return read_token_file(path);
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

namespace {

PairConfig pair_config(const hoi::v1::RegisterPairRequest& r, const std::string& map) {
  PairConfig pc;
  pc.id = r.pair_id();
  pc.map = map;
  pc.target_object = r.target_object();
  pc.source_object = r.source_object();
  pc.preset = r.preset().empty() ? "chair" : r.preset();
  if (r.follow() > 0) pc.follow = r.follow();
  if (r.contact_distance_m() > 0) pc.contact_distance_m = r.contact_distance_m();
  pc.latest_frame_wins = r.latest_frame_wins();
  return pc;
}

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

// A registered pair's runtime: loaded like a config pair, marked as the registry's, with the
// SHA-256 of its stored map.
Result<std::shared_ptr<const PairRuntime>> load_registered(const PairConfig& pc, const RoomConfig& room,
                                                           const std::string& map_sha256) {
  HOI_ASSIGN_OR_RETURN(auto rt, PairRuntime::load(pc, room));
  auto mutable_rt = std::const_pointer_cast<PairRuntime>(rt);
  mutable_rt->from_registry = true;
  mutable_rt->map_sha256 = map_sha256;
  return rt;
}

}  // namespace

AdminService::AdminService(ServerContext* ctx, Registry* registry, std::string admin_token, std::string config_path)
    : ctx_(ctx), registry_(registry), token_(std::move(admin_token)), config_path_(std::move(config_path)) {
  for (const PairConfig& pc : ctx_->config->get()->pairs) map_stamps_[pc.id] = map_stamp(pc.map);
}

std::string AdminService::map_stamp(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto mtime = fs::last_write_time(path, ec);
  return std::to_string(size) + " " + std::to_string(mtime.time_since_epoch().count());
}

std::optional<FloorPose> AdminService::placement(const RoomConfig& room, const PairConfig& pair) {
  const ObjectConfig* o = room.find_object(pair.target_object);
  return o == nullptr ? std::nullopt : std::optional<FloorPose>(o->room_from_object);
}

int AdminService::restore() {
  auto entries = registry_->load();
  if (!entries.ok()) {
    spdlog::error("{}", entries.status().message());
    ctx_->counters->map_load_failures.fetch_add(1, std::memory_order_relaxed);
    return 0;
  }
  if (const int n = registry_->collect_garbage(); n > 0) {
    spdlog::info("store: removed {} file(s) no registry entry names (left by an interrupted registration)", n);
  }
  int restored = 0;
  for (const auto& e : *entries) {
    const PairConfig pc = pair_config(e.pair(), registry_->map_path(e.map_sha256()));
    auto rt = load_registered(pc, *ctx_->config->get(), e.map_sha256());
    Status s = rt.ok() ? Status() : rt.status();
    if (s.ok()) {
      s = ctx_->room->add_pair(*rt);
    }
    if (!s.ok()) {
      spdlog::error("registered pair '{}' not restored: {}", pc.id, s.message());
      ctx_->counters->map_load_failures.fetch_add(1, std::memory_order_relaxed);
      std::lock_guard lock(mu_);
      unrestored_[pc.id] = s.message();
      continue;
    }
    spdlog::info("registered pair '{}' restored from {}", pc.id, pc.map);
    ++restored;
  }
  return restored;
}

Result<hoi::v1::Pair> AdminService::find_pair(const std::string& id) const {
  for (const auto& v : ctx_->room->pairs()) {
    if (v.pair->config.id == id) {
      hoi::v1::Pair res;
      fill_pair(v, &res);
      return res;
    }
  }
  return not_found("pair '" + id + "' is not loaded");
}

Status AdminService::validate(const hoi::v1::RegisterPairRequest& req) {
  if (!wire::valid_name(req.pair_id())) return invalid_argument("pair_id must be 1-64 characters of [A-Za-z0-9_.-]");
  const int sources = !req.map_path().empty() + !req.spec_path().empty() + !req.spec_yaml().empty();
  if (sources != 1) return invalid_argument("give exactly one of map_path, spec_path and spec_yaml");
  for (const std::string* path : {&req.map_path(), &req.spec_path()}) {
    if (path->empty()) continue;
    if (!fs::path(*path).is_absolute()) return invalid_argument("'" + *path + "' must be an absolute path on the daemon's host");
    std::error_code ec;
    if (!fs::is_regular_file(*path, ec)) return not_found(*path + " does not exist on the daemon's host");
  }
  const std::string preset = req.preset().empty() ? "chair" : req.preset();
  if (!retarget::find_preset(preset).ok()) {
    return invalid_argument("preset must be one of " + retarget::preset_names() + ", got '" + preset + "'");
  }
  if (!(req.follow() >= 0 && req.follow() <= 1) || !(req.contact_distance_m() >= 0 && req.contact_distance_m() <= 1)) {
    return invalid_argument("follow must lie in (0, 1] (0: default) and contact_distance_m in [0, 1]");
  }
  if (!req.target_object().empty() && ctx_->config->get()->find_object(req.target_object()) == nullptr) {
    return not_found("object '" + req.target_object() + "' is not in the room");
  }
  return validate_existing_locked(req);
}

Result<hoi::v1::Pair> AdminService::install(const hoi::v1::RegisterPairRequest& req_in, const std::string& map_path) {
  std::lock_guard lock(mu_);
  hoi::v1::RegisterPairRequest req = req_in;
  if (req.preset().empty()) req.set_preset("chair");
  HOI_RETURN_IF_ERROR(validate_existing_locked(req));
  HOI_ASSIGN_OR_RETURN(const std::string sha, registry_->store_map(map_path));
  const PairConfig pc = pair_config(req, registry_->map_path(sha));
  HOI_ASSIGN_OR_RETURN(auto rt, load_registered(pc, *ctx_->config->get(), sha));
  hoi::v1::RegistryEntry entry;
  *entry.mutable_pair() = req;
  // The registry keeps what the pair is, not where its map came from.
  entry.mutable_pair()->clear_map_path();
  entry.mutable_pair()->clear_spec_path();
  entry.mutable_pair()->clear_spec_yaml();
  entry.mutable_pair()->clear_replace();
  entry.mutable_pair()->clear_allow_folds();
  entry.mutable_pair()->clear_allow_unfaithful();
  entry.set_map_sha256(sha);
  // The registry first: a pair is served only once it will survive a restart.
  HOI_RETURN_IF_ERROR(registry_->add(entry, /*replace=*/true));
  if (Status s = ctx_->room->add_pair(rt, /*replace=*/true); !s.ok()) {
    (void)registry_->remove(req.pair_id());
    return s;
  }
  unrestored_.erase(req.pair_id());
  spdlog::info("admin: pair '{}' {} (map {}, {} tets)", pc.id, req.replace() ? "registered or replaced" : "registered",
               pc.map, rt->map->data().tets.size());
  return find_pair(pc.id);
}

Status AdminService::validate_existing_locked(const hoi::v1::RegisterPairRequest& req) {
  for (const auto& v : ctx_->room->pairs()) {
    if (v.pair->config.id != req.pair_id()) continue;
    if (!v.pair->from_registry) {
      return failed_precondition("pair '" + req.pair_id() + "' comes from the room config; edit room.yaml and ReloadConfig");
    }
    if (!req.replace()) {
      return Status(StatusCode::kAlreadyExists, "pair '" + req.pair_id() + "' already exists (set replace to give it a new map)");
    }
  }
  return Status();
}

Result<hoi::v1::ReloadConfigResponse> AdminService::reload() {
  if (config_path_.empty()) {
    return failed_precondition("the daemon runs the embedded default room; start it with --config to reload one");
  }
  HOI_ASSIGN_OR_RETURN(RoomConfig fresh, load_room_config(config_path_));
  std::lock_guard lock(mu_);
  hoi::v1::ReloadConfigResponse res;
  const std::shared_ptr<const RoomConfig> running = ctx_->config->get();
  const RoomConfig& old = *running;
  for (const std::string& key : restart_required(old, fresh)) res.add_restart_required(key);
  // What is served from now on: the running config with the new objects, pairs and
  // performers, except where a pair could not be applied (below).
  RoomConfig next = with_live_parts(old, fresh);

  std::map<std::string, std::shared_ptr<const PairRuntime>> loaded;
  for (const auto& v : ctx_->room->pairs()) loaded[v.pair->config.id] = v.pair;
  std::map<std::string, std::string> stamps;
  std::set<std::string> refused;  // config pairs whose id a registered pair holds
  for (PairConfig& pc : next.pairs) {
    const std::string stamp = map_stamp(pc.map);
    auto it = loaded.find(pc.id);
    if (it != loaded.end() && it->second->from_registry) {
      res.add_errors("pair '" + pc.id + "' is registered over the admin RPC; remove it there first");
      refused.insert(pc.id);
      continue;
    }
    const PairConfig* was = old.find_pair(pc.id);
    if (it != loaded.end() && was != nullptr && *was == pc && placement(old, *was) == placement(fresh, pc) &&
        map_stamps_[pc.id] == stamp) {
      stamps[pc.id] = stamp;
      continue;  // unchanged
    }
    auto rt = PairRuntime::load(pc, fresh);
    if (!rt.ok()) {
      ctx_->counters->map_load_failures.fetch_add(1, std::memory_order_relaxed);
      res.add_errors("pair '" + pc.id + "': " + rt.status().message());
      if (it != loaded.end()) {
        // It keeps serving the old one, and the live config says so.
        stamps[pc.id] = map_stamps_[pc.id];
        if (was != nullptr) pc = *was;
      }
      continue;
    }
    (void)ctx_->room->add_pair(*rt, /*replace=*/true);
    (it == loaded.end() ? res.add_added() : res.add_replaced())->assign(pc.id);
    stamps[pc.id] = stamp;
  }
  for (const auto& [id, rt] : loaded) {
    if (rt->from_registry || fresh.find_pair(id) != nullptr) continue;
    (void)ctx_->room->remove_pair(id);
    res.add_removed(id);
  }
  // A registered pair stands at a room object: when the new config moves that object, the pair
  // is loaded again at the new placement (same stored map, same settings), so its avatars move
  // with the object as config pairs' do.
  for (const auto& [id, rt] : loaded) {
    if (!rt->from_registry || rt->config.target_object.empty()) continue;
    if (placement(fresh, rt->config) == placement(old, rt->config)) continue;
    if (fresh.find_object(rt->config.target_object) == nullptr) {
      res.add_errors("registered pair '" + id + "' stands at object '" + rt->config.target_object +
                     "', which the new config no longer has; it keeps its placement");
      continue;
    }
    auto placed = load_registered(rt->config, fresh, rt->map_sha256);
    if (!placed.ok()) {
      ctx_->counters->map_load_failures.fetch_add(1, std::memory_order_relaxed);
      res.add_errors("registered pair '" + id + "': " + placed.status().message());
      continue;
    }
    (void)ctx_->room->add_pair(*placed, /*replace=*/true);
    res.add_replaced(id);
  }
  std::erase_if(next.pairs, [&](const PairConfig& pc) { return refused.count(pc.id) != 0; });
  map_stamps_ = std::move(stamps);
  ctx_->config->publish(std::move(next));
  spdlog::info("config reloaded from {}: {} added, {} removed, {} replaced, {} error(s){}", config_path_,
               res.added_size(), res.removed_size(), res.replaced_size(), res.errors_size(),
               res.restart_required_size() > 0 ? "; some changes wait for a restart" : "");
  return res;
}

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
      auto text = to_json(m);
      if (!text.ok()) return twirp_error(text.status());
      r.body = std::move(*text);
    } else {
      r.content_type = "application/protobuf";
      m.SerializeToString(&r.body);
    }
    return r;
  };
  auto malformed = [](const Status& s) { return error_reply(400, "malformed", s.message()); };
  auto result = [&](const auto& r) { return r.ok() ? reply(*r) : twirp_error(r.status()); };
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
    auto p = find_pair(req.pair_id());
    if (!p.ok()) {
      std::lock_guard lock(mu_);
      if (auto it = unrestored_.find(req.pair_id()); it != unrestored_.end()) {
        return twirp_error(data_loss("pair '" + req.pair_id() + "' is registered but its map could not be loaded: " +
                                     it->second));
      }
    }
    return result(p);
  }
  if (method == "RegisterPair") {
    hoi::v1::RegisterPairRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    {
      std::lock_guard lock(mu_);
      if (Status s = validate(req); !s.ok()) return twirp_error(s);
    }
    hoi::v1::RegisterPairResponse res;
    if (!req.map_path().empty()) {
      auto p = install(req, req.map_path());
      if (!p.ok()) return twirp_error(p.status());
      *res.mutable_pair() = *p;
      return reply(res);
    }
    if (jobs_ == nullptr) return twirp_error(Status(StatusCode::kUnavailable, "background jobs are not available"));
    auto id = jobs_->submit(req);
    if (!id.ok()) return twirp_error(id.status());
    spdlog::info("admin: {} queued to build pair '{}'", *id, req.pair_id());
    res.set_job_id(*id);
    return reply(res);
  }
  if (method == "GetJob" || method == "CancelJob") {
    hoi::v1::GetJobRequest req;  // CancelJobRequest has the same shape
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    if (jobs_ == nullptr) return twirp_error(not_found("no job '" + req.job_id() + "'"));
    return result(method == "GetJob" ? jobs_->get(req.job_id()) : jobs_->cancel(req.job_id()));
  }
  if (method == "ListJobs") {
    hoi::v1::ListJobsRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    hoi::v1::ListJobsResponse res;
    if (jobs_ != nullptr) {
      for (auto& j : jobs_->list()) *res.add_jobs() = std::move(j);
    }
    return reply(res);
  }
  if (method == "RemovePair") {
    hoi::v1::RemovePairRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    std::lock_guard lock(mu_);
    auto p = find_pair(req.pair_id());
    if (!p.ok()) {
      // A registered pair whose map failed to load can still be removed from the registry.
      if (unrestored_.erase(req.pair_id()) != 0) {
        if (Status s = registry_->remove(req.pair_id()); !s.ok()) return twirp_error(s);
        spdlog::info("admin: unloadable pair '{}' removed from the registry", req.pair_id());
        return reply(hoi::v1::RemovePairResponse());
      }
      return twirp_error(p.status());
    }
    if (p->origin() != "registry") {
      return twirp_error(failed_precondition("pair '" + req.pair_id() + "' comes from the room config; edit room.yaml"));
    }
    if (Status s = registry_->remove(req.pair_id()); !s.ok()) return twirp_error(s);
    (void)room.remove_pair(req.pair_id());
    (void)registry_->collect_garbage();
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
  if (method == "ReloadConfig") {
    hoi::v1::ReloadConfigRequest req;
    if (Status s = parse(&req); !s.ok()) return malformed(s);
    return result(reload());
  }
  return error_reply(404, "bad_route", "no such method: " + method);
}

}  // namespace hoi::srv
