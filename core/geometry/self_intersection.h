#pragma once
/// \file
/// Detects pairs of triangles of one mesh that intersect other than along their shared
/// vertices or edges. TetGen crashes on self-intersecting input, so every surface is checked
/// here before it reaches the mesher.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/geometry/tri_mesh.h"

namespace hoi::geo {

struct SelfIntersectionOptions {
  /// Stop after this many intersecting pairs.
  int max_reported = 16;
  /// Tolerance, relative to the bounding-box diagonal, under which touching counts as
  /// intersecting for triangles that share no vertex.
  double relative_tolerance = 1e-9;
};

/// Intersecting triangle pairs (i < j); empty when the surface is free of self-intersections.
/// Coplanar overlaps are detected for triangles that share no vertex; a coplanar fold between
/// neighbours (sharing an edge or a vertex) is not.
std::vector<std::pair<std::int32_t, std::int32_t>> find_self_intersections(
    const TriMesh& mesh, const SelfIntersectionOptions& options = {});

/// Whether triangles a and b (vertex ids ia, ib; positions) intersect other than along
/// their shared vertices or edges, as find_self_intersections judges a pair: edge-sharing
/// neighbours never do; `tolerance` in metres.
bool triangles_cross(const std::array<std::int32_t, 3>& ia, const std::array<Vec3, 3>& a,
                     const std::array<std::int32_t, 3>& ib, const std::array<Vec3, 3>& b,
                     double tolerance);

/// True when segment [p, q] crosses triangle (a, b, c) (strictly inside the triangle and the
/// segment, up to `tolerance` metres).
bool segment_intersects_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                                 const Vec3& c, double tolerance);

}  // namespace hoi::geo
