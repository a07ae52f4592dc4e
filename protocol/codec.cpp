#include "protocol/codec.h"

#include <algorithm>
#include <array>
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

namespace {

constexpr double kPackScale = 16383.0;  // v in [-1, 1] -> round(v * 16383) + 16383
constexpr double kInvSqrt2 = 0.70710678118654752440;

}  // namespace

void pack_rotation(double x, double y, double z, double w, unsigned char* out) {
  std::array<double, 4> c = {x, y, z, w};
  double n = std::sqrt(x * x + y * y + z * z + w * w);
  if (!std::isfinite(n) || !(n > 0)) {  // nothing to pack: the identity
    c = {0.0, 0.0, 0.0, 1.0};
    n = 1.0;
  }
  int big = 0;
  for (int i = 0; i < 4; ++i) {
    c[static_cast<std::size_t>(i)] /= n;
    if (std::abs(c[static_cast<std::size_t>(i)]) > std::abs(c[static_cast<std::size_t>(big)]))
      big = i;
  }
  const double sign = c[static_cast<std::size_t>(big)] < 0 ? -1.0 : 1.0;
  std::uint64_t word = static_cast<std::uint64_t>(big);
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == big) continue;
    const double v = std::clamp(sign * c[static_cast<std::size_t>(i)] / kInvSqrt2, -1.0, 1.0);
    const auto q = static_cast<std::uint64_t>(std::lround(v * kPackScale) + 16383);
    word |= q << shift;
    shift += 15;
  }
  for (std::size_t b = 0; b < kPackedRotationBytes; ++b)
    out[b] = static_cast<unsigned char>(word >> (8 * b));
}

bool unpack_rotation(const unsigned char* in, Eigen::Quaterniond* q) {
  std::uint64_t word = 0;
  for (std::size_t b = 0; b < kPackedRotationBytes; ++b)
    word |= static_cast<std::uint64_t>(in[b]) << (8 * b);
  if ((word >> 47) != 0) return false;
  const int big = static_cast<int>(word & 3u);
  std::array<double, 4> c{};
  double sum = 0.0;
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == big) continue;
    const double v = static_cast<double>((word >> shift) & 0x7fffu);
    c[static_cast<std::size_t>(i)] = (v - kPackScale) / kPackScale * kInvSqrt2;
    sum += c[static_cast<std::size_t>(i)] * c[static_cast<std::size_t>(i)];
    shift += 15;
  }
  if (sum > 1.0 + 1e-3) return false;
  c[static_cast<std::size_t>(big)] = std::sqrt(std::max(0.0, 1.0 - sum));
  *q = Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  q->normalize();
  return true;
}

bool pack_frame_rotations(hoi::v1::SkeletonFrame* frame) {
  const int values = frame->local_rotations_size();
  if (values % 4 != 0) return false;
  std::string* packed = frame->mutable_packed_rotations();
  packed->resize(static_cast<std::size_t>(values / 4) * kPackedRotationBytes);
  auto* out = reinterpret_cast<unsigned char*>(packed->data());
  const float* q = frame->local_rotations().data();
  for (int j = 0; j < values / 4; ++j) {
    pack_rotation(q[4 * j], q[4 * j + 1], q[4 * j + 2], q[4 * j + 3],
                  out + static_cast<std::size_t>(j) * kPackedRotationBytes);
  }
  frame->clear_local_rotations();
  return true;
}

Status decode_frame(const hoi::v1::SkeletonFrame& frame, int num_joints, body::Pose* pose) {
  if (frame.root_position_m_size() != 3) return invalid_argument("root_position_m needs 3 values");
  const bool packed = !frame.packed_rotations().empty();
  if (packed && frame.local_rotations_size() != 0)
    return invalid_argument("a frame carries local_rotations or packed_rotations, not both");
  if (packed) {
    if (frame.packed_rotations().size() !=
        static_cast<std::size_t>(num_joints) * kPackedRotationBytes) {
      return invalid_argument(
          "packed_rotations has " + std::to_string(frame.packed_rotations().size()) +
          " bytes; the skeleton needs " + std::to_string(num_joints * kPackedRotationBytes));
    }
  } else if (frame.local_rotations_size() != 4 * num_joints) {
    return invalid_argument("local_rotations has " + std::to_string(frame.local_rotations_size()) +
                            " values; the skeleton needs " + std::to_string(4 * num_joints));
  }
  const Vec3 root(frame.root_position_m(0), frame.root_position_m(1), frame.root_position_m(2));
  if (!root.allFinite() || root.norm() > 1000.0)
    return invalid_argument("root position is non-finite or over 1 km away");
  // Check everything before writing anything, so a refused frame leaves the pose intact.
  if (packed) {
    const auto* in = reinterpret_cast<const unsigned char*>(frame.packed_rotations().data());
    Eigen::Quaterniond r;
    for (int j = 0; j < num_joints; ++j) {
      if (!unpack_rotation(in + static_cast<std::size_t>(j) * kPackedRotationBytes, &r)) {
        return invalid_argument("packed rotation of joint " + std::to_string(j) +
                                " is not a unit quaternion");
      }
    }
    pose->root_position = root;
    for (int j = 0; j < num_joints; ++j) {
      (void)unpack_rotation(in + static_cast<std::size_t>(j) * kPackedRotationBytes, &r);
      pose->local_rotations[static_cast<std::size_t>(j)] = r;
    }
    return Status();
  }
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

Status decode_object_pose(const hoi::v1::ObjectPose& pose, Vec3* position,
                          Eigen::Quaterniond* rotation) {
  if (pose.position_m_size() != 3 || pose.rotation_size() != 4) {
    return invalid_argument("source_object_pose needs 3 position_m and 4 rotation values, got " +
                            std::to_string(pose.position_m_size()) + " and " +
                            std::to_string(pose.rotation_size()));
  }
  const Vec3 p(pose.position_m(0), pose.position_m(1), pose.position_m(2));
  if (!p.allFinite() || p.norm() > 1000.0)
    return invalid_argument("source_object_pose position is non-finite or over 1 km away");
  Eigen::Quaterniond q(pose.rotation(3), pose.rotation(0), pose.rotation(1), pose.rotation(2));
  const double norm2 = q.squaredNorm();
  if (!std::isfinite(norm2) || norm2 < 0.25 || norm2 > 4.0)
    return invalid_argument("source_object_pose rotation is not a unit quaternion");
  q.normalize();
  *position = p;
  *rotation = q;
  return Status();
}

void encode_object_pose(const Vec3& position, const Eigen::Quaterniond& rotation,
                        hoi::v1::ObjectPose* pose) {
  pose->clear_position_m();
  pose->clear_rotation();
  for (int k = 0; k < 3; ++k) pose->add_position_m(static_cast<float>(position[k]));
  pose->add_rotation(static_cast<float>(rotation.x()));
  pose->add_rotation(static_cast<float>(rotation.y()));
  pose->add_rotation(static_cast<float>(rotation.z()));
  pose->add_rotation(static_cast<float>(rotation.w()));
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
