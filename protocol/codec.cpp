#include "protocol/codec.h"

#include <cmath>
#include <unordered_set>

namespace hoi::wire {

void encode_skeleton(const body::Skeleton& skeleton, std::string_view joint_map,
                     hoi::v1::SkeletonDefinition* out) {
  out->Clear();
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    out->add_names(skeleton.name(j));
    out->add_parents(skeleton.parent(j));
    for (int k = 0; k < 3; ++k) out->add_offsets_m(static_cast<float>(skeleton.offset(j)[k]));
  }
  out->set_joint_map(std::string(joint_map));
}

Result<body::Skeleton> decode_skeleton(const hoi::v1::SkeletonDefinition& def) {
  const int n = def.names_size();
  if (n == 0) return invalid_argument("skeleton has no joints");
  if (n > kMaxJoints) {
    return invalid_argument("skeleton has " + std::to_string(n) + " joints; at most " +
                            std::to_string(kMaxJoints) + " are allowed");
  }
  if (def.parents_size() != n || def.offsets_m_size() != 3 * n) {
    return invalid_argument("skeleton arrays disagree: " + std::to_string(n) + " names, " +
                            std::to_string(def.parents_size()) + " parents, " +
                            std::to_string(def.offsets_m_size()) +
                            " offset values (want 3 per joint)");
  }
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;
  names.reserve(static_cast<std::size_t>(n));
  std::unordered_set<std::string_view> seen;
  for (int j = 0; j < n; ++j) {
    const std::string& name = def.names(j);
    if (name.empty() || name.size() > 128) {
      return invalid_argument("joint " + std::to_string(j) + " has an empty or over-long name");
    }
    if (!seen.insert(name).second)
      return invalid_argument("joint name '" + name + "' appears twice");
    const int p = def.parents(j);
    if ((j == 0 && p != -1) || (j > 0 && (p < 0 || p >= j))) {
      return invalid_argument("joint " + std::to_string(j) + " ('" + name + "') has parent " +
                              std::to_string(p) +
                              "; joints must be in topological order with the root first");
    }
    Vec3 o(def.offsets_m(3 * j), def.offsets_m(3 * j + 1), def.offsets_m(3 * j + 2));
    if (!o.allFinite() || o.norm() > 10.0) {
      return invalid_argument("joint '" + name + "' has a non-finite or absurd offset (over 10 m)");
    }
    names.push_back(name);
    parents.push_back(p);
    offsets.push_back(o);
  }
  return body::Skeleton::create(std::move(names), std::move(parents), std::move(offsets));
}

bool same_skeleton(const body::Skeleton& a, const body::Skeleton& b) {
  if (a.num_joints() != b.num_joints()) return false;
  for (int j = 0; j < a.num_joints(); ++j) {
    if (a.name(j) != b.name(j) || a.parent(j) != b.parent(j) ||
        (a.offset(j) - b.offset(j)).norm() > 1e-6) {
      return false;
    }
  }
  return true;
}

Status decode_frame(const hoi::v1::SkeletonFrame& frame, int num_joints, body::Pose* pose) {
  if (frame.root_position_m_size() != 3) return invalid_argument("root_position_m needs 3 values");
  if (frame.local_rotations_size() != 4 * num_joints) {
    return invalid_argument("local_rotations has " + std::to_string(frame.local_rotations_size()) +
                            " values; the skeleton needs " + std::to_string(4 * num_joints));
  }
  const Vec3 root(frame.root_position_m(0), frame.root_position_m(1), frame.root_position_m(2));
  if (!root.allFinite() || root.norm() > 1000.0)
    return invalid_argument("root position is non-finite or over 1 km away");
  // Check everything before writing anything, so a refused frame leaves the pose intact.
  const float* q = frame.local_rotations().data();
  for (int j = 0; j < num_joints; ++j) {
    const double x = q[4 * j], y = q[4 * j + 1], z = q[4 * j + 2], w = q[4 * j + 3];
    const double norm2 = x * x + y * y + z * z + w * w;
    if (!std::isfinite(norm2) || norm2 < 0.25 || norm2 > 4.0) {
      return invalid_argument("rotation of joint " + std::to_string(j) +
                              " is not a unit quaternion");
    }
  }
  pose->root_position = root;
  for (int j = 0; j < num_joints; ++j) {
    Eigen::Quaterniond r(q[4 * j + 3], q[4 * j], q[4 * j + 1], q[4 * j + 2]);
    r.normalize();
    pose->local_rotations[static_cast<std::size_t>(j)] = r;
  }
  return Status();
}

void encode_pose_arrays(const body::Pose& pose,
                        google::protobuf::RepeatedField<float>* root_position_m,
                        google::protobuf::RepeatedField<float>* local_rotations) {
  root_position_m->Clear();
  local_rotations->Clear();
  for (int k = 0; k < 3; ++k) root_position_m->Add(static_cast<float>(pose.root_position[k]));
  for (const Eigen::Quaterniond& r : pose.local_rotations) {
    local_rotations->Add(static_cast<float>(r.x()));
    local_rotations->Add(static_cast<float>(r.y()));
    local_rotations->Add(static_cast<float>(r.z()));
    local_rotations->Add(static_cast<float>(r.w()));
  }
}

void encode_frame(const body::Pose& pose, hoi::v1::SkeletonFrame* frame) {
  encode_pose_arrays(pose, frame->mutable_root_position_m(), frame->mutable_local_rotations());
}

Status check_version(const hoi::v1::Hello& hello) {
  if (!hello.has_version() || hello.version().major() != kProtocolMajor) {
    return failed_precondition(
        "protocol version " +
        (hello.has_version() ? std::to_string(hello.version().major()) : std::string("(none)")) +
        " is not supported; this daemon speaks " + std::to_string(kProtocolMajor) + "." +
        std::to_string(kProtocolMinor));
  }
  return Status();
}

bool valid_name(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace hoi::wire
