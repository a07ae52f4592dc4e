#pragma once
/// \file
/// Mesh cleanup as one call (Kim et al. 2016, Sec. 3.1.2): a raw mesh becomes a closed
/// genus-0 surface O' that hugs it — the topology-controlled surface (genus0_surface.h),
/// decimated to a target vertex count (decimate.h), then shrunk onto the raw mesh by the
/// guarded non-rigid shrink (shrink_wrap.h). How far O' is from the raw object, both ways, is
/// measured against the raw mesh (fidelity.h). `hoi-preprocess clean` and `pair` run this.

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/decimate.h"
#include "preprocess/fidelity.h"
#include "preprocess/genus0_surface.h"
#include "preprocess/progress.h"
#include "preprocess/shrink_wrap.h"

namespace hoi::pre {

struct CleanOptions {
  Genus0Options surface;
  /// Decimate the genus-0 surface to about this many vertices...
  int target_vertices = 3000;
  /// ...moving it at most this many voxels (decimate.h's error bound; the decimation stops
  /// above the target rather than cut corners).
  double decimate_error_voxels = 0.5;
  ShrinkOptions shrink;
  /// The shrink stops this many voxels short of the raw surface
  /// (ShrinkOptions::min_offset_m; a value set there directly wins when larger).
  double min_offset_voxels = 0.5;
  /// Optional: genus-0 surface 0–0.45, decimation 0.45–0.5, shrink 0.5–1. Replaces the
  /// progress callbacks of `surface` and `shrink` for the duration of the call.
  ProgressFn progress{};

  Status validate() const;
};

struct CleanSummary {
  Genus0Summary surface;
  DecimateSummary decimate;
  ShrinkSummary shrink;
  /// The cleaned surface against the raw mesh.
  SurfaceDeviation deviation;
  double seconds = 0.0;  ///< the whole cleanup
};

/// Cleans `raw` (metres, any triangle soup with finite coordinates). Fails when the mesh is
/// empty or degenerate.
Result<geo::TriMesh> clean_mesh(const geo::TriMesh& raw, const CleanOptions& options = {},
                                CleanSummary* summary = nullptr);

}  // namespace hoi::pre
