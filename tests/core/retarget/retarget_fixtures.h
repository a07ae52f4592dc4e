#pragma once
// Shared fixtures: template chair maps and the SMPL sit-down motion.

#include "core/assets/chair_template.h"
#include "core/assets/sit_motion.h"
#include "core/map/spatial_map.h"
#include "core/retarget/retargeter.h"
#include "preprocess/build_map.h"

namespace hoi::test {

inline std::shared_ptr<const map::SpatialMap> chair_map(double source_seat, double target_seat,
                                                        double target_back_angle = 0.12) {
  const assets::ChairTemplate tmpl{.armrests = false, .resolution = 1};
  const auto a = assets::make_chair({.seat_height_m = source_seat}, tmpl).value();
  const auto b =
      assets::make_chair({.seat_height_m = target_seat, .back_angle_rad = target_back_angle}, tmpl)
          .value();
  pre::BuildMapOptions opt;
  opt.space.floor_mode = true;
  return map::SpatialMap::create(pre::build_map(a, b, opt).value()).value();
}

inline std::unique_ptr<retarget::Retargeter> smpl_retargeter(
    std::shared_ptr<const map::SpatialMap> map, retarget::RetargetOptions opt = {}) {
  const body::Skeleton s = body::smpl_skeleton();
  auto roles = body::make_smpl_joint_map(s, "smpl").value();
  return retarget::Retargeter::create(s, retarget::smpl_roles(roles), std::move(map), opt).value();
}

}  // namespace hoi::test
