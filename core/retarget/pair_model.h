#pragma once
/// \file
/// The immutable per-pair data the retargeter reads every frame: the map f_M, a closest-point
/// tree over I1 (contacts), I2 (contact targets), the raw objects' distance fields. Built once
/// per loaded pair and shared by every performer on it (building the tree per performer cost
/// each new performer the tree's construction and its memory).
///
/// Thread safety: immutable after create(); shared across threads.

#include <memory>

#include "core/geometry/closest_point.h"
#include "core/geometry/distance_grid.h"
#include "core/map/spatial_map.h"

namespace hoi::retarget {

struct PairModel {
  std::shared_ptr<const map::SpatialMap> map;  ///< null: the identity (floor contacts only)
  geo::TriangleTree source_surface;            ///< I1 (empty without a map)
  geo::TriMesh target_surface;                 ///< I2, same triangles as I1
  /// The raw source and target fields (both or neither; point into `map`).
  const geo::DistanceGrid* source_field = nullptr;
  const geo::DistanceGrid* target_field = nullptr;

  static std::shared_ptr<const PairModel> create(std::shared_ptr<const map::SpatialMap> map);
};

}  // namespace hoi::retarget
