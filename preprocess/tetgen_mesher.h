#pragma once
/// \file
/// The only door to TetGen (AGPL-3.0, H. Si, "TetGen, a Delaunay-based quality tetrahedral mesh
/// generator", ACM TOMS 2015). Everything else in hoi talks to this header, which includes no
/// TetGen type, so the licence boundary is one file: tetgen_mesher.cpp.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/tet_mesh.h"

namespace hoi::pre {

/// A piecewise linear complex: points and planar facets. A facet is a list of polygons that
/// lie in one plane; a polygon may be a closed loop (3+ vertices), a segment (2) or a single
/// vertex (1) that the facet's triangulation must contain.
struct Plc {
  std::vector<Vec3> points;
  std::vector<std::vector<std::vector<std::int32_t>>> facets;
};

struct TetgenOptions {
  /// Radius-edge ratio bound (TetGen's q); 0 disables quality refinement.
  double radius_edge_ratio = 1.6;
  /// Minimum dihedral angle bound in degrees (the second q value); 0 leaves TetGen's default.
  double min_dihedral_deg = 0.0;
  /// Maximum tet volume (TetGen's a), m^3; 0 for none.
  double max_volume_m3 = 0.0;
  /// Keep every boundary facet's triangulation (Y): no Steiner point on the boundary, so the
  /// input points keep their indices and the boundary triangles survive unchanged.
  bool preserve_boundary = true;

  Status validate() const;
  /// The switch string passed to tetrahedralize().
  std::string switches() const;
};

struct TetgenResult {
  /// Input points first, in input order, then TetGen's Steiner points.
  geo::TetMesh mesh;
  std::string switches;
};

/// Tetrahedralizes the volume bounded by `plc`. TetGen's own errors (it throws an int code
/// when built as a library) become a Status with TetGen's meaning of the code.
Result<TetgenResult> tetrahedralize(const Plc& plc, const TetgenOptions& options);

}  // namespace hoi::pre
