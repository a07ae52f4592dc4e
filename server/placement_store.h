#pragma once
/// \file
/// Object placements measured where the objects stand (the AR viewer's hit-test, set over the
/// admin RPC's SetObjectPlacement), kept in the daemon's store as STORE/placements.json
/// (protobuf JSON of `PlacementFile` in admin.proto) and written atomically, like the
/// registry (server/registry.h). A stored placement overrides room.yaml's `room_from_object`
/// for its object — at start, on ReloadConfig, and live — until it is cleared: the headset
/// measured the real object, the file only says where someone thought it stood.
///
/// Thread safety: every member may run on any thread (one mutex).

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "hoi/v1/admin.pb.h"
#include "server/config.h"

namespace hoi::srv {

class PlacementStore {
 public:
  /// `store_dir`: the daemon's store (created on the first write if missing).
  explicit PlacementStore(std::string store_dir) : dir_(std::move(store_dir)) {}

  /// Reads STORE/placements.json (none: no placements). A corrupt file is data_loss naming
  /// it: it is kept untouched, room.yaml's placements serve, and writes are refused until an
  /// operator fixes or removes it.
  Status load();

  /// Object id → stored placement.
  std::map<std::string, FloorPose> all() const;

  /// Stores (or replaces) `object_id`'s placement; the file is rewritten atomically and the
  /// in-memory table changes only if the write succeeded.
  Status set(const std::string& object_id, const FloorPose& pose);
  /// Drops `object_id`'s placement (not_found when it has none).
  Status clear(const std::string& object_id);

  std::string path() const { return dir_ + "/placements.json"; }

 private:
  Status write_locked(const std::map<std::string, FloorPose>& next);

  std::string dir_;
  mutable std::mutex mu_;
  std::map<std::string, FloorPose> placements_;
  bool corrupt_ = false;
};

/// Checks a placement from a client: object_id a valid name, every number finite, the position
/// within 100 m of the room's origin and within 1 m of the floor, yaw in [-360, 360] degrees.
/// The error names the field ("placement.x: ...").
Status validate_placement(const hoi::v1::ObjectPlacement& p);

/// Lays `stored` over `room`: each object with a stored placement takes it as room_from_object
/// and keeps room.yaml's in config_room_from_object. Returns the ids in `stored` that name no
/// object of `room` (such a placement stays stored but has nothing to move).
std::vector<std::string> apply_stored_placements(const std::map<std::string, FloorPose>& stored,
                                                 RoomConfig* room);

}  // namespace hoi::srv
