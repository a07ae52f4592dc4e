#include "server/config_reload.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>

namespace hoi::srv {

namespace fs = std::filesystem;

namespace {

/// Where `pair`'s target object stands in `room` (nullopt: no such object).
std::optional<FloorPose> placement(const RoomConfig& room, const PairConfig& pair) {
  const ObjectConfig* o = room.find_object(pair.target_object);
  return o == nullptr ? std::nullopt : std::optional<FloorPose>(o->room_from_object);
}

}  // namespace

ConfigReloader::ConfigReloader(ServerContext* ctx, PairStore* store, PlacementStore* placements,
                               std::string config_path)
    : ctx_(ctx), store_(store), placements_(placements), config_path_(std::move(config_path)) {
  for (const PairConfig& pc : ctx_->config->get()->pairs) map_stamps_[pc.id] = map_stamp(pc.map);
}

std::string ConfigReloader::map_stamp(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto mtime = fs::last_write_time(path, ec);
  return std::to_string(size) + " " + std::to_string(mtime.time_since_epoch().count());
}

Result<hoi::v1::ReloadConfigResponse> ConfigReloader::reload() {
  if (config_path_.empty()) {
    return failed_precondition(
        "the daemon runs the embedded default room; start it with --config to reload one");
  }
  HOI_ASSIGN_OR_RETURN(RoomConfig fresh, load_room_config(config_path_));
  const auto lock = store_->lock();
  hoi::v1::ReloadConfigResponse res;
  // The stored placements win over the file's (the header says why).
  const auto stored = placements_->all();
  for (const std::string& id : apply_stored_placements(stored, &fresh)) {
    res.add_errors("object '" + id +
                   "' has a stored placement but the new config has no such object; the "
                   "placement stays stored (ClearObjectPlacement drops it)");
  }
  for (const ObjectConfig& o : fresh.objects) {
    if (o.config_room_from_object) res.add_stored_placements(o.id);
  }
  apply_locked(fresh, &res);
  spdlog::info("config reloaded from {}: {} added, {} removed, {} replaced, {} error(s){}{}",
               config_path_, res.added_size(), res.removed_size(), res.replaced_size(),
               res.errors_size(),
               res.restart_required_size() > 0 ? "; some changes wait for a restart" : "",
               res.stored_placements_size() > 0
                   ? "; " + std::to_string(res.stored_placements_size()) +
                         " object(s) keep their stored placement over the file's"
                   : "");
  return res;
}

Result<hoi::v1::ObjectPlacementResponse> ConfigReloader::set_placement(
    const hoi::v1::ObjectPlacement& placement) {
  return move_object(
      placement.object_id(),
      FloorPose{Vec3(placement.x(), placement.y(), placement.z()), placement.yaw_deg()});
}

Result<hoi::v1::ObjectPlacementResponse> ConfigReloader::clear_placement(
    const std::string& object_id) {
  return move_object(object_id, std::nullopt);
}

Result<hoi::v1::ObjectPlacementResponse> ConfigReloader::move_object(
    const std::string& id, const std::optional<FloorPose>& pose) {
  const auto lock = store_->lock();
  RoomConfig next = *ctx_->config->get();
  auto it = std::find_if(next.objects.begin(), next.objects.end(),
                         [&](const ObjectConfig& o) { return o.id == id; });
  if (it == next.objects.end()) {
    // A placement stored for an object room.yaml no longer has can still be dropped.
    if (!pose && placements_->all().count(id) != 0) {
      HOI_RETURN_IF_ERROR(placements_->clear(id));
      spdlog::info("admin: stored placement of object '{}' (not in the room) dropped", id);
      hoi::v1::ObjectPlacementResponse out;
      out.mutable_placement()->set_object_id(id);
      out.set_origin("config");
      return out;
    }
    return not_found("object '" + id + "' is not in the room");
  }
  // Stored before it is served: a placement the daemon uses survives a restart.
  if (pose) {
    HOI_RETURN_IF_ERROR(placements_->set(id, *pose));
    if (!it->config_room_from_object) it->config_room_from_object = it->room_from_object;
    it->room_from_object = *pose;
  } else {
    HOI_RETURN_IF_ERROR(placements_->clear(id));
    if (it->config_room_from_object) it->room_from_object = *it->config_room_from_object;
    it->config_room_from_object.reset();
  }
  hoi::v1::ObjectPlacementResponse out;
  auto* p = out.mutable_placement();
  p->set_object_id(id);
  p->set_x(it->room_from_object.position.x());
  p->set_y(it->room_from_object.position.y());
  p->set_z(it->room_from_object.position.z());
  p->set_yaw_deg(it->room_from_object.yaw_deg);
  out.set_origin(pose ? "store" : "config");
  hoi::v1::ReloadConfigResponse res;
  apply_locked(next, &res);
  for (const auto& r : res.replaced()) out.add_replaced(r);
  for (const auto& e : res.errors()) out.add_errors(e);
  spdlog::info(
      "admin: object '{}' {} ({:.3f}, {:.3f}, {:.3f}) m, yaw {:.1f} deg; {} pair(s) moved{}", id,
      pose ? "placed at" : "back at room.yaml's", p->x(), p->y(), p->z(), p->yaw_deg(),
      out.replaced_size(),
      out.errors_size() > 0 ? ", " + std::to_string(out.errors_size()) + " error(s)" : "");
  return out;
}

void ConfigReloader::apply_locked(const RoomConfig& fresh, hoi::v1::ReloadConfigResponse* out) {
  hoi::v1::ReloadConfigResponse& res = *out;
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
      res.add_errors("pair '" + pc.id +
                     "' is registered over the admin RPC; remove it there first");
      refused.insert(pc.id);
      continue;
    }
    const PairConfig* was = old.find_pair(pc.id);
    if (it != loaded.end() && was != nullptr && *was == pc &&
        placement(old, *was) == placement(fresh, pc) && map_stamps_[pc.id] == stamp) {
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
    auto placed = PairStore::load_registered(rt->config, fresh, rt->map_sha256);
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
}

}  // namespace hoi::srv
