#pragma once
/// \file
/// MapData: everything a spatial map f_M is made of (Kim et al. 2016, Sec. 3.1), as plain
/// arrays. hoi-preprocess produces it, map_file.h stores it, SpatialMap queries it.
///
/// Invariants (checked by validate_map_data):
/// - M1 (`source_positions`) and M2 (`target_positions`) have the same #V and share `tets`.
/// - The inner surfaces come first: vertex i < #I of M1 is vertex i of I1, and of M2 of I2.
/// - Every tet has positive volume in M1.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/distance_grid.h"
#include "core/geometry/tet_mesh.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::map {

/// Where a point lies relative to the map's domain (the ball E, cut at the floor in floor
/// mode). Stored per tet as its byte value (map.proto: tet_regions); a tet is never kOutside.
enum class Region : std::uint8_t {
  kOutside = 0,           ///< outside E (or below the floor's projection); mapped by identity
  kInteractionSpace = 1,  ///< between the object surface I and E
  kInterior = 2,          ///< inside the object surface I
};

/// Per-vertex boundary flags.
enum VertexFlag : std::uint8_t {
  kVertexInner = 1,  ///< on the inner surface I (Dirichlet: f_I)
  kVertexOuter = 2,  ///< on the outer boundary E (Dirichlet: identity)
  kVertexFloor = 4,  ///< on the floor disk (y = 0 fixed, x and z slide)
};

struct MapBuildInfo {
  bool floor_mode = false;
  Vec3 center = Vec3::Zero();  ///< centre of E, source object frame, metres
  double outer_radius_m = 0.0;
  double max_tet_volume_m3 = 0.0;
  double radius_edge_ratio = 0.0;
  double outer_edge_m = 0.0;
  std::string tetgen_switches;
};

struct MapTimings {
  double tetgen_s = 0.0;
  double solve_s = 0.0;
  double untangle_s = 0.0;
  double total_s = 0.0;
};

/// Mirrors hoi.v1.MapStats (the JSON report of `hoi-preprocess build-map`).
struct MapStats {
  std::uint32_t vertices = 0;
  std::uint32_t tets = 0;
  std::uint32_t inner_vertices = 0;
  std::uint32_t inner_triangles = 0;
  std::uint32_t interior_tets = 0;
  std::uint32_t floor_vertices = 0;
  std::uint32_t outer_vertices = 0;
  std::uint32_t inverted_tets_before = 0;
  std::uint32_t inverted_tets_after = 0;
  double min_jacobian_det_before = 0.0;
  double min_jacobian_det = 0.0;
  std::uint32_t untangle_iterations = 0;
  std::uint32_t untangle_free_vertices = 0;
  MapTimings timings;
};

struct MapData {
  std::string generator;
  std::string source_name;
  std::string target_name;
  std::string source_mesh_sha256;
  std::string target_mesh_sha256;
  MapBuildInfo build;
  /// I1 and I2: positions in the source and target object frames; one triangle list.
  std::vector<Vec3> inner_source_positions;
  std::vector<Vec3> inner_target_positions;
  std::vector<std::array<std::int32_t, 3>> inner_triangles;
  /// M1 and M2 vertex positions (source / target object frame), metres.
  std::vector<Vec3> source_positions;
  std::vector<Vec3> target_positions;
  std::vector<geo::Tet> tets;
  std::vector<Region> tet_regions;         ///< #T, kInteractionSpace or kInterior
  std::vector<std::uint8_t> vertex_flags;  ///< #V, VertexFlag bits
  MapStats stats;
  /// Signed distance fields of the raw source and target objects (empty when not built).
  geo::DistanceGrid source_field;
  geo::DistanceGrid target_field;

  geo::TriMesh inner_source() const { return {inner_source_positions, inner_triangles}; }
  geo::TriMesh inner_target() const { return {inner_target_positions, inner_triangles}; }
};

/// Checks every invariant above plus counts, index ranges and finite values; the message
/// names the first problem found.
Status validate_map_data(const MapData& data);

/// SHA-256 (hex) of a mesh's positions (as little-endian doubles) and triangles (int32).
std::string mesh_sha256(const geo::TriMesh& mesh);

}  // namespace hoi::map
