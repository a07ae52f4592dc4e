#pragma once
/// \file
/// Decimation of a closed surface to a target vertex count (OpenMesh's decimater: quadric
/// error priority; collapses that flip a face normal, break the link condition or make
/// needle triangles are refused), so the topology — closed, genus 0 — is kept.

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

struct DecimateSummary {
  int vertices_before = 0;
  int vertices_after = 0;
  double seconds = 0.0;
};

/// Decimates `mesh` (closed, oriented, manifold) to about `target_vertices`; returns it
/// unchanged when it is already smaller. With `max_error_m` > 0 no collapse moves the surface
/// farther than that from the planes of the faces it replaces (the quadric error bound), so
/// the decimation may stop above the target: on boxy shapes an unbounded quadric decimation
/// down to a few hundred vertices cuts corners by centimetres. Fails if the result is no
/// longer closed and manifold with the same Euler characteristic.
Result<geo::TriMesh> decimate(const geo::TriMesh& mesh, int target_vertices,
                              DecimateSummary* summary = nullptr, double max_error_m = 0.0);

}  // namespace hoi::pre
