#pragma once
/// \file
/// A scripted sit-down motion on the SMPL-22 body (body::smpl_skeleton): the person stands in
/// front of a chair facing its front (+Z), lowers onto the seat with the feet planted (exact
/// planar two-bone IK per leg, feet kept flat), leans forward while descending, sits upright,
/// and stays seated. The test motion for chair retargeting.

#include "core/body/bvh.h"

namespace hoi::assets {

struct SitDownParams {
  double seat_height_m = 0.45;  ///< top of the seat
  double seat_z_m = -0.02;      ///< where the hip joints come to rest along z
  double feet_z_m = 0.36;       ///< ankles, planted
  double body_height_m = 1.75;
  double fps = 30.0;
  int stand_frames = 20;
  int descend_frames = 60;
  int seated_frames = 70;
  /// Height of the hip joints above the seat when seated (soft tissue and bone), metres.
  double hip_above_seat_m = 0.09;
};

/// An empty SMPL-22 motion (body::smpl_skeleton of `body_height_m`) at `fps`, with the BVH
/// channels of the scripted motions: "Xposition Yposition Zposition Zrotation Xrotation
/// Yrotation" for the root, "Zrotation Xrotation Yrotation" elsewhere.
body::Motion empty_smpl_motion(double body_height_m, double fps);

/// The motion; channels are "Xposition Yposition Zposition Zrotation Xrotation Yrotation" for
/// the root and "Zrotation Xrotation Yrotation" elsewhere, so it can be written as BVH.
/// Frame index f is seated when f >= stand_frames + descend_frames.
body::Motion make_sit_down_motion(const SitDownParams& params = {});

}  // namespace hoi::assets
