#include "preprocess/rigid_icp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "preprocess/correspond.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The target is the source moved by a known rigid motion; ICP from the identity must find it.
TEST(RigidIcp, RecoversAKnownMotionOfATemplateChair) {
  const geo::TriMesh source = test::chair({}, 2);
  const Mat3 r =
      (Eigen::AngleAxisd(12.0 * kDeg, Vec3::UnitY()) * Eigen::AngleAxisd(4.0 * kDeg, Vec3::UnitX()))
          .toRotationMatrix();
  const Vec3 t(0.05, 0.02, -0.04);
  const geo::TriMesh target = test::transformed(source, r, t);
  RigidIcpSummary s;
  auto motion = rigid_icp(source, target, {}, &s);
  ASSERT_TRUE(motion.ok()) << motion.status().to_string();
  const double angle_error = Eigen::AngleAxisd(motion->linear() * r.transpose()).angle();
  double worst = 0.0;
  for (const Vec3& p : source.positions)
    worst = std::max(worst, ((*motion) * p - (r * p + t)).norm());
  std::printf(
      "rigid ICP: %d iterations, rms %.2e -> %.2e m, angle error %.2e deg, worst vertex %.2e m\n",
      s.iterations, s.initial_rms_m, s.final_rms_m, angle_error / kDeg, worst);
  EXPECT_LT(angle_error, 0.01 * kDeg);
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(s.final_rms_m, 1e-5);
  EXPECT_NEAR(s.angle_deg, Eigen::AngleAxisd(r).angle() / kDeg, 0.01);
}

// Floor mode: a turn about +Y and a shift along the floor, and nothing else is allowed, so the
// chair's feet stay on y = 0 even though the target was also nudged up a little.
TEST(RigidIcp, YawOnlyKeepsTheFloor) {
  const geo::TriMesh source = test::chair({}, 2);
  const Mat3 r = Eigen::AngleAxisd(-15.0 * kDeg, Vec3::UnitY()).toRotationMatrix();
  const Vec3 t(0.1, 0.0, -0.05);
  const geo::TriMesh target = test::transformed(source, r, t);
  auto motion = rigid_icp(source, target, {.yaw_only = true});
  ASSERT_TRUE(motion.ok());
  EXPECT_LT(Eigen::AngleAxisd(motion->linear() * r.transpose()).angle(), 0.01 * kDeg);
  EXPECT_LT((motion->translation() - t).norm(), 1e-4);
  EXPECT_NEAR(motion->translation().y(), 0.0, 1e-12);
  // A target lifted by 2 cm: the yaw-only motion cannot follow it up.
  const geo::TriMesh lifted = test::transformed(source, Mat3::Identity(), Vec3(0, 0.02, 0));
  auto stay = rigid_icp(source, lifted, {.yaw_only = true});
  ASSERT_TRUE(stay.ok());
  EXPECT_NEAR(stay->translation().y(), 0.0, 1e-12);
  EXPECT_LT(Eigen::AngleAxisd(stay->linear()).angle(), 1e-9);
}

// Trimming: the target has an extra part (armrests) the source lacks; the 90% closest matches
// still find the known motion of the common part to within a few millimetres.
TEST(RigidIcp, TrimmingIgnoresAPartTheSourceLacks) {
  const geo::TriMesh source = test::chair({}, 2);
  const Mat3 r = Eigen::AngleAxisd(8.0 * kDeg, Vec3::UnitY()).toRotationMatrix();
  const Vec3 t(-0.03, 0.0, 0.04);
  const geo::TriMesh with_arms =
      assets::make_chair({}, {.armrests = true, .resolution = 2}).value();
  const geo::TriMesh target = test::transformed(with_arms, r, t);
  RigidIcpSummary s;
  auto motion = rigid_icp(source, target, {.yaw_only = true}, &s);
  ASSERT_TRUE(motion.ok());
  double worst = 0.0;
  for (const Vec3& p : source.positions)
    worst = std::max(worst, ((*motion) * p - (r * p + t)).norm());
  std::printf("rigid ICP with an extra part: worst vertex %.4f m after %d iterations\n", worst,
              s.iterations);
  EXPECT_LT(worst, 0.005);
}

// In correspond: a target turned by 20° about +Y and moved along the floor, no landmarks. The
// bounding boxes alone align it badly; with rigid ICP after them NICP lands on the truth.
TEST(RigidIcp, LetsNicpAlignATurnedTargetWithoutLandmarks) {
  const assets::ChairParams p2{.seat_height_m = 0.42, .back_angle_rad = 0.2};
  const geo::TriMesh source = test::chair({}, 2);
  const Mat3 turn = Eigen::AngleAxisd(20.0 * kDeg, Vec3::UnitY()).toRotationMatrix();
  const Vec3 shift(0.2, 0.0, -0.1);
  const geo::TriMesh target = test::transformed(test::chair(p2, 3), turn, shift);
  const geo::TriMesh truth = test::transformed(test::chair(p2, 2), turn, shift);
  const double size = geo::bounding_box(target).diagonal().norm();
  auto error_to_truth = [&](bool rigid) {
    CorrespondOptions o;
    o.floor = true;
    o.rigid_icp = rigid;
    CorrespondSummary s;
    auto out = correspond(source, target, {}, o, &s);
    EXPECT_TRUE(out.ok()) << out.status().to_string();
    if (!out.ok()) return 1e9;
    EXPECT_EQ(s.flipped_triangles, 0);
    EXPECT_EQ(s.rigid_ran, rigid);
    double err = 0;
    for (std::size_t i = 0; i < truth.positions.size(); ++i)
      err += (out->positions[i] - truth.positions[i]).norm();
    return err / static_cast<double>(truth.positions.size());
  };
  const double with = error_to_truth(true);
  const double without = error_to_truth(false);
  std::printf(
      "NICP on a target turned 20 deg: mean error to truth %.4f m with rigid ICP, %.4f m without "
      "(size %.2f m)\n",
      with, without, size);
  EXPECT_LT(with, 0.02 * size);
  EXPECT_LT(with, 0.5 * without);
}

// A motion beyond max_angle_deg is a wrong minimum for objects in their object frames: the
// identity comes back, flagged.
TEST(RigidIcp, RejectsATurnBeyondTheLimit) {
  const geo::TriMesh source = test::chair({}, 2);
  const Mat3 r = Eigen::AngleAxisd(40.0 * kDeg, Vec3::UnitY()).toRotationMatrix();
  const geo::TriMesh target = test::transformed(source, r, Vec3::Zero());
  RigidIcpSummary s;
  auto wide = rigid_icp(source, target, {.max_angle_deg = 60.0}, &s);
  ASSERT_TRUE(wide.ok());
  EXPECT_FALSE(s.rejected);
  EXPECT_LT(Eigen::AngleAxisd(wide->linear() * r.transpose()).angle(), 0.01 * kDeg);
  auto narrow = rigid_icp(source, target, {.max_angle_deg = 20.0}, &s);
  ASSERT_TRUE(narrow.ok());
  EXPECT_TRUE(s.rejected);
  EXPECT_LT((narrow->matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-15);
}

TEST(RigidIcp, BadInput) {
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_FALSE(rigid_icp(geo::TriMesh{}, box).ok());
  EXPECT_FALSE(rigid_icp(box, geo::TriMesh{}).ok());
  EXPECT_FALSE(rigid_icp(box, box, {.max_iterations = 0}).ok());
  EXPECT_FALSE(rigid_icp(box, box, {.trim_fraction = 0.0}).ok());
  // Identical surfaces: the identity, exactly.
  auto same = rigid_icp(box, box);
  ASSERT_TRUE(same.ok());
  EXPECT_LT((same->matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace hoi::pre
