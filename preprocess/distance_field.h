#pragma once
/// \file
/// The raw object's signed distance field for the .hoimap (core/geometry/distance_grid.h):
/// exact distances to the triangles at every grid point (closest points on an AABB tree), the
/// sign from the generalized winding number, which holds on soups with holes and flipped faces.
/// Signs are decided per region: grid points farther from the surface than half a cell
/// diagonal form 6-connected regions the surface cannot cross, each decided by a few winding
/// evaluations when they agree (point by point when they do not: a hole in the raw mesh wider
/// than the band); points nearer the surface get their own evaluation.

#include "core/common/status.h"
#include "core/geometry/distance_grid.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

struct DistanceFieldOptions {
  /// Beyond the object's bounding box on every side, metres: the field covers where contacts
  /// and penetration are looked at (contact distance plus its band, with room).
  double margin_m = 0.2;
  /// Cells along the longest side of the object's box, within [min_cell_m, max_cell_m].
  int cells_longest = 80;
  double min_cell_m = 0.002;
  double max_cell_m = 0.02;

  Status validate() const;
};

Result<geo::DistanceGrid> make_distance_grid(const geo::TriMesh& mesh,
                                             const DistanceFieldOptions& options = {});

}  // namespace hoi::pre
