#pragma once
/// \file
/// How closely a cleaned surface follows the raw object it stands for, measured against the
/// raw mesh (the object the user sees), never against an intermediate of the pipeline.
///
/// Points are sampled on a surface uniformly by area (a seeded generator: the same meshes
/// give the same figures) and their unsigned distances to the other surface are summarised.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/geometry/closest_point.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

/// Distances from sample points to a surface, metres.
struct DistanceStats {
  int samples = 0;
  double mean_m = 0.0;
  double p95_m = 0.0;
  double max_m = 0.0;
};

/// Summarises `distances` (any order; empty gives zeros).
DistanceStats summarize_distances(std::vector<double> distances);

/// `count` points on `mesh`, uniform by area, from a generator seeded with `seed`.
std::vector<Vec3> sample_surface(const geo::TriMesh& mesh, int count, std::uint32_t seed = 1);

/// Both ways between a raw object and a surface made from it. Raw samples on faces buried
/// inside the object (a soup of intersecting parts: a leg's top face inside the seat) are
/// not part of what anyone sees and are left out: a sample is buried when the generalized
/// winding number is above 0.4 just off the face on both sides (a face of a closed part
/// reads about 0 outside and 1 inside; a face inside an open shell — a sofa base without a
/// bottom — reads just under ½ on its outer side, and is no more visible for it).
struct SurfaceDeviation {
  DistanceStats raw_to_surface;  ///< visible raw surface points → the surface (parts lost)
  int buried_raw_samples = 0;    ///< raw samples left out as buried
  DistanceStats surface_to_raw;  ///< surface points → the raw mesh (surface that floats)
  /// Per axis, the surface's bounding-box size minus the raw one's, metres (positive: larger).
  Vec3 extent_growth_m = Vec3::Zero();
};

SurfaceDeviation surface_deviation(const geo::TriMesh& raw, const geo::TriMesh& surface,
                                   int samples = 4000);

}  // namespace hoi::pre
