#pragma once
/// \file
/// A scripted riding motion on the SMPL-22 body (body::smpl_skeleton) for a bike made by
/// make_bike: the hip joints over the saddle, the hands at the grips, the feet on the pedals
/// through the crank circle at a given cadence, the trunk leaning forward as far as the arms
/// need to reach the bar, and a little sway. Arms and legs are exact two-bone IK (elbows out,
/// knees forward), the feet keep a small ankling pitch. The test motion for bike retargeting,
/// like the sit-down motion for chairs.

#include <vector>

#include "core/assets/bike_template.h"
#include "core/body/bvh.h"

namespace hoi::assets {

struct RideParams {
  double cadence_rpm = 70.0;
  double seconds = 3.0;
  double fps = 30.0;
  double body_height_m = 1.75;
  /// Height of the hip joints above the saddle top (sit bones and soft tissue), metres.
  double hip_above_saddle_m = 0.09;
  /// Hip joints in front of the saddle's centre, metres.
  double hip_ahead_of_saddle_m = 0.02;
  /// Lateral sway of the pelvis (amplitude, metres; once per crank turn).
  double sway_m = 0.01;
  /// Sole thickness: the foot joint (ball of the foot) this far above the pedal's top.
  double sole_m = 0.02;
};

struct RideMotion {
  body::Motion motion;
  /// Per frame, where each pedal's top centre is (the bike's crank turned to that frame).
  std::vector<Vec3> left_pedal, right_pedal;
  /// Per frame, how far each foot joint ended from its pedal target (0 unless a pedal is out
  /// of the leg's reach, when the leg is straightened towards it), metres.
  std::vector<double> foot_error_m;
  /// How far the wrists are from the grip centres (the same every frame), metres.
  double wrist_to_grip_m = 0.0;
};

/// The motion; channels as the sit-down motion's (it can be written as BVH). The crank starts
/// as the bike is built (BikeLandmarks::right_crank_angle_rad) and turns forwards.
RideMotion make_ride_motion(const BikeLandmarks& bike, const RideParams& params = {});

}  // namespace hoi::assets
