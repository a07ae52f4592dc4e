#pragma once
/// \file
/// The first half of mesh cleanup (Kim et al. 2016, Sec. 3.1.2): a raw mesh — holes, many
/// components, duplicate and flipped faces — becomes a closed genus-0 surface O' around it.
///
/// Signed distance on a voxel grid: the unsigned distance to the triangles (AABB-tree closest
/// points) everywhere, and the sign from the generalized winding number, evaluated once per
/// connected region of grid points farther than the offset from the surface (the winding
/// number cannot change inside such a region, so one fast evaluation decides it). The offset
/// solid is {distance <= offset} ∪ {inside}; its boundary is extracted by marching tetrahedra
/// (six tets per cube along the main diagonal), which yields a closed 2-manifold for any grid
/// values. The offset grows until the largest component of that boundary is genus 0 (Euler
/// characteristic 2); smaller components (stray triangles far away) are dropped and counted.
///
/// Decimation and the shrink back onto the raw mesh follow in clean.h (clean_mesh).

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/progress.h"

namespace hoi::pre {

struct OffsetOptions {
  /// Grid cells along the longest side of the raw mesh's bounding box.
  int resolution = 64;
  /// First offset tried, in voxels; it grows by `growth` until the surface is genus 0.
  double initial_offset_voxels = 1.5;
  double growth = 1.5;
  int max_attempts = 10;
  /// Optional: called from the calling thread per slab of the distance grid and per attempt.
  ProgressFn progress{};

  Status validate() const;
};

struct OffsetSummary {
  double voxel_m = 0.0;
  double offset_m = 0.0;    ///< the offset that reached genus 0
  int attempts = 0;
  int dropped_components = 0;
  int euler_characteristic = 0;
  double grid_s = 0.0;      ///< distance and sign on the grid
  double extract_s = 0.0;   ///< marching tetrahedra and topology checks
};

/// A closed genus-0 surface enclosing `raw` at a small offset, outward oriented.
Result<geo::TriMesh> genus0_offset_surface(const geo::TriMesh& raw, const OffsetOptions& options = {},
                                           OffsetSummary* summary = nullptr);

/// Connected components of a triangle mesh (by shared vertices): a component index per
/// triangle, and the count.
int triangle_components(const geo::TriMesh& mesh, std::vector<int>* component_of_triangle);

}  // namespace hoi::pre
