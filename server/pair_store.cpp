#include "server/pair_store.h"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "core/retarget/preset.h"
#include "protocol/codec.h"

namespace hoi::srv {

namespace fs = std::filesystem;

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

}  // namespace

PairStore::PairStore(ServerContext* ctx, Registry* registry) : ctx_(ctx), registry_(registry) {}

Result<std::shared_ptr<const PairRuntime>> PairStore::load_registered(
    const PairConfig& pc, const RoomConfig& room, const std::string& map_sha256) {
  HOI_ASSIGN_OR_RETURN(auto rt, PairRuntime::load(pc, room));
  auto mutable_rt = std::const_pointer_cast<PairRuntime>(rt);
  mutable_rt->from_registry = true;
  mutable_rt->map_sha256 = map_sha256;
  return rt;
}

int PairStore::restore() {
  auto entries = registry_->load();
  if (!entries.ok()) {
    spdlog::error("{}", entries.status().message());
    ctx_->counters->map_load_failures.fetch_add(1, std::memory_order_relaxed);
    return 0;
  }
  if (const int n = registry_->collect_garbage(); n > 0) {
    spdlog::info(
        "store: removed {} file(s) no registry entry names (left by an interrupted registration)",
        n);
  }
  int restored = 0;
  for (const auto& e : *entries) {
    const PairConfig pc = pair_config(e.pair(), registry_->map_path(e.map_sha256()));
    auto rt = load_registered(pc, *ctx_->config->get(), e.map_sha256());
    Status s = rt.ok() ? Status() : rt.status();
    if (s.ok()) s = ctx_->room->add_pair(*rt);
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

Result<hoi::v1::Pair> PairStore::find(const std::string& id) const {
  for (const auto& v : ctx_->room->pairs()) {
    if (v.pair->config.id == id) {
      hoi::v1::Pair res;
      fill_pair(v, &res);
      return res;
    }
  }
  return not_found("pair '" + id + "' is not loaded");
}

Result<hoi::v1::Pair> PairStore::get(const std::string& pair_id) {
  auto p = find(pair_id);
  if (!p.ok()) {
    std::lock_guard lock(mu_);
    if (auto it = unrestored_.find(pair_id); it != unrestored_.end()) {
      return data_loss("pair '" + pair_id +
                       "' is registered but its map could not be loaded: " + it->second);
    }
  }
  return p;
}

hoi::v1::ListPairsResponse PairStore::list() const {
  hoi::v1::ListPairsResponse res;
  for (const auto& v : ctx_->room->pairs()) fill_pair(v, res.add_pairs());
  return res;
}

Status PairStore::validate(const hoi::v1::RegisterPairRequest& req) {
  if (!wire::valid_name(req.pair_id()))
    return invalid_argument("pair_id must be 1-64 characters of [A-Za-z0-9_.-]");
  const int sources = !req.map_path().empty() + !req.spec_path().empty() + !req.spec_yaml().empty();
  if (sources != 1)
    return invalid_argument("give exactly one of map_path, spec_path and spec_yaml");
  for (const std::string* path : {&req.map_path(), &req.spec_path()}) {
    if (path->empty()) continue;
    if (!fs::path(*path).is_absolute()) {
      return invalid_argument("'" + *path + "' must be an absolute path on the daemon's host");
    }
    std::error_code ec;
    if (!fs::is_regular_file(*path, ec))
      return not_found(*path + " does not exist on the daemon's host");
  }
  const std::string preset = req.preset().empty() ? "chair" : req.preset();
  if (!retarget::find_preset(preset).ok()) {
    return invalid_argument("preset must be one of " + retarget::preset_names() + ", got '" +
                            preset + "'");
  }
  if (!(req.follow() >= 0 && req.follow() <= 1) ||
      !(req.contact_distance_m() >= 0 && req.contact_distance_m() <= 1)) {
    return invalid_argument(
        "follow must lie in (0, 1] (0: default) and contact_distance_m in [0, 1]");
  }
  if (!req.target_object().empty() &&
      ctx_->config->get()->find_object(req.target_object()) == nullptr) {
    return not_found("object '" + req.target_object() + "' is not in the room");
  }
  std::lock_guard lock(mu_);
  return validate_existing_locked(req);
}

Status PairStore::validate_existing_locked(const hoi::v1::RegisterPairRequest& req) {
  for (const auto& v : ctx_->room->pairs()) {
    if (v.pair->config.id != req.pair_id()) continue;
    if (!v.pair->from_registry) {
      return failed_precondition("pair '" + req.pair_id() +
                                 "' comes from the room config; edit room.yaml and ReloadConfig");
    }
    if (!req.replace()) {
      return Status(
          StatusCode::kAlreadyExists,
          "pair '" + req.pair_id() + "' already exists (set replace to give it a new map)");
    }
  }
  return Status();
}

Result<hoi::v1::Pair> PairStore::install(const hoi::v1::RegisterPairRequest& req_in,
                                         const std::string& map_path) {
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
  spdlog::info("admin: pair '{}' {} (map {}, {} tets)", pc.id,
               req.replace() ? "registered or replaced" : "registered", pc.map,
               rt->map->data().tets.size());
  return find(pc.id);
}

Status PairStore::remove(const std::string& pair_id) {
  std::lock_guard lock(mu_);
  auto p = find(pair_id);
  if (!p.ok()) {
    // A registered pair whose map failed to load can still be removed from the registry.
    if (unrestored_.erase(pair_id) != 0) {
      HOI_RETURN_IF_ERROR(registry_->remove(pair_id));
      spdlog::info("admin: unloadable pair '{}' removed from the registry", pair_id);
      return Status();
    }
    return p.status();
  }
  if (p->origin() != "registry") {
    return failed_precondition("pair '" + pair_id + "' comes from the room config; edit room.yaml");
  }
  HOI_RETURN_IF_ERROR(registry_->remove(pair_id));
  (void)ctx_->room->remove_pair(pair_id);
  (void)registry_->collect_garbage();
  spdlog::info("admin: pair '{}' removed", pair_id);
  return Status();
}

}  // namespace hoi::srv
