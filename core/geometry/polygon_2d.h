#pragma once
/// \file
/// 2-D convex hulls and signed distances, for support polygons (ground projections, x and z).
/// Both work in caller-provided buffers so the per-frame path allocates nothing.

#include <Eigen/Core>
#include <vector>

namespace hoi::geo {

/// Convex hull of `points` (counter-clockwise, no repeated first point) by Andrew's monotone
/// chain. `points` is reordered. `hull` must have capacity >= points.size() + 1 to stay
/// allocation-free. 1 or 2 points give a point or a segment.
void convex_hull_2d(std::vector<Eigen::Vector2d>* points, std::vector<Eigen::Vector2d>* hull);

/// Signed distance from p to the convex polygon (negative inside, positive outside), and the
/// closest boundary point. An empty polygon gives +infinity.
double signed_distance_to_convex(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p,
                                 Eigen::Vector2d* closest = nullptr);

}  // namespace hoi::geo
