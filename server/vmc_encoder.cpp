#include "server/vmc_encoder.h"

#include <lo/lo.h>

#include <cstring>
#include <string>
#include <vector>

namespace hoi::srv {

struct VmcEncoder::Impl {
  body::HumanoidMap map;
  lo_bundle bundle = nullptr;
  // Argument arrays of the bundle's messages (liblo's own storage, host byte order until
  // serialised): writing a value here changes what the next lo_bundle_serialise writes.
  std::vector<lo_arg**> bone_args;
  lo_arg** time_args = nullptr;
  // Stored here to prevent allocations in every frame: the serialised bundle and the bones'
  // local poses.
  std::vector<char> buffer;
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Vec3> positions;
  std::size_t size = 0;

  ~Impl() {
    if (bundle != nullptr) lo_bundle_free_recursive(bundle);
  }
};

namespace {

// A message of a name and seven floats (position xyz, quaternion xyzw), all zero but w.
lo_message pose_message(const char* name) {
  lo_message m = lo_message_new();
  lo_message_add_string(m, name);
  for (int k = 0; k < 6; ++k) lo_message_add_float(m, 0.0f);
  lo_message_add_float(m, 1.0f);
  return m;
}

// The argument pointers are 4-byte aligned while lo_arg (a union with 8-byte members) asks for
// 8: writing a member through them would be a misaligned access, so the bytes are copied.
void set_float(lo_arg* a, double v) {
  const auto f = static_cast<float>(v);
  std::memcpy(a, &f, sizeof f);
}

void write_pose(lo_arg** args, const Vec3& p, const Eigen::Quaterniond& q) {
  set_float(args[1], p.x());
  set_float(args[2], p.y());
  set_float(args[3], p.z());
  set_float(args[4], q.x());
  set_float(args[5], q.y());
  set_float(args[6], q.z());
  set_float(args[7], q.w());
}

}  // namespace

VmcEncoder::VmcEncoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VmcEncoder::~VmcEncoder() = default;

Result<std::unique_ptr<VmcEncoder>> VmcEncoder::create(const body::Skeleton& skeleton,
                                                       const body::JointMap& roles) {
  HOI_ASSIGN_OR_RETURN(body::HumanoidMap map, body::make_humanoid_map(skeleton, roles));
  auto impl = std::make_unique<Impl>();
  impl->map = std::move(map);
  impl->bundle = lo_bundle_new(LO_TT_IMMEDIATE);
  if (impl->bundle == nullptr) return internal_error("liblo: cannot make a bundle");
  lo_message root = pose_message("root");
  lo_bundle_add_message(impl->bundle, "/VMC/Ext/Root/Pos", root);
  std::vector<lo_message> bones;
  for (const int b : impl->map.bones) {
    const std::string name(body::humanoid_bone_name(b));
    bones.push_back(pose_message(name.c_str()));
    lo_bundle_add_message(impl->bundle, "/VMC/Ext/Bone/Pos", bones.back());
  }
  lo_message ok = lo_message_new();
  lo_message_add_int32(ok, 1);
  lo_bundle_add_message(impl->bundle, "/VMC/Ext/OK", ok);
  lo_message t = lo_message_new();
  lo_message_add_float(t, 0.0f);
  lo_bundle_add_message(impl->bundle, "/VMC/Ext/T", t);
  // Every argument is added: the argument arrays stay where they are from now on.
  for (lo_message m : bones) impl->bone_args.push_back(lo_message_get_argv(m));
  impl->time_args = lo_message_get_argv(t);
  impl->buffer.resize(lo_bundle_length(impl->bundle));
  const std::size_t n = impl->map.joints.size();
  impl->rotations.resize(n);
  impl->positions.resize(n);
  return std::unique_ptr<VmcEncoder>(new VmcEncoder(std::move(impl)));
}

const std::vector<int>& VmcEncoder::bones() const { return impl_->map.bones; }

std::string_view VmcEncoder::encode(const body::FkState& fk, double time_s) {
  Impl& m = *impl_;
  body::humanoid_local_poses(m.map, fk, &m.rotations, &m.positions);
  for (std::size_t i = 0; i < m.bone_args.size(); ++i) {
    write_pose(m.bone_args[i], body::unity_from_ours(m.positions[i]),
               body::unity_from_ours(m.rotations[i]));
  }
  set_float(m.time_args[0], time_s);
  std::size_t size = 0;
  // The buffer holds lo_bundle_length() bytes; the bundle's length never changes (fixed
  // names, fixed argument types).
  if (lo_bundle_serialise(m.bundle, m.buffer.data(), &size) == nullptr || size > m.buffer.size()) {
    return {};
  }
  return {m.buffer.data(), size};
}

}  // namespace hoi::srv
