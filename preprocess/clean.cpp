#include "preprocess/clean.h"

#include <algorithm>
#include <chrono>

namespace hoi::pre {

Status CleanOptions::validate() const {
  HOI_RETURN_IF_ERROR(surface.validate());
  if (target_vertices < 8) return invalid_argument("target_vertices must be at least 8");
  if (!(decimate_error_voxels >= 0 && decimate_error_voxels <= 10)) {
    return invalid_argument("decimate_error_voxels must lie in [0, 10]");
  }
  if (!(min_offset_voxels >= 0 && min_offset_voxels <= 10))
    return invalid_argument("min_offset_voxels must lie in [0, 10]");
  return shrink.validate();
}

Result<geo::TriMesh> clean_mesh(const geo::TriMesh& raw, const CleanOptions& options,
                                CleanSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  HOI_RETURN_IF_ERROR(options.validate());
  CleanSummary local;
  Genus0Options surface_options = options.surface;
  if (options.progress) surface_options.progress = sub_progress(options.progress, 0.0, 0.45);
  HOI_ASSIGN_OR_RETURN(const geo::TriMesh surface,
                       genus0_surface(raw, surface_options, &local.surface));
  report_progress(options.progress, 0.45,
                  "decimating " + std::to_string(surface.num_vertices()) + " vertices");
  HOI_ASSIGN_OR_RETURN(const geo::TriMesh decimated,
                       decimate(surface, options.target_vertices, &local.decimate,
                                options.decimate_error_voxels * local.surface.voxel_m));
  ShrinkOptions shrink = options.shrink;
  if (options.progress) shrink.progress = sub_progress(options.progress, 0.5, 1.0);
  shrink.min_offset_m =
      std::max(shrink.min_offset_m, options.min_offset_voxels * local.surface.voxel_m);
  HOI_ASSIGN_OR_RETURN(geo::TriMesh out, shrink_wrap(decimated, raw, shrink, &local.shrink));
  local.deviation = surface_deviation(raw, out);
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary != nullptr) *summary = local;
  return out;
}

}  // namespace hoi::pre
