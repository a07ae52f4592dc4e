#pragma once
/// \file
/// The interaction space of Kim et al. 2016 (Sec. 3.1.1): the region between the object's
/// inner surface I and an outer sphere E of radius R, tetrahedralized with I's triangles kept.
///
/// Two modes:
/// - full ball (hand-held objects such as a glass): the ball of radius R, I inside it;
/// - floor (chairs, sofas, bikes): the half ball y >= 0. The object surface is cut at y = 0;
///   the floor disk is a boundary facet that contains the cut loops, and its vertices keep
///   y = 0 while sliding in x and z.
/// In both modes the object's interior is meshed too (region kInterior), so a joint that dips
/// into the object still maps continuously (an improvement over a hole in the map).

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/tet_mesh.h"
#include "core/geometry/tri_mesh.h"
#include "core/map/map_data.h"

namespace hoi::pre {

struct InteractionSpaceOptions {
  bool floor_mode = false;
  /// Radius of E, metres; 0 picks radius_factor * r_obj + radius_margin_m, where r_obj is the
  /// largest distance from the ball's centre to a vertex of I1 or I2.
  double outer_radius_m = 0.0;
  double radius_factor = 1.5;
  double radius_margin_m = 0.3;
  /// Target edge length of E's triangulation, metres; 0 picks R / 3.
  double outer_edge_m = 0.0;
  /// TetGen quality: radius-edge bound and maximum tet volume (0 = none).
  double radius_edge_ratio = 1.6;
  double max_tet_volume_m3 = 0.0;
  /// Vertices within this distance of y = 0 are snapped onto the floor (floor mode), metres.
  double floor_snap_m = 1e-6;
  /// Accept an I2 that intersects itself. TetGen meshes I1 only; I2 is boundary values, and
  /// a fold-free map takes I1 to an embedded surface, so a crossing I2 only means the map
  /// must move I's vertices (surface slack) or keep inverted tets, which the fold-free check
  /// reports. build_map sets it when the map starts from a warp and slack is on.
  bool target_may_intersect = false;

  Status validate() const;
};

struct InteractionSpace {
  /// M1: the inner surface's vertices first (indices 0..#I-1), then E's, the floor's, then
  /// TetGen's interior Steiner points. Tets are positively oriented.
  geo::TetMesh mesh;
  /// I1 after the floor cut is mesh.positions[0..#I-1]; these are the I2 positions of the same
  /// vertices, and the shared triangles.
  std::vector<Vec3> inner_target;
  std::vector<std::array<std::int32_t, 3>> inner_triangles;
  std::vector<std::uint8_t> vertex_flags;  ///< map::VertexFlag bits per vertex
  std::vector<map::Region> tet_regions;
  Vec3 center = Vec3::Zero();
  double outer_radius_m = 0.0;
  double outer_edge_m = 0.0;
  std::string tetgen_switches;
  double tetgen_s = 0.0;
};

/// Checks I1 and I2 (closed, oriented, same connectivity, no self-intersection), cuts them at
/// the floor in floor mode, builds E and the floor, and runs TetGen.
Result<InteractionSpace> build_interaction_space(const geo::TriMesh& inner_source,
                                                 const geo::TriMesh& inner_target,
                                                 const InteractionSpaceOptions& options);

/// The floor cut alone (exposed for tests): keeps the part of I1 with y >= 0, splitting
/// triangles that cross the floor, drops triangles lying on it, and applies the same
/// operations to I2. Vertices at y = 0 that no kept triangle uses are kept (they become floor
/// vertices with a known correspondence).
struct FloorCut {
  geo::TriMesh source;
  geo::TriMesh target;
};
Result<FloorCut> cut_at_floor(const geo::TriMesh& inner_source, const geo::TriMesh& inner_target,
                              double snap_m);

}  // namespace hoi::pre
