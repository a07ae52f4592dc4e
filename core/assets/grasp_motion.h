#pragma once
/// \file
/// A scripted grasp on the MANO-16 hand (body::mano_skeleton): the palm faces a glass from
/// the side, each finger curls until its tip touches the glass (bisection on a uniform curl
/// of the finger's three joints), and the hand slides slowly up and down the glass while
/// holding it. The test motion for hand-on-glass retargeting.

#include "core/assets/glass_template.h"
#include "core/body/bvh.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::assets {

struct GraspParams {
  double grasp_height_m = 0.07;  ///< centre of the slide along the glass
  double slide_m = 0.02;         ///< amplitude of the slide
  int frames = 90;
  double fps = 30.0;
  double palm_gap_m = 0.012;  ///< palm to glass surface
};

/// The motion in the glass's frame, and per frame which fingertips touch (bit f for finger f,
/// thumb = 0 ... pinky = 4). `glass` is the mesh the fingers close on.
struct GraspMotion {
  body::Motion motion;
  std::vector<std::uint8_t> touching;
};
GraspMotion make_grasp_motion(const geo::TriMesh& glass, const GraspParams& params = {});

}  // namespace hoi::assets
