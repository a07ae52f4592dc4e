#pragma once
/// \file
/// A signed distance field on a regular grid: the raw object's surface as the real-time path
/// sees it (contacts and penetration measured against the object as imported, not against the
/// map's cleaned surface I1/I2). Values at grid points are exact distances to the triangles,
/// negative inside (by the generalized winding number); between points the field is trilinear,
/// so it is exact on the points and within about a cell of the surface elsewhere, with a
/// continuous value and a piecewise-smooth gradient the solver can use.
///
/// Built offline (preprocess/distance_field.h), stored in the .hoimap (map.proto DistanceGrid).
///
/// Thread safety: immutable after construction; queries are const and allocate nothing.

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"

namespace hoi::geo {

struct DistanceGrid {
  Vec3 origin = Vec3::Zero();                        ///< position of grid point (0, 0, 0), metres
  double cell_m = 0.0;                               ///< spacing of the grid points
  Eigen::Vector3i points = Eigen::Vector3i::Zero();  ///< grid points per axis (each >= 2)
  std::vector<float> values;  ///< signed distance per point, x fastest, then y, then z

  bool empty() const { return values.empty(); }
  /// Signed distance at p (negative inside the object), and its gradient when asked. Outside
  /// the grid: the value at the nearest point of the grid plus the distance to it (an
  /// underestimate of the true distance there, always positive far from the object).
  double value(const Vec3& p, Vec3* gradient = nullptr) const;
  Eigen::AlignedBox3d box() const {
    return {origin, origin + cell_m * (points - Eigen::Vector3i::Ones()).cast<double>()};
  }
};

/// Counts, spacing and finite values; the message names the problem.
Status validate_distance_grid(const DistanceGrid& grid, const char* what);

}  // namespace hoi::geo
