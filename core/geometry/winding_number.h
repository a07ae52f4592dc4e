#pragma once
/// \file
/// Generalized winding number of a triangle mesh at a point (Jacobson, Kavan, Sorkine-Hornung
/// 2013, "Robust Inside-Outside Segmentation using Generalized Winding Numbers"): the sum of
/// signed solid angles of the triangles seen from p, over 4π. 1 inside a closed outward-
/// oriented surface, 0 outside, fractional near holes. This is the exact O(#F) sum; the
/// hierarchical evaluation for voxel grids belongs to mesh cleanup.

#include "core/geometry/tri_mesh.h"

namespace hoi::geo {

/// Signed solid angle (steradians) of triangle (a, b, c) seen from p (Van Oosterom and
/// Strackee 1983); positive when p lies behind the triangle (on the side opposite its
/// right-hand normal), so points inside an outward-oriented closed mesh sum to +4π. On the
/// triangle itself (in its plane, within 1e-12 relative, and inside it) it is 0, the mean of
/// the limits ±2π from either side, so the winding number on a closed surface is 1/2.
double solid_angle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

/// Winding number of `mesh` at `p` (dimensionless).
double winding_number(const TriMesh& mesh, const Vec3& p);

}  // namespace hoi::geo
