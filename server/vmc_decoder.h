#pragma once
/// \file
/// VMC input, the part without sockets: a VMC sender's datagrams (OSC 1.0 messages and bundles,
/// decoded by liblo) folded into what it has said so far (VmcState), and that state as a rig
/// of ours (a skeleton of the humanoid bones it sends, and poses of it).
///
/// Messages read: /VMC/Ext/Root/Pos (name, position, quaternion; the extra scale and offset
/// floats of VMC 2.1 are allowed and ignored), /VMC/Ext/Bone/Pos (HumanBodyBones name, local
/// position, local quaternion), /VMC/Ext/OK (loaded, then VMC 2.5's optional ints) and
/// /VMC/Ext/T (time). Everything else (blend shapes, cameras, trackers, unknown bone names) is
/// skipped and counted as ignored.
///
/// A frame is complete at the end of a datagram that carried /VMC/Ext/OK with loaded != 0
/// (VmcDatagramSummary::frame_end). Senders that put a whole frame in one bundle are complete
/// at its end, wherever OK sits in it; senders that spread a frame over several datagrams
/// complete it at the one with OK (if OK comes first, a frame carries the bones of the
/// datagrams before it: one datagram late, never torn). Bones keep their last value between
/// frames.
///
/// Thread safety: free functions; a VmcState belongs to one caller.

#include <Eigen/Geometry>
#include <array>
#include <bitset>
#include <cstddef>
#include <vector>

#include "core/body/humanoid.h"
#include "core/body/skeleton.h"
#include "core/common/status.h"

namespace hoi::srv {

/// The latest value of everything a sender has sent, in Unity's frame as sent (metres,
/// quaternions normalized).
struct VmcState {
  VmcState() {  // Eigen's types do not initialize themselves
    bone_positions.fill(Vec3::Zero());
    bone_rotations.fill(Eigen::Quaterniond::Identity());
  }
  std::array<Vec3, body::kHumanoidBones> bone_positions;
  std::array<Eigen::Quaterniond, body::kHumanoidBones> bone_rotations;
  std::bitset<body::kHumanoidBones> has_bone;  ///< bones sent at least once
  Vec3 root_position = Vec3::Zero();
  Eigen::Quaterniond root_rotation = Eigen::Quaterniond::Identity();
  int loaded = 0;     ///< the last /VMC/Ext/OK's value
  double time_s = 0;  ///< the last /VMC/Ext/T's value
};

struct VmcDatagramSummary {
  int messages = 0;        ///< OSC messages in the datagram
  int bones = 0;           ///< /VMC/Ext/Bone/Pos messages applied
  int ignored = 0;         ///< messages of other addresses, and bones of unknown names
  bool frame_end = false;  ///< it carried /VMC/Ext/OK with loaded != 0
};

/// Folds one datagram (`n` bytes at `data`: an OSC message or bundle, bundles nested at most 8
/// deep) into `state`. invalid_argument, naming the problem, when it is no valid OSC, a VMC
/// message has the wrong argument types, or a value is non-finite, a position lies farther
/// than 1 km or a quaternion's norm is outside [0.5, 2]; `state` is then unchanged (a datagram
/// applies whole or not at all). Allocates inside liblo (a few blocks per message).
Result<VmcDatagramSummary> decode_vmc_datagram(const char* data, std::size_t n, VmcState* state);

/// A sender's humanoid as our skeleton: one joint per bone it has sent, named by its
/// HumanBodyBones name (so make_smpl_joint_map's "unity" table finds the roles), parented to
/// the nearest sent ancestor in Unity's hierarchy, offsets = the bones' local positions (our
/// frame; the Hips' offset is its position). Rotations relative to this rest are the sender's
/// local rotations (VRM's normalized T-pose has identity rotations).
struct VmcRig {
  body::Skeleton skeleton;
  std::vector<int> bones;  ///< per joint: its HumanBodyBones index
};
/// failed_precondition when the state has no Hips yet, or a bone's offset exceeds 10 m.
Result<VmcRig> make_vmc_rig(const VmcState& state);

/// `state` as a pose of `rig`, in our frame: the root is the Hips placed by /VMC/Ext/Root/Pos,
/// the rest of the rotations are local. `pose` must be sized for the rig (no allocation).
void vmc_pose(const VmcRig& rig, const VmcState& state, body::Pose* pose);

}  // namespace hoi::srv
