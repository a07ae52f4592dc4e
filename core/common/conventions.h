#pragma once
/// \file
/// The conventions every hoi component shares (DESIGN.md "Conventions"). They are stated once
/// here so code can refer to them by name instead of repeating magic numbers.
///
/// - Units: metres, seconds; times on the wire are int64 microseconds.
/// - Axes: right-handed, +Y up, the floor is the plane y = 0 (as glTF, BVH, SMPL, three.js).
/// - An object's frame: origin on the floor below the object's reference point, +Z its front.
/// - Transforms are named target_from_source (room_from_object); points p_in_frame.
/// - Quaternions: Hamilton, unit; on the wire (x, y, z, w), which is Eigen's storage order.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace hoi {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// The up axis (+Y) and the index of the vertical coordinate.
inline constexpr int kUpAxis = 1;
inline const Vec3 kUp = Vec3::UnitY();

/// Height of the floor plane in every object and room frame.
inline constexpr double kFloorHeightM = 0.0;

/// Microseconds per second, for converting int64 wire times.
inline constexpr std::int64_t kMicrosPerSecond = 1'000'000;

}  // namespace hoi
