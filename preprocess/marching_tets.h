#pragma once
/// \file
/// Marching tetrahedra on a regular grid's Kuhn triangulation (six tets per cube around the
/// diagonal (0,0,0)–(1,1,1); kuhn_topology.h reads topology in the same triangulation). For
/// any grid values with none exactly zero the zero level set is a closed, oriented
/// 2-manifold (it cannot reach the grid's border when the border values are positive); it
/// bounds the solid {value < 0}, which deformation-retracts onto the full subcomplex of the
/// grid points with negative values. Vertices sit on the tet edges at the linear zero
/// crossing; triangles are oriented with normals pointing from negative to positive values.

#include <Eigen/Core>
#include <vector>

#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

/// A regular grid of points: point (i, j, k) at `origin_m + voxel_m * (i, j, k)`, values
/// stored x-fastest: index (k * cells.y() + j) * cells.x() + i.
struct GridFrame {
  Vec3 origin_m = Vec3::Zero();
  double voxel_m = 0.0;
  Eigen::Vector3i cells = Eigen::Vector3i::Zero();  ///< points along x, y, z

  std::size_t size() const {
    return static_cast<std::size_t>(cells.x()) * static_cast<std::size_t>(cells.y()) *
           static_cast<std::size_t>(cells.z());
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(cells.y()) +
            static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(cells.x()) +
           static_cast<std::size_t>(i);
  }
  Eigen::Vector3i coords(std::size_t s) const {
    const auto nx = static_cast<std::size_t>(cells.x()), ny = static_cast<std::size_t>(cells.y());
    return {static_cast<int>(s % nx), static_cast<int>((s / nx) % ny),
            static_cast<int>(s / (nx * ny))};
  }
  Vec3 point(std::size_t s) const { return origin_m + voxel_m * coords(s).cast<double>(); }
};

/// The zero level set of `values` (#grid.size(), none exactly 0) on the grid's Kuhn
/// triangulation.
geo::TriMesh marching_tets(const GridFrame& grid, const std::vector<double>& values);

}  // namespace hoi::pre
