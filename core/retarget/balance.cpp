#include "core/retarget/balance.h"

#include "core/geometry/polygon_2d.h"

namespace hoi::retarget {

void SupportPolygon::reserve(std::size_t n) {
  points_.reserve(n + 1);
  hull_.reserve(n + 2);  // convex_hull_2d's need (polygon_2d.h)
}

void SupportPolygon::clear() {
  points_.clear();
  hull_.clear();
}

void SupportPolygon::build() {
  hull_.clear();
  if (!points_.empty()) geo::convex_hull_2d(&points_, &hull_);
}

double SupportPolygon::signed_distance(const Vec3& c) const {
  return geo::signed_distance_to_convex(hull_, Eigen::Vector2d(c.x(), c.z()));
}

}  // namespace hoi::retarget
