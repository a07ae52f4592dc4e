// The follower (core/retarget/follower.h, Eq. 2) with known answers: w = 1 is the solved pose,
// w = ½ halfway (root midpoint, each rotation by half the angle), and repeated following of a
// fixed pose closes the gap geometrically, (1 − w)ⁿ.
#include "core/retarget/follower.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hoi::retarget {
namespace {

body::Pose pose(const Vec3& root, double angle_rad) {
  body::Pose p;
  p.root_position = root;
  p.local_rotations = {Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, Vec3::UnitY())),
                       Eigen::Quaterniond(Eigen::AngleAxisd(-angle_rad, Vec3::UnitX()))};
  return p;
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(Follower, FullWeightIsTheSolvedPose) {
  const body::Pose prev = pose(Vec3(0, 0, 0), 0.0), solved = pose(Vec3(0.2, 0.9, -0.1), 1.0);
  body::Pose out;
  follow(prev, solved, 1.0, &out);
  EXPECT_NEAR((out.root_position - solved.root_position).norm(), 0.0, 1e-15);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(angle_between(out.local_rotations[i], solved.local_rotations[i]), 0.0, 1e-9);
  }
}

TEST(Follower, HalfWeightIsHalfway) {
  const body::Pose prev = pose(Vec3(0, 1, 0), 0.2), solved = pose(Vec3(0.4, 1, 0.2), 1.0);
  body::Pose out;
  follow(prev, solved, 0.5, &out);
  EXPECT_NEAR((out.root_position - Vec3(0.2, 1, 0.1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(angle_between(out.local_rotations[0], prev.local_rotations[0]), 0.4, 1e-9);
  EXPECT_NEAR(angle_between(out.local_rotations[0], solved.local_rotations[0]), 0.4, 1e-9);
}

TEST(Follower, RepeatedFollowingClosesTheGapGeometrically) {
  const body::Pose solved = pose(Vec3(1, 0, 0), 1.2);
  body::Pose out = pose(Vec3(0, 0, 0), 0.0);
  const double w = 0.3;
  for (int n = 1; n <= 10; ++n) {
    body::Pose next;
    follow(out, solved, w, &next);
    out = next;
    const double left = std::pow(1 - w, n);
    EXPECT_NEAR((solved.root_position - out.root_position).norm(), left, 1e-12) << n;
    EXPECT_NEAR(angle_between(out.local_rotations[0], solved.local_rotations[0]), 1.2 * left, 1e-9)
        << n;
  }
}

}  // namespace
}  // namespace hoi::retarget
