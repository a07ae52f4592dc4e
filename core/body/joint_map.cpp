#include "core/body/joint_map.h"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace hoi::body {
namespace {

constexpr std::array<std::string_view, kSmplJoints> kSmplNames = {
    "pelvis",     "left_hip",    "right_hip",    "spine1",     "left_knee",     "right_knee",
    "spine2",     "left_ankle",  "right_ankle",  "spine3",     "left_foot",     "right_foot",
    "neck",       "left_collar", "right_collar", "head",       "left_shoulder", "right_shoulder",
    "left_elbow", "right_elbow", "left_wrist",   "right_wrist"};
constexpr std::array<int, kSmplJoints> kSmplParents = {-1, 0, 0, 0, 1,  2,  3,  4,  5,  6,  7,
                                                       8,  9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

// Per role, the joint names of each table (same order as kSmplNames).
constexpr std::array<std::string_view, kSmplJoints> kCmu = {
    "Hips",        "LeftUpLeg",    "RightUpLeg",    "LowerBack", "LeftLeg",     "RightLeg",
    "Spine",       "LeftFoot",     "RightFoot",     "Spine1",    "LeftToeBase", "RightToeBase",
    "Neck",        "LeftShoulder", "RightShoulder", "Head",      "LeftArm",     "RightArm",
    "LeftForeArm", "RightForeArm", "LeftHand",      "RightHand"};
constexpr std::array<std::string_view, kSmplJoints> kMixamo = {
    "Hips",        "LeftUpLeg",    "RightUpLeg",    "Spine",    "LeftLeg",     "RightLeg",
    "Spine1",      "LeftFoot",     "RightFoot",     "Spine2",   "LeftToeBase", "RightToeBase",
    "Neck",        "LeftShoulder", "RightShoulder", "Head",     "LeftArm",     "RightArm",
    "LeftForeArm", "RightForeArm", "LeftHand",      "RightHand"};
constexpr std::array<std::string_view, kSmplJoints> kCc = {
    "CC_Base_Hip",         "CC_Base_L_Thigh",    "CC_Base_R_Thigh",    "CC_Base_Waist",
    "CC_Base_L_Calf",      "CC_Base_R_Calf",     "CC_Base_Spine01",    "CC_Base_L_Foot",
    "CC_Base_R_Foot",      "CC_Base_Spine02",    "CC_Base_L_ToeBase",  "CC_Base_R_ToeBase",
    "CC_Base_NeckTwist01", "CC_Base_L_Clavicle", "CC_Base_R_Clavicle", "CC_Base_Head",
    "CC_Base_L_Upperarm",  "CC_Base_R_Upperarm", "CC_Base_L_Forearm",  "CC_Base_R_Forearm",
    "CC_Base_L_Hand",      "CC_Base_R_Hand"};

// Unity HumanBodyBones.
constexpr std::array<std::string_view, kSmplJoints> kUnity = {
    "Hips",         "LeftUpperLeg",  "RightUpperLeg", "Spine",      "LeftLowerLeg", "RightLowerLeg",
    "Chest",        "LeftFoot",      "RightFoot",     "UpperChest", "LeftToes",     "RightToes",
    "Neck",         "LeftShoulder",  "RightShoulder", "Head",       "LeftUpperArm", "RightUpperArm",
    "LeftLowerArm", "RightLowerArm", "LeftHand",      "RightHand"};

// CMU and HDM05 ASF bone names; a bone's joint sits at the bone's start (core/body/asf_amc.h).
constexpr std::array<std::string_view, kSmplJoints> kAsf = {
    "root",     "lfemur",   "rfemur",  "lowerback", "ltibia",    "rtibia",    "upperback", "lfoot",
    "rfoot",    "thorax",   "ltoes",   "rtoes",     "lowerneck", "lclavicle", "rclavicle", "head",
    "lhumerus", "rhumerus", "lradius", "rradius",   "lwrist",    "rwrist"};

std::string strip_prefix(std::string_view name) {
  const auto colon = name.rfind(':');
  return std::string(colon == std::string_view::npos ? name : name.substr(colon + 1));
}

JointMap apply_table(const Skeleton& s, const std::array<std::string_view, kSmplJoints>& table) {
  JointMap m;
  m.role_to_joint.assign(kSmplJoints, -1);
  for (int r = 0; r < kSmplJoints; ++r) {
    for (int j = 0; j < s.num_joints(); ++j) {
      if (!s.is_end_site(j) && strip_prefix(s.name(j)) == table[static_cast<std::size_t>(r)]) {
        m.role_to_joint[static_cast<std::size_t>(r)] = j;
        break;
      }
    }
  }
  return m;
}

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

}  // namespace

std::string_view smpl_name(Smpl j) { return kSmplNames[static_cast<std::size_t>(j)]; }
int smpl_parent(Smpl j) { return kSmplParents[static_cast<std::size_t>(j)]; }
bool smpl_is_end_effector(Smpl j) {
  return j == Smpl::kHead || j == Smpl::kLeftWrist || j == Smpl::kRightWrist ||
         j == Smpl::kLeftAnkle || j == Smpl::kRightAnkle || j == Smpl::kLeftFoot ||
         j == Smpl::kRightFoot;
}

std::string_view mano_name(int j) {
  static constexpr std::array<std::string_view, kManoJoints> kNames = {
      "wrist",   "thumb1",  "thumb2", "thumb3", "index1", "index2", "index3", "middle1",
      "middle2", "middle3", "ring1",  "ring2",  "ring3",  "pinky1", "pinky2", "pinky3"};
  return kNames[static_cast<std::size_t>(j)];
}
int mano_parent(int j) { return j == 0 ? -1 : ((j - 1) % 3 == 0 ? 0 : j - 1); }
bool mano_is_end_effector(int j) { return j > 0 && (j - 1) % 3 == 2; }

int JointMap::matched() const {
  return static_cast<int>(
      std::count_if(role_to_joint.begin(), role_to_joint.end(), [](int j) { return j >= 0; }));
}

Result<std::vector<std::pair<std::string, std::string>>> parse_joint_map_overrides(
    std::string_view text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::string t = trim(line);
    if (t.empty()) continue;
    const auto eq = t.find('=');
    if (eq == std::string::npos)
      return invalid_argument("joint map line " + std::to_string(n) + ": expected 'role = joint'");
    out.emplace_back(trim(t.substr(0, eq)), trim(t.substr(eq + 1)));
  }
  return out;
}

Result<JointMap> make_smpl_joint_map(
    const Skeleton& s, std::string_view table,
    const std::vector<std::pair<std::string, std::string>>& overrides) {
  JointMap m;
  if (table == "cmu") {
    m = apply_table(s, kCmu);
  } else if (table == "mixamo") {
    m = apply_table(s, kMixamo);
  } else if (table == "cc") {
    m = apply_table(s, kCc);
  } else if (table == "smpl") {
    m = apply_table(s, kSmplNames);
  } else if (table == "unity") {
    m = apply_table(s, kUnity);
  } else if (table == "asf") {
    m = apply_table(s, kAsf);
  } else if (table == "auto") {
    for (const auto* t : {&kCmu, &kMixamo, &kCc, &kSmplNames, &kAsf, &kUnity}) {
      JointMap c = apply_table(s, *t);
      if (c.matched() > m.matched()) m = c;
    }
  } else {
    return invalid_argument("unknown joint-name table '" + std::string(table) +
                            "' (cmu, mixamo, unity, cc, smpl, asf, auto)");
  }
  if (m.role_to_joint.empty()) m.role_to_joint.assign(kSmplJoints, -1);
  for (const auto& [role, joint] : overrides) {
    const auto it = std::find(kSmplNames.begin(), kSmplNames.end(), role);
    if (it == kSmplNames.end()) return invalid_argument("unknown SMPL-22 role '" + role + "'");
    const int j = s.find(joint);
    if (j < 0) return invalid_argument("joint map: the skeleton has no joint '" + joint + "'");
    m.role_to_joint[static_cast<std::size_t>(it - kSmplNames.begin())] = j;
  }
  if (m.role_to_joint[0] < 0) return invalid_argument("joint map: no joint plays the pelvis");
  // Roles must respect the hierarchy: a role's joint descends from its SMPL parent's joint.
  for (int r = 1; r < kSmplJoints; ++r) {
    const int j = m.role_to_joint[static_cast<std::size_t>(r)];
    const int pr = kSmplParents[static_cast<std::size_t>(r)];
    const int pj = m.role_to_joint[static_cast<std::size_t>(pr)];
    if (j >= 0 && pj >= 0 && (j == pj || !s.is_ancestor_or_self(pj, j))) {
      return invalid_argument("joint map: '" + s.name(j) + "' (" +
                              std::string(kSmplNames[static_cast<std::size_t>(r)]) +
                              ") does not descend from '" + s.name(pj) + "'");
    }
  }
  return m;
}

Skeleton smpl_skeleton(double height_m) {
  const double k = height_m / 1.75;
  // Offsets of an average adult in T-pose, metres, +Y up, +Z forward, +X to the body's left.
  const std::array<Vec3, kSmplJoints> o = {
      Vec3(0, 0.93, 0),     Vec3(0.09, -0.07, 0),    Vec3(-0.09, -0.07, 0),
      Vec3(0, 0.11, -0.02), Vec3(0, -0.40, 0.005),   Vec3(0, -0.40, 0.005),
      Vec3(0, 0.13, 0.01),  Vec3(0, -0.41, -0.03),   Vec3(0, -0.41, -0.03),
      Vec3(0, 0.06, 0.02),  Vec3(0, -0.06, 0.13),    Vec3(0, -0.06, 0.13),
      Vec3(0, 0.22, -0.02), Vec3(0.07, 0.12, -0.01), Vec3(-0.07, 0.12, -0.01),
      Vec3(0, 0.09, 0.04),  Vec3(0.12, 0.04, -0.01), Vec3(-0.12, 0.04, -0.01),
      Vec3(0.26, 0, -0.02), Vec3(-0.26, 0, -0.02),   Vec3(0.25, 0, 0),
      Vec3(-0.25, 0, 0)};
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;
  for (int j = 0; j < kSmplJoints; ++j) {
    names.emplace_back(kSmplNames[static_cast<std::size_t>(j)]);
    parents.push_back(kSmplParents[static_cast<std::size_t>(j)]);
    offsets.push_back(k * o[static_cast<std::size_t>(j)]);
  }
  return Skeleton::create(names, parents, offsets).value();
}

Skeleton mano_skeleton(double hand_length_m) {
  const double k = hand_length_m / 0.19;
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;
  // Finger bases across the palm (z), then phalanges along +x.
  const std::array<Vec3, 5> base = {Vec3(0.025, -0.01, 0.035), Vec3(0.09, 0, 0.025),
                                    Vec3(0.095, 0, 0.005), Vec3(0.09, 0, -0.015),
                                    Vec3(0.08, 0, -0.033)};
  const std::array<std::array<double, 2>, 5> len = {
      {{0.035, 0.03}, {0.04, 0.025}, {0.045, 0.028}, {0.042, 0.026}, {0.032, 0.02}}};
  for (int j = 0; j < kManoJoints; ++j) {
    names.emplace_back(mano_name(j));
    parents.push_back(mano_parent(j));
    if (j == 0) {
      offsets.push_back(Vec3::Zero());
      continue;
    }
    const int finger = (j - 1) / 3;
    const int phal = (j - 1) % 3;
    const Vec3 dir = finger == 0 ? Vec3(0.7, -0.2, 0.68).normalized() : Vec3::UnitX();
    offsets.push_back(
        k *
        (phal == 0
             ? base[static_cast<std::size_t>(finger)]
             : dir * len[static_cast<std::size_t>(finger)][static_cast<std::size_t>(phal - 1)]));
  }
  return Skeleton::create(names, parents, offsets).value();
}

}  // namespace hoi::body
