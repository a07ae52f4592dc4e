#include "core/assets/ride_motion.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "core/body/joint_map.h"
#include "core/geometry/closest_point.h"
#include "core/geometry/winding_number.h"

namespace hoi::assets {
namespace {

using body::Smpl;

struct Joints {
  std::vector<std::vector<Vec3>> at;  // per frame, per joint
};

Joints positions(const body::Motion& m) {
  Joints j;
  body::FkState fk;
  fk.resize(m.skeleton.num_joints());
  for (const body::Pose& p : m.frames) {
    body::forward_kinematics(m.skeleton, p, &fk);
    j.at.push_back(fk.positions);
  }
  return j;
}

Vec3 at(const Joints& j, std::size_t f, Smpl k) { return j.at[f][static_cast<std::size_t>(k)]; }

void expect_rides(const BikeParams& bp, const RideParams& rp, const std::string& what) {
  SCOPED_TRACE(what);
  auto bike = make_bike(bp, {.resolution = 0});
  ASSERT_TRUE(bike.ok()) << bike.status().to_string();
  const BikeLandmarks& l = bike->landmarks;
  const RideMotion ride = make_ride_motion(l, rp);
  const std::size_t n = ride.motion.frames.size();
  ASSERT_EQ(n, static_cast<std::size_t>(std::lround(rp.seconds * rp.fps)));
  ASSERT_EQ(ride.left_pedal.size(), n);
  const Joints j = positions(ride.motion);
  // The rider touches the bike and enters it only where a foot going round the crank circle
  // grazes a pedal built in one place (the bike is static; its cranks are not): at most 2 mm.
  const geo::TriangleTree tree(bike->mesh);
  double deepest = 0.0;
  for (std::size_t f = 0; f < n; ++f) {
    for (std::size_t k = 0; k < j.at[f].size(); ++k) {
      if (geo::winding_number(bike->mesh, j.at[f][k]) > 0.5)
        deepest = std::max(deepest, tree.closest(j.at[f][k]).distance);
    }
  }
  std::printf("deepest joint inside the bike: %.2f mm\n", 1000 * deepest);
  EXPECT_LT(deepest, 0.002);
  double turned = 0.0;
  for (std::size_t f = 0; f < n; ++f) {
    // The feet are on the pedals (the ball of the foot a sole above the pedal's top) ...
    EXPECT_LT(ride.foot_error_m[f], 1e-9) << "frame " << f;
    EXPECT_NEAR((at(j, f, Smpl::kLeftFoot) - ride.left_pedal[f]).y(), rp.sole_m, 1e-9);
    EXPECT_LT((at(j, f, Smpl::kRightFoot) - ride.right_pedal[f] - Vec3(0, rp.sole_m, 0)).norm(),
              1e-9);
    // ... and the pedals on the crank circle, half a turn apart.
    for (const Vec3& q : {ride.left_pedal[f], ride.right_pedal[f]}) {
      const Vec3 r = q - l.crank_centre - Vec3(0, l.pedal_top_m, 0);
      EXPECT_NEAR(std::hypot(r.y(), r.z()), l.crank_length_m, 1e-12);
      EXPECT_NEAR(std::abs(r.x()), l.pedal_x_m, 1e-12);
    }
    EXPECT_NEAR((ride.left_pedal[f] - l.crank_centre).z(),
                -(ride.right_pedal[f] - l.crank_centre).z(), 1e-12);
    // The wrists at their place on the grips, the hips over the saddle.
    EXPECT_NEAR((at(j, f, Smpl::kLeftWrist) - l.left_grip).norm(), ride.wrist_to_grip_m, 1e-9);
    EXPECT_NEAR((at(j, f, Smpl::kRightWrist) - l.right_grip).norm(), ride.wrist_to_grip_m, 1e-9);
    const Vec3 hips = 0.5 * (at(j, f, Smpl::kLeftHip) + at(j, f, Smpl::kRightHip));
    EXPECT_NEAR(hips.y() - l.saddle_top.y(), rp.hip_above_saddle_m, 0.005);
    EXPECT_NEAR(hips.z() - l.saddle_top.z(), rp.hip_ahead_of_saddle_m, 0.005);
    // Knees bend forward of the hip-ankle line; the trunk leans forward, the head above it.
    const Vec3 knee = at(j, f, Smpl::kLeftKnee);
    const Vec3 hip = at(j, f, Smpl::kLeftHip);
    const Vec3 ankle = at(j, f, Smpl::kLeftAnkle);
    EXPECT_GT(knee.z(),
              hip.z() + (ankle.z() - hip.z()) * (hip.y() - knee.y()) / (hip.y() - ankle.y()));
    EXPECT_GT(at(j, f, Smpl::kNeck).z(), at(j, f, Smpl::kPelvis).z() + 0.05);
    EXPECT_GT(at(j, f, Smpl::kHead).y(), at(j, f, Smpl::kNeck).y());
    if (f > 0) {
      auto angle = [&](const Vec3& q) {
        const Vec3 r = q - l.crank_centre - Vec3(0, l.pedal_top_m, 0);
        return std::atan2(r.y(), r.z());
      };
      turned += std::remainder(angle(ride.right_pedal[f]) - angle(ride.right_pedal[f - 1]),
                               2 * std::numbers::pi);
    }
  }
  // Forwards at the cadence: the pedal's angle from +Z falls.
  EXPECT_NEAR(-turned / (2 * std::numbers::pi), rp.cadence_rpm / 60.0 * (n - 1) / rp.fps, 1e-6);
}

TEST(RideMotion, FeetOnThePedalsHandsOnTheGripsOnTheDefaultBike) {
  expect_rides({}, {}, "default bike");
}

TEST(RideMotion, FollowsAHigherSaddleALongerReachAndLowerWiderBars) {
  BikeParams b;
  b.saddle_height_m += 0.04;
  b.reach_m += 0.05;
  expect_rides(b, {.cadence_rpm = 90.0, .seconds = 2.0}, "higher saddle, longer reach");
  b = {};
  b.handlebar_height_m -= 0.06;
  b.handlebar_width_m += 0.12;
  expect_rides(b, {}, "lower, wider bars");
}

TEST(RideMotion, APedalOutOfReachIsReportedNotFaked) {
  BikeParams b;
  b.saddle_height_m = 1.1;  // far too high for a 1.75 m rider
  auto bike = make_bike(b, {.resolution = 0});
  ASSERT_TRUE(bike.ok());
  const RideMotion ride = make_ride_motion(bike->landmarks);
  double worst = 0.0;
  for (double e : ride.foot_error_m) worst = std::max(worst, e);
  EXPECT_GT(worst, 0.05);
}

}  // namespace
}  // namespace hoi::assets
