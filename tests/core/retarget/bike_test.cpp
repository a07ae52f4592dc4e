// Riding a bike onto another bike (the paper's second interaction), end to end on template
// bikes with known landmarks: the map from build-map (shared triangulation), the scripted ride,
// the retargeter with the bike preset. The criteria: hands on the grips within 1 cm,
// feet on the pedals within 1.5 cm through the whole crank cycle, the pelvis on the saddle within
// 2 cm, no joint deeper than 1 cm inside the bike, bone lengths kept.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/assets/bike_template.h"
#include "core/assets/ride_motion.h"
#include "core/geometry/winding_number.h"
#include "core/retarget/preset.h"
#include "tests/core/retarget/retarget_fixtures.h"

namespace hoi::retarget {
namespace {

using body::Smpl;

struct RideResult {
  double hands_m = 0;      // worst |wrist → grip| − the person's, over the clip
  double feet_m = 0;       // worst ball of the foot from its pedal (at the frame's crank angle)
  double hips_m = 0;       // worst |hips above the saddle − the person's|
  double inside_m = 0;     // deepest joint inside the target bike (winding number ≥ ½)
  double bones_m = 0;      // worst bone length change
  double copy_feet_m = 0;  // the same for the person's unchanged motion on the target bike
  double copy_hips_m = 0;
};

RideResult ride(const assets::BikeParams& source, const assets::BikeParams& target,
                bool penetration = true) {
  const assets::BikeTemplate tmpl{.resolution = 1};
  const assets::Bike a = assets::make_bike(source, tmpl).value();
  const assets::Bike b = assets::make_bike(target, tmpl).value();
  pre::BuildMapOptions bo;
  bo.space.floor_mode = true;
  bo.raw_source = &a.mesh;  // the bikes are their own raw objects
  bo.raw_target = &b.mesh;
  auto built = pre::build_map(a.mesh, b.mesh, bo);
  EXPECT_TRUE(built.ok()) << built.status().to_string();
  auto map = map::SpatialMap::create(std::move(built).value()).value();
  RetargetOptions opt;
  EXPECT_TRUE(apply_preset("bike", &opt).ok());
  if (!penetration) opt.penetration_weight = 0.0;
  auto rt = test::smpl_retargeter(map, opt);
  const assets::RideMotion person = assets::make_ride_motion(a.landmarks);
  // Where the target's pedals are at each frame's crank angle: the target crank turned as the
  // source's (same phase), with the target's crank length.
  const assets::RideMotion on_target = assets::make_ride_motion(b.landmarks);
  const geo::TriangleTree target_tree(b.mesh);
  const body::Skeleton& s = rt->skeleton();
  body::FkState fa, fp;
  fa.resize(s.num_joints());
  fp.resize(s.num_joints());
  RideResult r;
  body::Pose out;
  const assets::RideParams rp;
  for (std::size_t f = 0; f < person.motion.frames.size(); ++f) {
    EXPECT_TRUE(rt->step(person.motion.frames[f], &out).ok());
    body::forward_kinematics(s, out, &fa);
    body::forward_kinematics(s, person.motion.frames[f], &fp);
    auto pa = [&](Smpl j) { return fa.positions[static_cast<std::size_t>(j)]; };
    auto pp = [&](Smpl j) { return fp.positions[static_cast<std::size_t>(j)]; };
    for (int side = 0; side < 2; ++side) {
      const Smpl wrist = side == 0 ? Smpl::kLeftWrist : Smpl::kRightWrist;
      const Smpl foot = side == 0 ? Smpl::kLeftFoot : Smpl::kRightFoot;
      const Vec3& grip_a = side == 0 ? a.landmarks.left_grip : a.landmarks.right_grip;
      const Vec3& grip_b = side == 0 ? b.landmarks.left_grip : b.landmarks.right_grip;
      r.hands_m =
          std::max(r.hands_m, std::abs((pa(wrist) - grip_b).norm() - (pp(wrist) - grip_a).norm()));
      const Vec3 pedal =
          (side == 0 ? on_target.left_pedal : on_target.right_pedal)[f] + Vec3(0, rp.sole_m, 0);
      r.feet_m = std::max(r.feet_m, (pa(foot) - pedal).norm());
      r.copy_feet_m = std::max(r.copy_feet_m, (pp(foot) - pedal).norm());
    }
    const double hips_a =
        0.5 * (pa(Smpl::kLeftHip) + pa(Smpl::kRightHip)).y() - b.landmarks.saddle_top.y();
    const double hips_p =
        0.5 * (pp(Smpl::kLeftHip) + pp(Smpl::kRightHip)).y() - a.landmarks.saddle_top.y();
    r.hips_m = std::max(r.hips_m, std::abs(hips_a - hips_p));
    r.copy_hips_m =
        std::max(r.copy_hips_m, std::abs(0.5 * (pp(Smpl::kLeftHip) + pp(Smpl::kRightHip)).y() -
                                         b.landmarks.saddle_top.y() - hips_p));
    for (int j = 0; j < s.num_joints(); ++j) {
      const Vec3& x = fa.positions[static_cast<std::size_t>(j)];
      if (geo::winding_number(b.mesh, x) > 0.5)
        r.inside_m = std::max(r.inside_m, target_tree.closest(x).distance);
      if (s.parent(j) >= 0) {
        const double len = (x - fa.positions[static_cast<std::size_t>(s.parent(j))]).norm();
        r.bones_m = std::max(r.bones_m, std::abs(len - s.offset(j).norm()));
      }
    }
  }
  std::printf(
      "hands %.2f cm, feet %.2f cm (copy %.2f), hips %.2f cm (copy %.2f), deepest joint %.2f cm, "
      "bones %.1e m\n",
      100 * r.hands_m, 100 * r.feet_m, 100 * r.copy_feet_m, 100 * r.hips_m, 100 * r.copy_hips_m,
      100 * r.inside_m, r.bones_m);
  return r;
}

void expect_criteria(const RideResult& r) {
  EXPECT_LT(r.hands_m, 0.01);
  EXPECT_LT(r.feet_m, 0.015);
  EXPECT_LT(r.hips_m, 0.02);
  EXPECT_LT(r.inside_m, 0.01);
  EXPECT_LT(r.bones_m, 1e-9);
}

TEST(Bike, ARiderKeepsSaddleGripsAndPedalsOnAHigherSaddleAndALongerReach) {
  assets::BikeParams target;
  target.saddle_height_m += 0.03;
  target.reach_m += 0.04;
  const RideResult r = ride({}, target);
  expect_criteria(r);
  EXPECT_GT(r.copy_hips_m, 0.025);  // unretargeted, the person would sit 3 cm into the saddle
}

TEST(Bike, ARiderKeepsSaddleGripsAndPedalsOnLowerWiderHandlebars) {
  assets::BikeParams target;
  target.handlebar_height_m -= 0.05;
  target.handlebar_width_m += 0.12;
  expect_criteria(ride({}, target));
}

TEST(Bike, TheSameBikeGivesTheSameRideWithoutThePenetrationPenalty) {
  // Map, contacts, posture and solver: identity in, identity out.
  const RideResult r = ride({}, {}, false);
  EXPECT_LT(r.hands_m, 1e-4);
  EXPECT_LT(r.feet_m, 1e-4);
  EXPECT_LT(r.hips_m, 1e-4);
}

TEST(Bike, TheSameBikeGivesTheSameRide) {
  // With the penetration penalty too: the rider's shin grazes the built left crank by up to
  // 5.6 mm while the foot is on its pedal (the bike is static, its cranks are not); a joint in
  // contact may stay as far inside as the person was, up to penetration_radius_m (5 mm).
  const RideResult r = ride({}, {});
  EXPECT_LT(r.hands_m, 1e-3);
  EXPECT_LT(r.feet_m, 1e-3);
  EXPECT_LT(r.hips_m, 1e-3);
}

}  // namespace
}  // namespace hoi::retarget
