#pragma once
/// \file
/// The second half of mesh cleanup: the genus-0 offset surface O' is shrunk back towards the
/// raw mesh by non-rigid ICP in small steps. Each step matches every vertex to its closest
/// point on the raw mesh (kept only when it lies inwards of the vertex's normal) and solves
/// (matches farther than twice the initial mean offset — over holes of the raw mesh — are
/// rejected too) for a smooth displacement field, (W + α L) d = W (c − p), with L the graph
/// Laplacian of O' and α going from stiff to soft over the steps (the stiffness schedule of Amberg
/// et al. 2007, with per-vertex translations instead of affine transforms); no vertex moves more
/// than a third of its shortest edge per step. Where a step would flip a triangle, fold two
/// neighbours more than 120 degrees against each other, or make the surface intersect itself,
/// the vertices involved are frozen — the shrink stops there — and
/// the rest of the step goes on; every accepted surface is flip-free and free of
/// self-intersections. The final offset from the raw surface (mean, max) is reported.

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/progress.h"

namespace hoi::pre {

struct ShrinkOptions {
  int max_steps = 150;
  double stiffness_start = 20.0;
  double stiffness_end = 0.2;
  /// Stop when no vertex moves more than this in a step, metres.
  double converged_m = 2e-5;
  /// Stop this far from the raw surface, metres (clean_mesh sets it from the voxel size).
  /// Shrinking all the way pulls the surface into narrow pockets and concave corners where
  /// its sheets nearly touch; the interaction space then has tets a fraction of a millimetre
  /// thick that any deformation inverts (measured on the template chair pair 0.45 -> 0.42 m:
  /// shrunk all the way, 73 inverted tets were left after 20 s of the fold-free stage; stopped
  /// early, at a 1.2 cm mean offset, none after 12 s; half a voxel is the compromise).
  double min_offset_m = 0.0;
  /// Optional: called once per step (fraction = steps done / max_steps).
  ProgressFn progress{};

  Status validate() const;
};

struct ShrinkSummary {
  int steps = 0;
  bool stopped_by_guard = false;  ///< some vertices were frozen by the flip/intersection guard
  double mean_offset_m = 0.0;     ///< final distance of the vertices to the raw surface
  double max_offset_m = 0.0;
  double initial_mean_offset_m = 0.0;
  double initial_max_offset_m = 0.0;
  double seconds = 0.0;
};

Result<geo::TriMesh> shrink_wrap(const geo::TriMesh& surface, const geo::TriMesh& raw,
                                 const ShrinkOptions& options = {},
                                 ShrinkSummary* summary = nullptr);

}  // namespace hoi::pre
