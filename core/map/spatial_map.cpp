#include "core/map/spatial_map.h"

namespace hoi::map {

Result<std::shared_ptr<const SpatialMap>> SpatialMap::create(MapData data) {
  HOI_RETURN_IF_ERROR(validate_map_data(data));
  return std::shared_ptr<const SpatialMap>(new SpatialMap(std::move(data)));
}

SpatialMap::SpatialMap(MapData data)
    : data_(std::move(data)), locator_(geo::TetMesh{data_.source_positions, data_.tets}) {}

MappedPoint SpatialMap::map_point(const Vec3& p_in_source, std::int32_t* hint) const {
  MappedPoint out;
  out.p_in_target = p_in_source;
  const double r = data_.build.outer_radius_m;
  Vec3 q = p_in_source;
  double below_floor_m = 0.0;
  if (data_.build.floor_mode && q.y() < 0.0) {
    below_floor_m = q.y();
    q.y() = 0.0;
  }
  if ((q - data_.build.center).squaredNorm() >= r * r) return out;
  const std::int32_t start = hint != nullptr ? *hint : -1;
  const geo::TetLocation loc = locator_.locate(q, start);
  if (loc.tet < 0) return out;  // between the polyhedral E and the true sphere: identity
  if (hint != nullptr) *hint = loc.tet;
  const geo::Tet& t = data_.tets[static_cast<std::size_t>(loc.tet)];
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < 4; ++k) {
    p += loc.bary[k] *
         data_.target_positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
  }
  p.y() += below_floor_m;  // f(x, 0, z) + (0, y, 0) below the floor; a no-op above it
  out.p_in_target = p;
  out.region = data_.tet_regions[static_cast<std::size_t>(loc.tet)];
  return out;
}

void SpatialMap::map_points(std::span<const Vec3> p_in_source, std::span<Vec3> p_in_target,
                            std::span<Region> regions, std::span<std::int32_t> hints) const {
  HOI_CHECK(p_in_target.size() == p_in_source.size() && regions.size() == p_in_source.size() &&
            hints.size() == p_in_source.size());
  for (std::size_t i = 0; i < p_in_source.size(); ++i) {
    const MappedPoint m = map_point(p_in_source[i], &hints[i]);
    p_in_target[i] = m.p_in_target;
    regions[i] = m.region;
  }
}

}  // namespace hoi::map
