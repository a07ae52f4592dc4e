#pragma once
/// \file
/// Conversions between the wire messages of proto/hoi/v1/stream.proto and the core types,
/// with the validation the daemon applies to everything a client sends. Decoding into a
/// preallocated Pose allocates nothing, so the per-frame path stays allocation-free.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/body/skeleton.h"
#include "core/common/status.h"
#include "hoi/v1/stream.pb.h"

namespace hoi::wire {

inline constexpr std::uint32_t kProtocolMajor = 1;
inline constexpr std::uint32_t kProtocolMinor = 0;
/// Largest skeleton a client may announce (Mixamo rigs with fingers have ~65 joints).
inline constexpr int kMaxJoints = 256;
/// Largest UDP datagram the protocol allows.
inline constexpr std::size_t kMaxDatagramBytes = 1200;

/// `skeleton` (metres) → wire definition; `joint_map` names the role table.
void encode_skeleton(const body::Skeleton& skeleton, std::string_view joint_map,
                     hoi::v1::SkeletonDefinition* out);

/// Wire definition → Skeleton. Refuses (invalid_argument, naming the problem) empty or
/// oversized skeletons, mismatched array lengths, bad parents, empty or duplicate names,
/// non-finite or absurd offsets (|offset| > 10 m).
Result<body::Skeleton> decode_skeleton(const hoi::v1::SkeletonDefinition& def);

/// True if `a` and `b` have the same names, parents and offsets (within 1e-6 m).
bool same_skeleton(const body::Skeleton& a, const body::Skeleton& b);

/// Checks a frame against a skeleton of `num_joints` joints and writes it into `pose`, which
/// must already be sized for it (local_rotations.size() == num_joints). The rotations come from
/// local_rotations or packed_rotations (both set refuses the frame). Quaternions are
/// normalized; one whose norm lies outside [0.5, 2], non-finite values, a root farther than
/// 1 km, or wrong array lengths refuse the frame (invalid_argument) and leave `pose` as it
/// was. Allocates nothing.
Status decode_frame(const hoi::v1::SkeletonFrame& frame, int num_joints, body::Pose* pose);

/// An ObjectPose (SkeletonFrame.source_object_pose) → position and unit rotation. Refused
/// (invalid_argument, outputs untouched): not 3 and 4 values, non-finite values, a position
/// over 1 km away, a quaternion whose norm lies outside [0.5, 2]. Allocates nothing but the
/// error message.
Status decode_object_pose(const hoi::v1::ObjectPose& pose, Vec3* position,
                          Eigen::Quaterniond* rotation);
/// Position and rotation → ObjectPose; its repeated fields reuse their capacity.
void encode_object_pose(const Vec3& position, const Eigen::Quaterniond& rotation,
                        hoi::v1::ObjectPose* pose);

/// Pose → frame fields (root, rotations); `frame`'s repeated fields reuse their capacity.
void encode_frame(const body::Pose& pose, hoi::v1::SkeletonFrame* frame);

/// Bytes a joint takes in SkeletonFrame.packed_rotations.
inline constexpr std::size_t kPackedRotationBytes = 6;
/// A unit quaternion (x, y, z, w; normalized here) packed into 6 bytes at `out` (the layout
/// of SkeletonFrame.packed_rotations), and back. unpack_rotation returns false for a word
/// that is no unit quaternion (its three components' squares sum over 1 + 1e-3, or bit 47 set).
void pack_rotation(double x, double y, double z, double w, unsigned char* out);
bool unpack_rotation(const unsigned char* in, Eigen::Quaterniond* q);
/// Moves a frame's local_rotations into packed_rotations (the rest of the frame unchanged);
/// a frame whose local_rotations are not 4 per joint is left as it is and false returned.
bool pack_frame_rotations(hoi::v1::SkeletonFrame* frame);

/// Writes the root position (3 floats) and the local rotations (x, y, z, w per joint) into
/// cleared repeated fields, reusing their capacity (SkeletonFrame and AvatarPose share this
/// layout).
void encode_pose_arrays(const body::Pose& pose,
                        google::protobuf::RepeatedField<float>* root_position_m,
                        google::protobuf::RepeatedField<float>* local_rotations);

/// Validates a Hello's version: unsupported_version is returned as failed_precondition with
/// a message naming both versions.
Status check_version(const hoi::v1::Hello& hello);

/// A performer or pair name: 1-64 of [A-Za-z0-9_.-].
bool valid_name(std::string_view name);

}  // namespace hoi::wire
