#pragma once
/// \file
/// Unity's humanoid (HumanBodyBones): the bone names and hierarchy the VMC protocol speaks,
/// which joint of a skeleton plays which bone, bone-local poses from forward kinematics, and
/// the change of frame between ours (right-handed, +Y up, a body facing +Z with its left on
/// +X) and Unity's (left-handed, +Y up, a humanoid facing +Z with its left on −X).
///
/// Thread safety: free functions over immutable tables; HumanoidMap is immutable once made.

#include <Eigen/Geometry>
#include <string_view>
#include <vector>

#include "core/body/joint_map.h"
#include "core/body/skeleton.h"

namespace hoi::body {

/// HumanBodyBones, in Unity's enum order (Hips = 0 ... UpperChest = 54; LastBone excluded).
inline constexpr int kHumanoidBones = 55;

/// "Hips", "LeftUpperLeg", ... for b in [0, kHumanoidBones).
std::string_view humanoid_bone_name(int b);
/// The bone's parent in Unity's humanoid hierarchy (-1 for Hips). Optional bones in between
/// (UpperChest, Shoulders, Toes) are parents where present; see HumanoidMap::parent_joint.
int humanoid_bone_parent(int b);
/// The bone called `name` (exact, case-sensitive, as VMC sends it), or -1.
int find_humanoid_bone(std::string_view name);
/// The bone that plays SMPL-22 role `role` (Hips for the pelvis, UpperChest for spine3, ...).
int humanoid_bone_of_role(Smpl role);

/// Our frame → Unity's, and back (the same map: a mirror is its own inverse).
///
/// Derivation. Both frames are +Y up and metres; one is right-handed, the other left-handed,
/// so the change of frame is a reflection M (det M = −1). For a reflection, M·(a × b) =
/// det(M)·(Ma × Mb) = −(Ma × Mb). A rotation by θ about the unit axis a,
///   R x = cos θ x + sin θ (a × x) + (1 − cos θ)(a·x) a,
/// seen through the mirror is R' = M R M:
///   R' x = cos θ x + sin θ M(a × Mx) + (1 − cos θ)(a·Mx) Ma
///        = cos θ x + sin θ ((−Ma) × x) + (1 − cos θ)((−Ma)·x)(−Ma),
/// the rotation by the same θ about the axis −Ma. A quaternion (w, v) = (cos θ/2, sin θ/2 a)
/// therefore maps to (w, −Mv): the components along the mirrored axis keep their sign, the
/// other two flip. Mirroring z gives (x, y, −z), (−qx, −qy, qz, qw); mirroring x gives
/// (−x, y, z), (qx, −qy, −qz, qw).
///
/// Which mirror. VMC bone rotations are relative to the receiver's rest pose: a humanoid
/// facing Unity's +Z, its left on −X (VRM's normalized T-pose: every bone's rotation identity).
/// Ours are relative to our skeleton's rest: facing +Z, left on +X (SMPL, DESIGN.md). The
/// mirror must carry our rest onto Unity's — forward to forward, the body's left to its left —
/// so identity stays identity and a rotation means the same motion on both bodies. Mirroring x
/// does (+Z → +Z, +X → −X). Mirroring z would carry our rest onto a humanoid facing −Z, and the
/// receiver would apply our rotations to its own body facing +Z: a left arm raised by a turn
/// about +Z comes out lowered (tests/core/body/humanoid_test.cpp shows both). This is
/// UniVRM's choice for glTF models facing +Z (VRM 1.0); its reversal of z is for VRM 0.x
/// models, which face −Z.
Vec3 unity_from_ours(const Vec3& p);
Eigen::Quaterniond unity_from_ours(const Eigen::Quaterniond& q);
inline Vec3 ours_from_unity(const Vec3& p) { return unity_from_ours(p); }
inline Eigen::Quaterniond ours_from_unity(const Eigen::Quaterniond& q) {
  return unity_from_ours(q);
}

/// Which joints of a concrete skeleton are humanoid bones, and each bone's humanoid parent.
struct HumanoidMap {
  /// Mapped joints in topological order (parents first); joints[0] is the Hips joint.
  std::vector<int> joints;
  /// Per entry of `joints`: its bone (HumanBodyBones index).
  std::vector<int> bones;
  /// Per entry of `joints`: the index into `joints` of its nearest mapped ancestor (-1 for Hips).
  std::vector<int> parent;
};

/// Maps `skeleton` onto the humanoid: a joint is a bone by its SMPL-22 role in `roles`
/// (make_smpl_joint_map), else by its own name (any "prefix:" stripped) when that is a
/// HumanBodyBones name, else by a Mixamo finger name ("LeftHandIndex1" → LeftIndexProximal).
/// A bone is taken once; end sites and joints outside the Hips' subtree are left out.
/// failed_precondition when no joint is the Hips (the pelvis role).
Result<HumanoidMap> make_humanoid_map(const Skeleton& skeleton, const JointMap& roles);

/// Bone-local poses of the mapped bones, in our frame: for entry i of `map.joints`, the
/// rotation and position relative to its humanoid parent's frame (the Hips: relative to the
/// skeleton's frame). Joints between two bones fold into the child's pose. `fk` is the
/// skeleton's forward kinematics; `rotations` and `positions` are resized to the bone count
/// (no allocation once sized).
void humanoid_local_poses(const HumanoidMap& map, const FkState& fk,
                          std::vector<Eigen::Quaterniond>* rotations, std::vector<Vec3>* positions);

}  // namespace hoi::body
