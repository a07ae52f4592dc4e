#pragma once
/// \file
/// Static balance (Eq. 7's condition): a body is statically balanced when the ground projection
/// of its centre of mass lies inside the convex hull of the ground projections of its contacts
/// with the floor and the object. The retargeter keeps two polygons a frame: the person's (from
/// the contacts on the source side, which decides whether Eb is on) and the avatar's (from the
/// same contacts' targets on the target side, which Eb keeps the avatar's CoM over).
///
/// Thread safety: one per Retargeter; no allocation once reserve()d.

#include <Eigen/Dense>
#include <vector>

#include "core/common/conventions.h"

namespace hoi::retarget {

class SupportPolygon {
 public:
  /// Room for `n` points (no allocation afterwards).
  void reserve(std::size_t n);
  void clear();
  /// A contact point; its ground projection (x, z) joins the polygon at the next build().
  void add(const Vec3& p) { points_.emplace_back(p.x(), p.z()); }
  bool empty() const { return points_.empty(); }
  /// The convex hull of the points added since clear() (1 or 2 points: a point or a segment).
  void build();
  /// Signed distance of c's ground projection to the hull (negative inside); +∞ when empty.
  double signed_distance(const Vec3& c) const;
  /// Is c's ground projection within `tolerance` of the hull (inside counts)?
  bool supports(const Vec3& c, double tolerance = 0.0) const {
    return signed_distance(c) <= tolerance;
  }
  const std::vector<Eigen::Vector2d>& hull() const { return hull_; }

 private:
  std::vector<Eigen::Vector2d> points_, hull_;
};

}  // namespace hoi::retarget
