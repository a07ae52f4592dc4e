#pragma once
/// \file
/// A parametric chair whose triangulation depends only on the template (resolution, armrests),
/// never on the shape parameters: two chairs made from one template share connectivity, so
/// they are an exact I1/I2 pair with a known correspondence (vertex i ↔ vertex i).
///
/// Construction: the chair is a union of cells of a 3×L×3 lattice (four legs, the seat slab,
/// the back row above the seat, optionally one cantilevered armrest on each side attached only
/// to the back), the boundary faces of that union are subdivided and triangulated. The union
/// is face-connected and has no handle, so the surface is closed and genus 0 (χ = 2).
///
/// Frame: the object frame of DESIGN.md — origin on the floor below the seat centre, +Y up,
/// +Z the chair's front; leg bottoms lie exactly on y = 0.

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::assets {

/// Shape parameters; every length in metres.
struct ChairParams {
  double seat_height_m = 0.45;  ///< floor to top of the seat
  double seat_width_m = 0.46;   ///< along x
  double seat_depth_m = 0.42;   ///< along z
  double seat_thickness_m = 0.05;
  double back_height_m = 0.45;     ///< top of the seat to top of the back
  double back_angle_rad = 0.12;    ///< backward tilt of the back from vertical
  double leg_thickness_m = 0.045;  ///< square legs; also the back's thickness
  double armrest_height_m = 0.22;  ///< top of the seat to underside of the armrests
  double armrest_thickness_m = 0.04;

  /// Checks positivity and that the parts fit (legs narrower than half the seat, ...).
  Status validate(bool armrests) const;
};

/// What fixes the triangulation.
struct ChairTemplate {
  bool armrests = false;
  /// Subdivision multiplier: 1 gives 218 vertices, 2 gives 866, 3 gives 1946 (no armrests).
  int resolution = 2;
};

/// Builds the chair surface. Fails with invalid_argument for inconsistent parameters,
/// including any set whose surface would intersect itself (checked on the result).
Result<geo::TriMesh> make_chair(const ChairParams& params, const ChairTemplate& tmpl = {});

}  // namespace hoi::assets
