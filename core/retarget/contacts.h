#pragma once
/// \file
/// Where a joint in contact with the object goes on the new object. The harmonic map only
/// approximately preserves distances near the surface (it compresses the space under a lowered
/// seat), so a contact joint's Ep target is not its f_M image but the point at the person's
/// offset from the corresponding point of I2: the same triangle, the same barycentrics, the
/// offset turned with the triangle's normal. On maps with raw distance fields the target then
/// moves along the raw target's normal by d_source(x) − d_target(x₂) at the corresponding
/// surface points x (on I1) and x₂ (on I2), so the joint is as far from the raw target there
/// as the person was from the raw source — only where both map surfaces follow their raw
/// objects (within 2 cm, trust fading to 0 at 4 cm): the image of a part the target lacks
/// floats away from anything real and must not pull a joint towards it.
///
/// Thread safety: pure functions of immutable inputs; no allocation.

#include <optional>

#include "core/common/conventions.h"
#include "core/geometry/closest_point.h"
#include "core/geometry/distance_grid.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::retarget {

/// The map's surfaces (same triangles) and, when the map has them, the raw objects' fields.
struct ContactSurfaces {
  const geo::TriMesh* source = nullptr;  ///< I1
  const geo::TriMesh* target = nullptr;  ///< I2
  const geo::DistanceGrid* source_field = nullptr;
  const geo::DistanceGrid* target_field = nullptr;
  bool raw_contacts = true;  ///< use the fields when both are present
};

/// How far the raw contact correction is trusted where the map's surfaces are `apart_m` from
/// their raw objects (the larger of the two): 1 up to 2 cm, 0 from 4 cm, linear between.
double raw_contact_trust(double apart_m);

/// The contact target of a person's joint `p` whose closest point on I1 is `hit`; nullopt
/// when the triangle is degenerate on either surface (then the caller keeps f_M(p)).
std::optional<Vec3> object_contact_target(const ContactSurfaces& s, const geo::ClosestPoint& hit,
                                          const Vec3& p);

}  // namespace hoi::retarget
