#pragma once
/// \file
/// ReloadConfig: re-reads room.yaml and applies what can change while serving — objects,
/// pairs, performer assignments — publishing the new snapshot to the live config (the one
/// owner every reader asks). A config pair is loaded again when its settings, its object's
/// placement or its map file (size and modification time) changed; a pair that fails to load
/// keeps serving the old one and the reply says why; registered pairs standing at a moved
/// object are loaded again at the new placement. Settings that need a restart (listeners,
/// TLS, threads) are listed in the reply, not applied.
///
/// Object placements stored over the admin RPC (server/placement_store.h) win over the
/// file's: a reload lays them over the fresh file before comparing, so an object the AR viewer
/// placed stays where it was placed (the reply's `stored_placements` lists them) until
/// ClearObjectPlacement. SetObjectPlacement and ClearObjectPlacement move an object through
/// the same path: the running config with the object moved is applied as a reload applies a
/// fresh file, so the pairs at the object are swapped exactly as a moved object's are.
///
/// Thread safety: reload() may run on any thread; it holds the pair store's lock.

#include <map>
#include <optional>
#include <string>

#include "hoi/v1/admin.pb.h"
#include "server/context.h"
#include "server/pair_store.h"
#include "server/placement_store.h"

namespace hoi::srv {

class ConfigReloader {
 public:
  /// `config_path`: the room.yaml to re-read (empty: the embedded default, which cannot be
  /// reloaded). The pointers must outlive this object.
  ConfigReloader(ServerContext* ctx, PairStore* store, PlacementStore* placements,
                 std::string config_path);

  Result<hoi::v1::ReloadConfigResponse> reload();

  /// Stores `placement` for its object (validated by the caller) and moves the object there,
  /// with every pair standing at it. not_found when the room has no such object; a failed
  /// store write changes nothing.
  Result<hoi::v1::ObjectPlacementResponse> set_placement(const hoi::v1::ObjectPlacement& placement);
  /// Drops `object_id`'s stored placement and moves it back to room.yaml's (an object no
  /// longer in the room: its stored placement is dropped, nothing moves).
  Result<hoi::v1::ObjectPlacementResponse> clear_placement(const std::string& object_id);

 private:
  /// Makes `fresh` (a parsed file, or the running config with an object moved) the served
  /// config: the pair swaps described above, under the store's lock.
  void apply_locked(const RoomConfig& fresh, hoi::v1::ReloadConfigResponse* res);
  /// Stores `pose` for object `id` (nullopt: drops its stored placement), then moves the object
  /// there (nullopt: back to room.yaml's); a failed store write changes nothing.
  Result<hoi::v1::ObjectPlacementResponse> move_object(const std::string& id,
                                                       const std::optional<FloorPose>& pose);

  /// A map file's size and modification time.
  static std::string map_stamp(const std::string& path);

  ServerContext* ctx_;
  PairStore* store_;
  PlacementStore* placements_;
  std::string config_path_;
  // Config pair id → map_stamp() of the map file it was loaded from (under the store's lock).
  std::map<std::string, std::string> map_stamps_;
};

}  // namespace hoi::srv
