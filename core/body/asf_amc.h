#pragma once
/// \file
/// Acclaim ASF skeletons and AMC motions (the CMU database's own format; the HDM05 clips).
/// Each bone becomes a joint at the bone's start, with rest frames aligned to the world, so a
/// bone's local rotation is L = C · M · C⁻¹ (C: the bone's "axis" frame, M: the AMC rotation
/// from its dofs), and its children sit at the end of its direction × length. Leaf bones end
/// in an end site. Rotations compose in the order listed: "axis ... XYZ" and "dof rx ry rz"
/// mean x is applied first (R = Rz · Ry · Rx).

#include <string>
#include <string_view>
#include <vector>

#include "core/body/bvh.h"

namespace hoi::body {

struct AsfSkeleton {
  Skeleton skeleton;  ///< metres; joint 0 is "root"
  /// Per joint: the AMC dofs in file order (rx, ry, rz, tx, ty, tz as Channel values).
  std::vector<std::vector<Channel>> dofs;
  std::vector<Eigen::Quaterniond> axis;  ///< C per joint
  double metres_per_unit = 1.0;
};

/// Parses an ASF file; `metres_per_unit` scales lengths (0.056444 for CMU / HDM05 files with
/// ":units length 0.45"). Angles may be in degrees (default) or radians (":units angle rad").
Result<AsfSkeleton> parse_asf(std::string_view text, double metres_per_unit);

/// Parses an AMC file against its skeleton. The result has BVH-style channels (root: XYZ
/// position and ZXY rotation, others ZXY) so it can be written as BVH.
Result<Motion> parse_amc(std::string_view text, const AsfSkeleton& asf,
                         double frame_time_s = 1.0 / 120.0);

Result<Motion> read_asf_amc(const std::string& asf_path, const std::string& amc_path,
                            double metres_per_unit, double frame_time_s = 1.0 / 120.0);

}  // namespace hoi::body
