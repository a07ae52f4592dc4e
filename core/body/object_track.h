#pragma once
/// \file
/// A held object's pose per motion frame (a glass lifted and tilted while the hand holds it),
/// read from CSV: hoi-retarget --source-poses and hoi-rig --object-poses.
///
/// The file: a header line, then one row per motion frame in order,
/// `FRAME,X,Y,Z,QX,QY,QZ,QW` — the frame index (0, 1, ...), the object's position in metres
/// and its rotation as a unit quaternion, in the motion's frame (p_motion = R · p_object + t).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"

namespace hoi::body {

struct RigidPose {
  Vec3 position = Vec3::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// Reads an object track of exactly `frames` rows. Errors (invalid_argument, naming the file
/// and line): a malformed row, a frame out of order or missing, a non-finite position or one
/// over 1 km away, a quaternion whose norm lies outside [0.5, 2] (others are normalized), a
/// row count other than `frames`; not_found when the file cannot be read.
Result<std::vector<RigidPose>> read_object_track(const std::string& path, std::size_t frames);

/// The CSV text of a track, in the same format (header included).
std::string object_track_csv(const std::vector<RigidPose>& track);

}  // namespace hoi::body
