#pragma once
/// \file
/// Triangle meshes as flat arrays, and the checks the spatial map needs of its inner surfaces.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"

namespace hoi::geo {

/// A triangle mesh: connectivity kept apart from geometry.
struct TriMesh {
  /// #V vertex positions, metres, in the mesh's own frame.
  std::vector<Vec3> positions;
  /// #F triangles, each three indices into `positions`, counter-clockwise seen from outside
  /// (outward normals by the right-hand rule).
  std::vector<std::array<std::int32_t, 3>> triangles;

  std::size_t num_vertices() const { return positions.size(); }
  std::size_t num_triangles() const { return triangles.size(); }
};

/// Axis-aligned bounds of all vertices (empty box for an empty mesh).
Eigen::AlignedBox3d bounding_box(const TriMesh& mesh);

/// V - E + F over referenced vertices; 2 for a closed genus-0 surface.
int euler_characteristic(const TriMesh& mesh);

/// Checks that indices are in range, positions finite, no triangle is degenerate (repeated
/// index or zero area), and that the mesh is a closed, oriented 2-manifold: every directed
/// edge appears exactly once and its reverse exactly once. The message names the first
/// offending triangle or edge.
Status check_closed_oriented_manifold(const TriMesh& mesh);

/// Checks indices in range and finite positions only.
Status check_indices_and_finite(const TriMesh& mesh);

/// True when `a` and `b` have the same triangle list (the same connectivity).
bool same_connectivity(const TriMesh& a, const TriMesh& b);

/// Sum of triangle areas, m^2.
double surface_area(const TriMesh& mesh);

/// Signed enclosed volume (positive for outward-oriented closed meshes), m^3.
double signed_volume(const TriMesh& mesh);

/// Mean edge length over all triangle edges, metres.
double mean_edge_length(const TriMesh& mesh);

/// Triangles whose normal turns against itself from positions `from` to `to` (one triangle
/// list for both); with `count_degenerate` also those that lose their area in either.
int count_flipped(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                  const std::vector<std::array<std::int32_t, 3>>& triangles, bool count_degenerate);

}  // namespace hoi::geo
