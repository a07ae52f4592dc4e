#include "server/vmc_decoder.h"

#include <lo/lo.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

namespace hoi::srv {
namespace {

constexpr int kMaxBundleDepth = 8;
constexpr double kMaxPositionM = 1000.0;

struct MessageDeleter {
  void operator()(void* m) const { lo_message_free(m); }
};
using Message = std::unique_ptr<void, MessageDeleter>;

std::uint32_t read_be32(const char* p) {
  std::uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return lo_otoh32(v);
}

// liblo's argument pointers point into the message's data at 4-byte steps, but lo_arg is a
// union with 8-byte members: reading a member through them is a misaligned access (UBSan
// says so). The values are read as bytes instead.
float arg_float(const lo_arg* a) {
  float f = 0;
  std::memcpy(&f, a, sizeof f);
  return f;
}
std::int32_t arg_int(const lo_arg* a) {
  std::int32_t i = 0;
  std::memcpy(&i, a, sizeof i);
  return i;
}
const char* arg_string(const lo_arg* a) { return reinterpret_cast<const char*>(a); }

// Position and quaternion from argv[first..first+6]; false for bad values.
Status read_pose(lo_arg** argv, int first, Vec3* p, Eigen::Quaterniond* q, std::string_view what) {
  double v[7];
  for (int k = 0; k < 7; ++k) {
    v[k] = arg_float(argv[first + k]);
    if (!std::isfinite(v[k]))
      return invalid_argument(std::string(what) + ": a value is not finite");
  }
  const Vec3 pos(v[0], v[1], v[2]);
  if (pos.norm() > kMaxPositionM) {
    return invalid_argument(std::string(what) + ": position farther than 1 km");
  }
  const Eigen::Quaterniond rot(v[6], v[3], v[4], v[5]);
  const double norm = rot.norm();
  if (norm < 0.5 || norm > 2.0) {
    return invalid_argument(std::string(what) + ": quaternion is not unit (norm " +
                            std::to_string(norm) + ")");
  }
  *p = pos;
  *q = rot.normalized();
  return Status();
}

// The types string starts with `want`.
bool types_start(const char* types, std::string_view want) {
  return std::string_view(types).substr(0, want.size()) == want;
}

Status apply_message(const char* data, std::size_t n, VmcState* state, VmcDatagramSummary* sum) {
  int result = 0;
  // lo_message_deserialise copies what it needs and never writes to `data`.
  Message m(lo_message_deserialise(const_cast<char*>(data), n, &result));
  if (!m)
    return invalid_argument("not an OSC message (liblo error " + std::to_string(result) + ")");
  ++sum->messages;
  const std::string_view path(data);  // validated and NUL-terminated by liblo
  const char* types = lo_message_get_types(m.get());
  lo_arg** argv = lo_message_get_argv(m.get());
  if (path == "/VMC/Ext/Bone/Pos") {
    if (std::strcmp(types, "sfffffff") != 0) {
      return invalid_argument("/VMC/Ext/Bone/Pos: arguments ',' + '" + std::string(types) +
                              "', want ',sfffffff'");
    }
    const int b = body::find_humanoid_bone(arg_string(argv[0]));
    if (b < 0) {
      ++sum->ignored;
      return Status();
    }
    const auto i = static_cast<std::size_t>(b);
    HOI_RETURN_IF_ERROR(read_pose(argv, 1, &state->bone_positions[i], &state->bone_rotations[i],
                                  "/VMC/Ext/Bone/Pos"));
    state->has_bone.set(i);
    ++sum->bones;
  } else if (path == "/VMC/Ext/Root/Pos") {
    if (!types_start(types, "sfffffff")) {
      return invalid_argument("/VMC/Ext/Root/Pos: arguments ',' + '" + std::string(types) +
                              "', want ',sfffffff'");
    }
    HOI_RETURN_IF_ERROR(
        read_pose(argv, 1, &state->root_position, &state->root_rotation, "/VMC/Ext/Root/Pos"));
  } else if (path == "/VMC/Ext/OK") {
    if (types[0] != 'i') return invalid_argument("/VMC/Ext/OK: the first argument must be int32");
    state->loaded = arg_int(argv[0]);
    if (state->loaded != 0) sum->frame_end = true;
  } else if (path == "/VMC/Ext/T") {
    if (std::strcmp(types, "f") != 0 || !std::isfinite(arg_float(argv[0])))
      return invalid_argument("/VMC/Ext/T: want one finite float");
    state->time_s = arg_float(argv[0]);
  } else {
    ++sum->ignored;
  }
  return Status();
}

Status apply_element(const char* data, std::size_t n, int depth, VmcState* state,
                     VmcDatagramSummary* sum) {
  static constexpr char kBundle[8] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', '\0'};
  if (n >= 8 && std::memcmp(data, kBundle, 8) == 0) {
    if (depth >= kMaxBundleDepth) return invalid_argument("bundles nested too deep");
    if (n < 16) return invalid_argument("bundle shorter than its header");
    // "#bundle\0", an 8-byte time tag, then elements: a big-endian int32 size and that many
    // bytes (a multiple of 4), OSC 1.0.
    std::size_t at = 16;
    while (at < n) {
      if (n - at < 4) return invalid_argument("bundle element size cut short");
      const std::uint32_t size = read_be32(data + at);
      at += 4;
      if (size == 0 || size % 4 != 0 || size > n - at)
        return invalid_argument("bundle element of size " + std::to_string(size) + " with " +
                                std::to_string(n - at) + " bytes left");
      HOI_RETURN_IF_ERROR(apply_element(data + at, size, depth + 1, state, sum));
      at += size;
    }
    return Status();
  }
  if (n == 0 || data[0] != '/') return invalid_argument("neither an OSC message nor a bundle");
  return apply_message(data, n, state, sum);
}

}  // namespace

Result<VmcDatagramSummary> decode_vmc_datagram(const char* data, std::size_t n, VmcState* state) {
  if (n % 4 != 0) return invalid_argument("OSC packets are a multiple of 4 bytes");
  VmcState next = *state;
  VmcDatagramSummary sum;
  HOI_RETURN_IF_ERROR(apply_element(data, n, 0, &next, &sum));
  *state = next;
  return sum;
}

Result<VmcRig> make_vmc_rig(const VmcState& state) {
  if (!state.has_bone.test(0)) return failed_precondition("no /VMC/Ext/Bone/Pos for Hips yet");
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;
  VmcRig rig;
  std::array<int, body::kHumanoidBones> joint_of_bone{};
  joint_of_bone.fill(-1);
  // Parents first: walk the humanoid hierarchy from the Hips, depth first.
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    const auto i = static_cast<std::size_t>(b);
    if (state.has_bone.test(i)) {
      int parent = -1;
      for (int a = body::humanoid_bone_parent(b); a >= 0; a = body::humanoid_bone_parent(a)) {
        if (joint_of_bone[static_cast<std::size_t>(a)] >= 0) {
          parent = joint_of_bone[static_cast<std::size_t>(a)];
          break;
        }
      }
      const Vec3 offset = body::ours_from_unity(state.bone_positions[i]);
      if (b != 0 && offset.norm() > 10.0) {
        return failed_precondition("bone " + std::string(body::humanoid_bone_name(b)) +
                                   " lies farther than 10 m from its parent");
      }
      joint_of_bone[i] = static_cast<int>(names.size());
      names.emplace_back(body::humanoid_bone_name(b));
      parents.push_back(parent);
      offsets.push_back(offset);
      rig.bones.push_back(b);
    }
    for (int c = body::kHumanoidBones - 1; c > 0; --c) {
      if (body::humanoid_bone_parent(c) == b) stack.push_back(c);
    }
  }
  HOI_ASSIGN_OR_RETURN(rig.skeleton, body::Skeleton::create(names, parents, offsets));
  return rig;
}

void vmc_pose(const VmcRig& rig, const VmcState& state, body::Pose* pose) {
  // Root ∘ Hips: the Hips' pose is relative to the root's.
  const Eigen::Quaterniond root = body::ours_from_unity(state.root_rotation);
  const Vec3 root_at = body::ours_from_unity(state.root_position);
  for (std::size_t j = 0; j < rig.bones.size(); ++j) {
    const auto b = static_cast<std::size_t>(rig.bones[j]);
    const Eigen::Quaterniond local = body::ours_from_unity(state.bone_rotations[b]);
    pose->local_rotations[j] = j == 0 ? (root * local).normalized() : local;
  }
  pose->root_position = root_at + root * body::ours_from_unity(state.bone_positions[0]);
}

}  // namespace hoi::srv
