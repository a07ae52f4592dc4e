#pragma once
/// \file
/// A loaded object pair: its config, spatial map and retarget options, and where the two
/// objects stand (the source in the remote capture frame, the target in the room).
///
/// Thread safety: immutable after load(); shared by every performer on the pair.

#include <memory>

#include "core/map/spatial_map.h"
#include "core/retarget/retargeter.h"
#include "server/config.h"

namespace hoi::srv {

/// A rigid placement: p_in_to = rotation · p_in_from + translation.
struct Placement {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Vec3 translation = Vec3::Zero();
  static Placement from(const FloorPose& pose);
  /// p_in_from = inverse() · p_in_to.
  Placement inverse() const;
  /// This placement after `inner`: p = this · (inner · p).
  Placement operator*(const Placement& inner) const;
};

struct PairRuntime {
  PairConfig config;
  std::shared_ptr<const map::SpatialMap> map;
  /// The map's per-frame data (I1 tree, I2, raw fields), built once and shared by every
  /// performer on the pair.
  std::shared_ptr<const retarget::PairModel> model;
  retarget::RetargetOptions options;
  Placement capture_from_source;
  Placement room_from_target;
  /// Registered over the admin RPC (with the stored map's hash), or from room.yaml.
  bool from_registry = false;
  std::string map_sha256;

  /// Reads and validates the map file, builds the options. The map's checksum and contents
  /// are checked (map::read_map_file); a bad file is an error naming it.
  static Result<std::shared_ptr<const PairRuntime>> load(const PairConfig& pair,
                                                         const RoomConfig& room);
};

}  // namespace hoi::srv
