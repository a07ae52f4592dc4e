#include "core/body/humanoid.h"

#include <array>
#include <string>

namespace hoi::body {
namespace {

constexpr std::array<std::string_view, kHumanoidBones> kNames = {
    "Hips",
    "LeftUpperLeg",
    "RightUpperLeg",
    "LeftLowerLeg",
    "RightLowerLeg",
    "LeftFoot",
    "RightFoot",
    "Spine",
    "Chest",
    "Neck",
    "Head",
    "LeftShoulder",
    "RightShoulder",
    "LeftUpperArm",
    "RightUpperArm",
    "LeftLowerArm",
    "RightLowerArm",
    "LeftHand",
    "RightHand",
    "LeftToes",
    "RightToes",
    "LeftEye",
    "RightEye",
    "Jaw",
    "LeftThumbProximal",
    "LeftThumbIntermediate",
    "LeftThumbDistal",
    "LeftIndexProximal",
    "LeftIndexIntermediate",
    "LeftIndexDistal",
    "LeftMiddleProximal",
    "LeftMiddleIntermediate",
    "LeftMiddleDistal",
    "LeftRingProximal",
    "LeftRingIntermediate",
    "LeftRingDistal",
    "LeftLittleProximal",
    "LeftLittleIntermediate",
    "LeftLittleDistal",
    "RightThumbProximal",
    "RightThumbIntermediate",
    "RightThumbDistal",
    "RightIndexProximal",
    "RightIndexIntermediate",
    "RightIndexDistal",
    "RightMiddleProximal",
    "RightMiddleIntermediate",
    "RightMiddleDistal",
    "RightRingProximal",
    "RightRingIntermediate",
    "RightRingDistal",
    "RightLittleProximal",
    "RightLittleIntermediate",
    "RightLittleDistal",
    "UpperChest",
};

// Unity's humanoid hierarchy, by enum index (UpperChest, the last, sits between Chest and Neck).
constexpr int kHips = 0, kChest = 8, kHead = 10, kLeftHand = 17, kRightHand = 18, kUpperChest = 54;
constexpr int kLeftThumbProximal = 24, kRightThumbProximal = 39;
constexpr std::array<int, kHumanoidBones> kParents = [] {
  std::array<int, kHumanoidBones> p{};
  p[kHips] = -1;
  p[1] = kHips;  // LeftUpperLeg
  p[2] = kHips;
  p[3] = 1;  // LeftLowerLeg
  p[4] = 2;
  p[5] = 3;  // LeftFoot
  p[6] = 4;
  p[7] = kHips;        // Spine
  p[kChest] = 7;       // Chest
  p[9] = kUpperChest;  // Neck
  p[kHead] = 9;
  p[11] = kUpperChest;  // LeftShoulder
  p[12] = kUpperChest;
  p[13] = 11;  // LeftUpperArm
  p[14] = 12;
  p[15] = 13;  // LeftLowerArm
  p[16] = 14;
  p[kLeftHand] = 15;
  p[kRightHand] = 16;
  p[19] = 5;  // LeftToes
  p[20] = 6;
  p[21] = kHead;  // LeftEye
  p[22] = kHead;
  p[23] = kHead;  // Jaw
  for (int side = 0; side < 2; ++side) {
    const int first = side == 0 ? kLeftThumbProximal : kRightThumbProximal;
    const int hand = side == 0 ? kLeftHand : kRightHand;
    for (int finger = 0; finger < 5; ++finger) {
      const int proximal = first + 3 * finger;
      p[proximal] = hand;
      p[proximal + 1] = proximal;
      p[proximal + 2] = proximal + 1;
    }
  }
  p[kUpperChest] = kChest;
  return p;
}();

// Per SMPL-22 role (Smpl's order), its bone (the same correspondence as joint_map.cpp's
// "unity" table).
constexpr std::array<int, kSmplJoints> kBoneOfRole = {
    kHips, 1, 2,  7,  3,     4,  kChest, 5,  6,  kUpperChest, 19,
    20,    9, 11, 12, kHead, 13, 14,     15, 16, kLeftHand,   kRightHand};

std::string_view strip_prefix(std::string_view name) {
  const auto colon = name.rfind(':');
  return colon == std::string_view::npos ? name : name.substr(colon + 1);
}

// Mixamo's finger joints: "LeftHandThumb1".."LeftHandPinky3" (4 is the end site).
int mixamo_finger_bone(std::string_view name) {
  static constexpr std::array<std::string_view, 5> kFingers = {"Thumb", "Index", "Middle", "Ring",
                                                               "Pinky"};
  for (int side = 0; side < 2; ++side) {
    const std::string_view prefix = side == 0 ? "LeftHand" : "RightHand";
    if (name.substr(0, prefix.size()) != prefix) continue;
    const std::string_view rest = name.substr(prefix.size());
    for (int f = 0; f < 5; ++f) {
      const std::string_view finger = kFingers[static_cast<std::size_t>(f)];
      if (rest.size() != finger.size() + 1 || rest.substr(0, finger.size()) != finger) continue;
      const char digit = rest.back();
      if (digit < '1' || digit > '3') return -1;
      return (side == 0 ? kLeftThumbProximal : kRightThumbProximal) + 3 * f + (digit - '1');
    }
  }
  return -1;
}

}  // namespace

std::string_view humanoid_bone_name(int b) { return kNames[static_cast<std::size_t>(b)]; }
int humanoid_bone_parent(int b) { return kParents[static_cast<std::size_t>(b)]; }
int find_humanoid_bone(std::string_view name) {
  for (int b = 0; b < kHumanoidBones; ++b) {
    if (kNames[static_cast<std::size_t>(b)] == name) return b;
  }
  return -1;
}
int humanoid_bone_of_role(Smpl role) { return kBoneOfRole[static_cast<std::size_t>(role)]; }

Vec3 unity_from_ours(const Vec3& p) { return Vec3(-p.x(), p.y(), p.z()); }
Eigen::Quaterniond unity_from_ours(const Eigen::Quaterniond& q) {
  return Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
}

Result<HumanoidMap> make_humanoid_map(const Skeleton& s, const JointMap& roles) {
  const int n = s.num_joints();
  std::vector<int> bone_of_joint(static_cast<std::size_t>(n), -1);
  std::array<bool, kHumanoidBones> taken{};
  auto take = [&](int j, int b) {
    if (j < 0 || j >= n || b < 0 || taken[static_cast<std::size_t>(b)] || s.is_end_site(j) ||
        bone_of_joint[static_cast<std::size_t>(j)] >= 0) {
      return;
    }
    bone_of_joint[static_cast<std::size_t>(j)] = b;
    taken[static_cast<std::size_t>(b)] = true;
  };
  for (std::size_t r = 0; r < roles.role_to_joint.size() && r < kBoneOfRole.size(); ++r) {
    take(roles.role_to_joint[r], kBoneOfRole[r]);
  }
  for (int j = 0; j < n; ++j) {
    const std::string_view name = strip_prefix(s.name(j));
    const int b = find_humanoid_bone(name);
    take(j, b >= 0 ? b : mixamo_finger_bone(name));
  }
  int hips = -1;
  for (int j = 0; j < n; ++j) {
    if (bone_of_joint[static_cast<std::size_t>(j)] == kHips) hips = j;
  }
  if (hips < 0) {
    return failed_precondition(
        "the skeleton has no Hips (no joint plays the pelvis role or is named 'Hips')");
  }
  HumanoidMap m;
  std::vector<int> index_of_joint(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < n; ++j) {  // parents come before children: one pass in joint order
    const int b = bone_of_joint[static_cast<std::size_t>(j)];
    if (b < 0 || !s.is_ancestor_or_self(hips, j)) continue;
    int parent = -1;
    if (j != hips) {
      for (int a = s.parent(j); a >= 0; a = s.parent(a)) {
        if (index_of_joint[static_cast<std::size_t>(a)] >= 0) {
          parent = index_of_joint[static_cast<std::size_t>(a)];
          break;
        }
      }
    }
    index_of_joint[static_cast<std::size_t>(j)] = static_cast<int>(m.joints.size());
    m.joints.push_back(j);
    m.bones.push_back(b);
    m.parent.push_back(parent);
  }
  return m;
}

void humanoid_local_poses(const HumanoidMap& map, const FkState& fk,
                          std::vector<Eigen::Quaterniond>* rotations,
                          std::vector<Vec3>* positions) {
  const std::size_t n = map.joints.size();
  rotations->resize(n);
  positions->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(map.joints[i]);
    const int p = map.parent[i];
    if (p < 0) {
      (*rotations)[i] = Eigen::Quaterniond(fk.rotations[j]).normalized();
      (*positions)[i] = fk.positions[j];
      continue;
    }
    const auto pj = static_cast<std::size_t>(map.joints[static_cast<std::size_t>(p)]);
    const Mat3& parent_rotation = fk.rotations[pj];
    (*rotations)[i] =
        Eigen::Quaterniond(parent_rotation.transpose() * fk.rotations[j]).normalized();
    (*positions)[i] = parent_rotation.transpose() * (fk.positions[j] - fk.positions[pj]);
  }
}

}  // namespace hoi::body
