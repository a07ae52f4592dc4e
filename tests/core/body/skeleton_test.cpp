#include "core/body/skeleton.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

#include "core/body/joint_map.h"
#include "core/body/mass_model.h"
#include "core/body/so3.h"

namespace hoi::body {
namespace {

Eigen::Quaterniond random_rotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(u(rng), axis));
}

TEST(So3, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Quaterniond q = random_rotation(rng, 3.1);
    const Eigen::Quaterniond back = so3_exp(so3_log(q));
    EXPECT_LT(q.angularDistance(back), 1e-12);
  }
  EXPECT_LT(so3_log(Eigen::Quaterniond::Identity()).norm(), 1e-15);
  const Vec3 tiny(1e-14, -2e-14, 3e-14);
  EXPECT_LT((so3_log(so3_exp(tiny)) - tiny).norm(), 1e-20);
}

TEST(So3, LeftJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Vec3 v = Vec3(n(rng), n(rng), n(rng)) * (i < 10 ? 1e-7 : 0.8);
    const Eigen::Matrix3d jl = so3_left_jacobian(v);
    for (int c = 0; c < 3; ++c) {
      const double h = 1e-6;
      const Vec3 dv = Vec3::Unit(c) * h;
      // exp(v + dv) exp(v)^-1 ≈ exp(J_l dv)
      const Vec3 w = so3_log(so3_exp(v + dv) * so3_exp(v - dv).conjugate()) / (2 * h);
      EXPECT_LT((w - jl.col(c)).norm(), 1e-6) << i;
    }
  }
}

// A naive oracle: 4×4 homogeneous transforms multiplied from the root down.
std::vector<Vec3> naive_positions(const Skeleton& s, const Pose& pose) {
  std::vector<Eigen::Matrix4d> world(static_cast<std::size_t>(s.num_joints()));
  std::vector<Vec3> out;
  for (int j = 0; j < s.num_joints(); ++j) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() =
        pose.local_rotations[static_cast<std::size_t>(j)].toRotationMatrix();
    local.topRightCorner<3, 1>() = j == 0 ? pose.root_position : s.offset(j);
    world[static_cast<std::size_t>(j)] =
        j == 0 ? local : Eigen::Matrix4d(world[static_cast<std::size_t>(s.parent(j))] * local);
    out.push_back(world[static_cast<std::size_t>(j)].topRightCorner<3, 1>());
  }
  return out;
}

TEST(ForwardKinematics, MatchesNaiveOracle) {
  const Skeleton s = smpl_skeleton();
  std::mt19937 rng(3);
  FkState fk;
  fk.resize(s.num_joints());
  for (int trial = 0; trial < 200; ++trial) {
    Pose pose = Pose::rest(s);
    pose.root_position = Vec3(0.3, 0.9, -0.2) * (trial % 3);
    for (auto& q : pose.local_rotations) q = random_rotation(rng, 2.0);
    forward_kinematics(s, pose, &fk);
    const std::vector<Vec3> oracle = naive_positions(s, pose);
    for (int j = 0; j < s.num_joints(); ++j) {
      EXPECT_LT(
          (fk.positions[static_cast<std::size_t>(j)] - oracle[static_cast<std::size_t>(j)]).norm(),
          1e-12);
    }
  }
}

TEST(ForwardKinematics, BoneLengthsArePreserved) {
  const Skeleton s = smpl_skeleton(1.6);
  std::mt19937 rng(4);
  FkState fk;
  fk.resize(s.num_joints());
  Pose pose = Pose::rest(s);
  for (auto& q : pose.local_rotations) q = random_rotation(rng, 3.0);
  forward_kinematics(s, pose, &fk);
  for (int j = 1; j < s.num_joints(); ++j) {
    EXPECT_NEAR((fk.positions[static_cast<std::size_t>(j)] -
                 fk.positions[static_cast<std::size_t>(s.parent(j))])
                    .norm(),
                s.offset(j).norm(), 1e-12);
  }
}

TEST(Skeleton, CreateRefusesBadHierarchies) {
  EXPECT_FALSE(Skeleton::create({}, {}, {}).ok());
  EXPECT_FALSE(Skeleton::create({"a", "a"}, {-1, 0}, {Vec3::Zero(), Vec3::Zero()}).ok());
  EXPECT_FALSE(Skeleton::create({"a", "b"}, {-1, 1}, {Vec3::Zero(), Vec3::Zero()}).ok());
  EXPECT_FALSE(Skeleton::create({"a", "b"}, {0, 0}, {Vec3::Zero(), Vec3::Zero()}).ok());
  EXPECT_FALSE(Skeleton::create({"a"}, {-1}, {Vec3(NAN, 0, 0)}).ok());
  auto ok =
      Skeleton::create({"a", "b", "c"}, {-1, 0, 1}, {Vec3::Zero(), Vec3::UnitY(), Vec3::UnitY()});
  ASSERT_TRUE(ok.ok());
  EXPECT_TRUE(ok->is_ancestor_or_self(0, 2));
  EXPECT_FALSE(ok->is_ancestor_or_self(2, 0));
  EXPECT_EQ(ok->find("c"), 2);
  EXPECT_EQ(ok->find("zz"), -1);
}

TEST(MassModel, DeLevaFractionsSumToOneAndComIsInsideTheBody) {
  const Skeleton s = smpl_skeleton();
  JointMap map;
  for (int i = 0; i < kSmplJoints; ++i) map.role_to_joint.push_back(i);
  const MassModel m = smpl_mass_model(s, map);
  EXPECT_NEAR(m.total_fraction, 1.0, 1e-9);
  FkState fk;
  fk.resize(s.num_joints());
  forward_kinematics(s, Pose::rest(s), &fk);
  const Vec3 c = center_of_mass(m, fk.positions);
  // Standing T-pose: the CoM is near the pelvis, a little above it, centred left-right.
  EXPECT_NEAR(c.x(), 0.0, 1e-9);
  EXPECT_GT(c.y(), 0.85);
  EXPECT_LT(c.y(), 1.15);
}

}  // namespace
}  // namespace hoi::body
