#pragma once
/// \file
/// Decimation of a closed surface to a target vertex count (OpenMesh's decimater: quadric
/// error priority; collapses that flip a face normal, break the link condition or make
/// needle triangles are refused), so the topology — closed, genus 0 — is kept, and the result
/// never intersects itself. OpenMesh's modules judge each collapse by its own neighbourhood,
/// so two sheets of the surface a few millimetres apart (measured on Poly Haven sofa 03: its
/// cushions, 14 crossing triangle pairs at 3000 vertices) can be coarsened into each other.
/// Where the plain decimation crosses itself, it runs again with a quadric module that also
/// refuses every collapse whose new triangles would cross another triangle (a grid of the
/// faces), and where that still leaves crossings (OpenMesh computes a collapse's legality when
/// the vertex's neighbourhood changes, not when it happens), the vertices around them are
/// locked and it runs again, up to `kMaxDecimateRounds` times. It starts from the coarsest
/// intermediate plain decimation (kIntermediateFactors, each decimated from the finer one)
/// that is free of crossings, else from the input.

#include <array>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

inline constexpr int kMaxDecimateRounds = 6;
/// The repair starts from a plain decimation to the smallest of these multiples of the target
/// that is free of crossings (else from the input).
inline constexpr std::array<int, 3> kIntermediateFactors{4, 16, 64};

struct DecimateSummary {
  int vertices_before = 0;
  int vertices_after = 0;
  /// Decimations run (1 when the first result was free of self-intersections), the vertices
  /// locked around crossings in the last one, and the crossing triangle pairs it left (0 on
  /// success).
  int rounds = 0;
  int locked_vertices = 0;
  int crossing_pairs = 0;
  double seconds = 0.0;
};

/// Decimates `mesh` (closed, oriented, manifold) to about `target_vertices`; returns it
/// unchanged when it is already smaller. With `max_error_m` > 0 no collapse moves the surface
/// farther than that from the planes of the faces it replaces (the quadric error bound), so
/// the decimation may stop above the target: on boxy shapes an unbounded quadric decimation
/// down to a few hundred vertices cuts corners by centimetres. Fails if the result is no
/// longer closed and manifold with the same Euler characteristic, or still crosses itself
/// after the last round.
Result<geo::TriMesh> decimate(const geo::TriMesh& mesh, int target_vertices,
                              DecimateSummary* summary = nullptr, double max_error_m = 0.0);

}  // namespace hoi::pre
