#pragma once
/// \file
/// The canonical bodies and the tables that map other skeletons onto them. The solver works
/// on any hierarchy; a JointMap tells it which joint plays which SMPL-22 (or MANO-16) role.
/// Joints without a role are carried through unchanged.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "core/body/skeleton.h"

namespace hoi::body {

/// SMPL-22 joints (DESIGN.md "Conventions"), in SMPL's order.
enum class Smpl : std::uint8_t {
  kPelvis,
  kLeftHip,
  kRightHip,
  kSpine1,
  kLeftKnee,
  kRightKnee,
  kSpine2,
  kLeftAnkle,
  kRightAnkle,
  kSpine3,
  kLeftFoot,
  kRightFoot,
  kNeck,
  kLeftCollar,
  kRightCollar,
  kHead,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftWrist,
  kRightWrist,
};
inline constexpr int kSmplJoints = 22;

/// "pelvis", "left_hip", ...
std::string_view smpl_name(Smpl j);
/// SMPL-22's own parent of each role (-1 for the pelvis).
int smpl_parent(Smpl j);
/// End effectors of the paper's Ep weighting: head, wrists, ankles and feet.
bool smpl_is_end_effector(Smpl j);

/// MANO-16: wrist, then thumb, index, middle, ring, pinky, three joints each (base to tip).
inline constexpr int kManoJoints = 16;
std::string_view mano_name(int j);
int mano_parent(int j);
/// Fingertip joints (the last of each finger) are the hand's end effectors.
bool mano_is_end_effector(int j);

/// Which joint of a concrete skeleton plays each role (-1 when it has none).
struct JointMap {
  std::vector<int> role_to_joint;  ///< one entry per role (22 for SMPL, 16 for MANO)
  int matched() const;
};

/// Named tables: "cmu" (CMU BVH, e.g. cgspeed's MotionBuilder-friendly files), "mixamo"
/// (Mixamo / Unity humanoid names, any "prefix:" stripped), "cc" (Reallusion CC_Base rigs),
/// "asf" (CMU / HDM05 ASF bone names), "unity" (Unity HumanBodyBones), "smpl" (SMPL-22's
/// own names).
/// "auto" picks the table that matches most joints. A FILE holds "role = joint" lines that
/// override or complete a table. Fails if the pelvis is not found.
Result<JointMap> make_smpl_joint_map(
    const Skeleton& skeleton, std::string_view table,
    const std::vector<std::pair<std::string, std::string>>& overrides = {});

/// Parses "role = joint_name" lines (# comments) into overrides.
Result<std::vector<std::pair<std::string, std::string>>> parse_joint_map_overrides(
    std::string_view text);

/// A skeleton whose joints are exactly SMPL-22, with offsets of an average adult (metres) —
/// the procedural test body. Joint i is role i.
Skeleton smpl_skeleton(double height_m = 1.75);

/// A MANO-16 hand (wrist at the origin, fingers along +X, palm facing -Y), metres.
Skeleton mano_skeleton(double hand_length_m = 0.19);

}  // namespace hoi::body
