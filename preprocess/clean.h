#pragma once
/// \file
/// Mesh cleanup as one call (Kim et al. 2016, Sec. 3.1.2; issue 3): a raw mesh becomes a
/// closed genus-0 surface O' close to it — the genus-0 offset surface (offset_surface.h),
/// decimated to a target vertex count (decimate.h), then shrunk back onto the raw mesh by the
/// guarded non-rigid shrink (shrink_wrap.h). `hoi-preprocess clean` and `pair` both run this.

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/decimate.h"
#include "preprocess/offset_surface.h"
#include "preprocess/progress.h"
#include "preprocess/shrink_wrap.h"

namespace hoi::pre {

struct CleanOptions {
  OffsetOptions offset;
  /// Decimate the offset surface to about this many vertices.
  int target_vertices = 3000;
  ShrinkOptions shrink;
  /// The shrink stops this many voxels of the distance grid short of the raw surface
  /// (ShrinkOptions::min_offset_m; a value set there directly wins when larger).
  double min_offset_voxels = 0.5;
  /// Optional: offset surface 0–0.45, decimation 0.45–0.5, shrink 0.5–1. Replaces the
  /// progress callbacks of `offset` and `shrink` for the duration of the call.
  ProgressFn progress{};

  Status validate() const;
};

struct CleanSummary {
  OffsetSummary offset;
  DecimateSummary decimate;
  ShrinkSummary shrink;
  double seconds = 0.0;  ///< the whole cleanup
};

/// Cleans `raw` (metres, any triangle soup with finite coordinates). Fails when no genus-0
/// offset surface is found within the offset schedule, or the mesh is empty or degenerate.
Result<geo::TriMesh> clean_mesh(const geo::TriMesh& raw, const CleanOptions& options = {},
                                CleanSummary* summary = nullptr);

}  // namespace hoi::pre
