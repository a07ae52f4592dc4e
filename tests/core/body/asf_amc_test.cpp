#include "core/body/asf_amc.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/body/joint_map.h"

namespace hoi::body {
namespace {

constexpr const char* kAsf = R"(:version 1.10
:units
  mass 1.0
  length 1.0
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name upper
     direction 0 1 0
     length 2
     axis 0 0 90 XYZ
     dof rx
  end
  begin
     id 2
     name lower
     direction 1 0 0
     length 1
     axis 0 0 0 XYZ
     dof rx ry rz
  end
:hierarchy
  begin
    root upper
    upper lower
  end
)";

TEST(AsfAmc, BoneAxisFramesTurnTheDofs) {
  auto asf = parse_asf(kAsf, 1.0);
  ASSERT_TRUE(asf.ok()) << asf.status().to_string();
  // root, upper, lower, lower_end
  ASSERT_EQ(asf->skeleton.num_joints(), 4);
  EXPECT_TRUE(asf->skeleton.is_end_site(3));
  auto m =
      parse_amc(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 0 0 0\nupper 90\nlower 0 0 0\n", *asf);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  ASSERT_EQ(m->frames.size(), 1u);
  FkState fk;
  fk.resize(4);
  forward_kinematics(m->skeleton, m->frames[0], &fk);
  EXPECT_LT((fk.positions[0] - Vec3(1, 2, 3)).norm(), 1e-12);
  // upper's local x is the world's y (axis 0 0 90): rx 90 turns about world y, so the
  // child bone "lower" (+x) swings to -z; lower starts at the end of upper (+2 y).
  EXPECT_LT((fk.positions[2] - Vec3(1, 4, 3)).norm(), 1e-12);
  EXPECT_LT((fk.positions[3] - Vec3(1, 4, 2)).norm(), 1e-12);
}

TEST(AsfAmc, MalformedFilesAreRefused) {
  EXPECT_FALSE(parse_asf("", 1.0).ok());
  EXPECT_FALSE(parse_asf(":bonedata\n begin\n name a\n", 1.0).ok());
  EXPECT_FALSE(parse_asf(":bonedata\n begin\n name a\n dof rw\n end\n", 1.0).ok());
  auto asf = parse_asf(kAsf, 1.0);
  ASSERT_TRUE(asf.ok());
  EXPECT_FALSE(parse_amc("", *asf).ok());
  EXPECT_FALSE(parse_amc("1\nupper 1 2\n", *asf).ok());
  EXPECT_FALSE(parse_amc("1\nnobody 1\n", *asf).ok());
  EXPECT_FALSE(parse_amc("1\nupper nan\n", *asf).ok());
  EXPECT_FALSE(parse_amc("upper 1\n", *asf).ok());
}

TEST(AsfAmc, RealHdm05SquatsToBvhAndBack) {
  const std::string dir = std::string(HOI_SHARED_DATA_DIR) + "/motions/hdm05/";
  if (!std::filesystem::exists(dir + "HDM_bd.asf")) GTEST_SKIP() << "no shared data";
  auto m = read_asf_amc(dir + "HDM_bd.asf", dir + "HDM_bd_squat1Reps_001_120.amc", 0.056444);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_GT(m->frames.size(), 100u);
  auto roles = make_smpl_joint_map(m->skeleton, "auto");
  ASSERT_TRUE(roles.ok()) << roles.status().to_string();
  EXPECT_EQ(roles->matched(), kSmplJoints);
  // Standing at the start: the head well above the feet, about a person's height.
  FkState fk;
  fk.resize(m->skeleton.num_joints());
  forward_kinematics(m->skeleton, m->frames[0], &fk);
  const double head = fk.positions[static_cast<std::size_t>(
                                       roles->role_to_joint[static_cast<std::size_t>(Smpl::kHead)])]
                          .y();
  const double toe =
      fk.positions[static_cast<std::size_t>(
                       roles->role_to_joint[static_cast<std::size_t>(Smpl::kLeftFoot)])]
          .y();
  EXPECT_GT(head - toe, 1.3);
  EXPECT_LT(head - toe, 2.0);
  // AMC -> BVH -> the same joint positions.
  auto back = parse_bvh(format_bvh(*m, 0.01), 0.01);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  FkState fb;
  fb.resize(back->skeleton.num_joints());
  double worst = 0;
  for (std::size_t f = 0; f < m->frames.size(); f += 10) {
    forward_kinematics(m->skeleton, m->frames[f], &fk);
    forward_kinematics(back->skeleton, back->frames[f], &fb);
    for (int j = 0; j < m->skeleton.num_joints(); ++j) {
      const int k = back->skeleton.find(m->skeleton.name(j));
      ASSERT_GE(k, 0);
      worst = std::max(worst, (fk.positions[static_cast<std::size_t>(j)] -
                               fb.positions[static_cast<std::size_t>(k)])
                                  .norm());
    }
  }
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace hoi::body
