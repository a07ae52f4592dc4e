#pragma once
/// \file
/// A parametric drinking glass: a solid of revolution about +Y with a cavity open at the top
/// (the surface runs from the outer bottom pole over the rim down to the cavity's bottom pole,
/// so it is one closed genus-0 surface). Like the chair, the triangulation depends only on the
/// template, so two glasses are an exact I1/I2 pair.
///
/// Frame: origin on the table below the glass's axis, +Y up.

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::assets {

struct GlassParams {
  double height_m = 0.14;
  double bottom_radius_m = 0.03;  ///< outer radius at the base
  double top_radius_m = 0.04;     ///< outer radius at the rim
  double wall_thickness_m = 0.005;
  double base_thickness_m = 0.012;

  Status validate() const;
};

struct GlassTemplate {
  int segments = 24;       ///< around the axis
  int wall_divisions = 8;  ///< along each wall (outer and inner)
  int base_divisions = 3;  ///< along the bottom, outside and inside
};

Result<geo::TriMesh> make_glass(const GlassParams& params, const GlassTemplate& tmpl = {});

}  // namespace hoi::assets
