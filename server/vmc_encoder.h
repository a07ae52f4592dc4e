#pragma once
/// \file
/// One performer's avatar as a VMC bundle (the VMC protocol's "performer" messages, OSC 1.0):
///   /VMC/Ext/Root/Pos  "root", position xyz, quaternion xyzw   (the room's origin, identity)
///   /VMC/Ext/Bone/Pos  bone name, local position xyz, local quaternion xyzw   (every bone the
///                      skeleton has, body::make_humanoid_map; the Hips carry the room pose)
///   /VMC/Ext/OK        1
///   /VMC/Ext/T         seconds since the encoder was made
/// in Unity's frame (body::unity_from_ours, where the choice of mirror is derived), float32 as
/// VMC sends them, in one bundle with the "immediately" time tag.
///
/// The bundle is built once with liblo when the performer starts; each pose overwrites the
/// messages' argument values in place and liblo serialises the bundle into a buffer sized at
/// creation, so encode() allocates nothing (tests/server/vmc_test.cpp counts).
///
/// Thread safety: one thread at a time (the performer's worker).

#include <memory>
#include <string_view>

#include "core/body/humanoid.h"
#include "core/body/skeleton.h"
#include "core/common/status.h"

namespace hoi::srv {

class VmcEncoder {
 public:
  /// Fails when the skeleton has no humanoid Hips (make_humanoid_map).
  static Result<std::unique_ptr<VmcEncoder>> create(const body::Skeleton& skeleton,
                                                    const body::JointMap& roles);
  ~VmcEncoder();
  VmcEncoder(const VmcEncoder&) = delete;
  VmcEncoder& operator=(const VmcEncoder&) = delete;

  /// The bundle for a pose: `fk` is the skeleton's forward kinematics in the room frame, `time_s`
  /// goes to /VMC/Ext/T. The bytes stay valid until the next call.
  std::string_view encode(const body::FkState& fk, double time_s);

  /// The bones sent, in order (HumanBodyBones indices).
  const std::vector<int>& bones() const;

 private:
  struct Impl;
  explicit VmcEncoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hoi::srv
