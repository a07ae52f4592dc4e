#pragma once
/// \file
/// SpatialMap: the query side of f_M (Kim et al. 2016, Eq. 1). A point in the source object's
/// frame is located in a tet of M1; its barycentric coordinates applied to the same tet of M2
/// give the point in the target object's frame.
///
/// Outside the ball E the map is the identity (f_E = id, and E's vertices are fixed, so the
/// map is continuous across E). In floor mode a point below the floor maps as its projection
/// onto the floor plus the same depth below it, which keeps the map continuous at y = 0.
///
/// Thread safety: immutable after create(); queries are const and may run concurrently.
/// Each caller keeps its own hints (one per joint), which is what makes queries fast.

#include <cstdint>
#include <memory>
#include <span>

#include "core/common/status.h"
#include "core/geometry/tet_locator.h"
#include "core/map/map_data.h"

namespace hoi::map {

/// Result of mapping one point.
struct MappedPoint {
  Vec3 p_in_target = Vec3::Zero();
  Region region = Region::kOutside;
};

class SpatialMap {
 public:
  /// Validates `data` (validate_map_data) and builds the point locator.
  static Result<std::shared_ptr<const SpatialMap>> create(MapData data);

  /// Maps one point given in the source object's frame. `hint` (may be null) is the tet where
  /// the previous query of this joint landed; it is read and updated.
  MappedPoint map_point(const Vec3& p_in_source, std::int32_t* hint = nullptr) const;

  /// Maps a batch (one skeleton's joints). All spans have the same length; `hints` holds one
  /// hint per point and is updated (start with -1). Allocates nothing.
  void map_points(std::span<const Vec3> p_in_source, std::span<Vec3> p_in_target,
                  std::span<Region> regions, std::span<std::int32_t> hints) const;

  const MapData& data() const { return data_; }
  bool floor_mode() const { return data_.build.floor_mode; }
  const Vec3& center() const { return data_.build.center; }
  double outer_radius_m() const { return data_.build.outer_radius_m; }

 private:
  explicit SpatialMap(MapData data);

  MapData data_;
  geo::TetLocator locator_;
};

}  // namespace hoi::map
