#pragma once
/// \file
/// Rigid ICP (Chen and Medioni 1992, point-to-plane; trimmed as in Chetverikov et al. 2002):
/// the rigid motion that moves a source surface onto a target surface. Each iteration matches
/// every source vertex to its closest point on the target, drops matches whose normals differ by
/// more than an angle, keeps the closest `trim_fraction` of the rest (so parts the other object
/// lacks — an armrest, a stretcher — do not drag the alignment), and solves the linearised
/// point-to-plane problem Σ (n_i · (R p_i + t − q_i))² for a small rotation about the source's
/// centroid and a translation.
///
/// correspond (correspond.h) runs it after the bounding-box alignment when no landmarks are
/// given: two objects in their object frames are roughly aligned already, and this removes the
/// remaining turn and shift before the non-rigid stage. In floor mode only a turn about +Y and a
/// shift along the floor are allowed, so what stands on the floor stays on it.

#include <Eigen/Geometry>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

struct RigidIcpOptions {
  int max_iterations = 30;
  /// Share of the (normal-compatible) matches kept each iteration, the closest ones (0, 1].
  double trim_fraction = 0.9;
  /// Matches whose normals differ by more than this are dropped, degrees.
  double max_normal_angle_deg = 60.0;
  /// Floor mode: rotation about +Y only, translation along x and z only.
  bool yaw_only = false;
  /// Stop when an iteration turns by less than this (radians) and moves by less than
  /// `converged_m` (metres).
  double converged_rad = 1e-7;
  double converged_m = 1e-7;
  /// Two objects in their object frames already agree roughly; a result turning more than this
  /// is a wrong local minimum between dissimilar shapes (a mug onto a wine glass can turn it
  /// upside down) and is rejected in favour of the identity. Degrees.
  double max_angle_deg = 30.0;

  Status validate() const;
};

struct RigidIcpSummary {
  int iterations = 0;
  int matches = 0;             ///< matches kept in the last iteration
  double initial_rms_m = 0.0;  ///< trimmed point-to-plane RMS before the first step
  double final_rms_m = 0.0;    ///< and after the last
  double angle_deg = 0.0;      ///< rotation angle of the result
  double translation_m = 0.0;  ///< length of the result's translation
  bool rejected = false;       ///< turned more than max_angle_deg: the identity is returned
};

/// The rigid motion target_from_source (applied to `source`'s positions) that best fits
/// `source` onto `target` by trimmed point-to-plane ICP, starting from the identity. Both
/// meshes in metres, in the same frame. Fails on empty meshes or invalid options; never
/// returns a motion worse than the identity (by the trimmed RMS) or one turning more than
/// max_angle_deg (then the identity, with `rejected` set).
Result<Eigen::Isometry3d> rigid_icp(const geo::TriMesh& source, const geo::TriMesh& target,
                                    const RigidIcpOptions& options = {},
                                    RigidIcpSummary* summary = nullptr);

}  // namespace hoi::pre
