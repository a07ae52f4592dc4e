#pragma once
/// \file
/// Closest points on a triangle mesh: an AABB tree over the triangles with distance pruning.
/// Used for contacts (joint within a distance of the object surface) and metrics.
///
/// Thread safety: immutable after construction; queries are const and allocate nothing.

#include <cstdint>

#include "core/geometry/aabb_tree.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::geo {

struct ClosestPoint {
  Vec3 point = Vec3::Zero();
  double distance = 0.0;
  std::int32_t triangle = -1;
};

/// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

class TriangleTree;

/// Mean and maximum distance from the vertices of `from` to the surface in `to`, metres.
void vertex_distance_stats(const TriMesh& from, const TriangleTree& to, double* mean, double* max);

class TriangleTree {
 public:
  TriangleTree() = default;
  explicit TriangleTree(TriMesh mesh);

  /// Closest point of the mesh to `p`; triangle -1 for an empty mesh.
  ClosestPoint closest(const Vec3& p) const;
  /// Closest point of `p` on the triangles that face the way `normal` (unit) does, within
  /// acos(min_cos): (face normal · normal) >= min_cos. Triangle -1 when none does.
  ClosestPoint closest_facing(const Vec3& p, const Vec3& normal, double min_cos) const;
  const TriMesh& mesh() const { return mesh_; }
  bool empty() const { return mesh_.triangles.empty(); }

 private:
  TriMesh mesh_;
  AabbTree tree_;  // over the triangles' boxes
};

}  // namespace hoi::geo
