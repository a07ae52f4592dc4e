#pragma once
/// \file
/// BVH motion files: any hierarchy, any channel order per joint, End Sites, unit scaling.
/// Rotation channels compose in the order listed: "Zrotation Xrotation Yrotation" means
/// r = Rz · Rx · Ry (angles in degrees on disk). Position channels replace the joint's offset
/// (the usual reading for a root whose OFFSET is its rest position).

#include <string>
#include <string_view>
#include <vector>

#include "core/body/skeleton.h"

namespace hoi::body {

enum class Channel : std::uint8_t { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

struct Motion {
  Skeleton skeleton;  ///< offsets in metres (file units × scale)
  /// Channels of each joint in file order (empty for end sites).
  std::vector<std::vector<Channel>> channels;
  std::vector<Pose> frames;  ///< metres
  double frame_time_s = 1.0 / 30.0;
};

/// Channels for writing a motion that has none (one from the network): the root gets
/// X/Y/Z position and Z/X/Y rotation, every other joint Z/X/Y rotation (CMU's order).
std::vector<std::vector<Channel>> zxy_channels(const Skeleton& skeleton);

/// Parses BVH text. `metres_per_unit` scales offsets and positions (0.056444 for CMU BVH,
/// 0.01 for centimetres). Errors name the line.
Result<Motion> parse_bvh(std::string_view text, double metres_per_unit);
Result<Motion> read_bvh(const std::string& path, double metres_per_unit);

/// Writes BVH text in file units (divides by `metres_per_unit`), with the motion's own
/// channel layout; Euler angles are chosen continuous from frame to frame.
std::string format_bvh(const Motion& motion, double metres_per_unit);
Status write_bvh(const std::string& path, const Motion& motion, double metres_per_unit);

/// Rotation of one joint from its rotation channel values (degrees, in channel order).
Eigen::Quaterniond rotation_from_channels(const std::vector<Channel>& channels,
                                          const double* values);

/// A size-based guess of the file's unit (metres per unit), from the rest skeleton's height
/// in file units: values near a person's height in m, cm, inches or CMU units.
double guess_metres_per_unit(const Skeleton& skeleton_in_file_units);

}  // namespace hoi::body
