#include "core/body/joint_map.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/body/bvh.h"

namespace hoi::body {
namespace {

TEST(JointMap, SmplSkeletonMapsOntoItself) {
  const Skeleton s = smpl_skeleton();
  auto m = make_smpl_joint_map(s, "auto");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->matched(), kSmplJoints);
  for (int i = 0; i < kSmplJoints; ++i) EXPECT_EQ(m->role_to_joint[static_cast<std::size_t>(i)], i);
}

TEST(JointMap, MixamoAndUnityNamesWithPrefixes) {
  // A Mixamo-style rig ("mixamorig:" prefixes) built from the SMPL body, renamed.
  const Skeleton smpl = smpl_skeleton();
  const std::array<const char*, kSmplJoints> mixamo = {
      "mixamorig:Hips",        "mixamorig:LeftUpLeg",    "mixamorig:RightUpLeg",
      "mixamorig:Spine",       "mixamorig:LeftLeg",      "mixamorig:RightLeg",
      "mixamorig:Spine1",      "mixamorig:LeftFoot",     "mixamorig:RightFoot",
      "mixamorig:Spine2",      "mixamorig:LeftToeBase",  "mixamorig:RightToeBase",
      "mixamorig:Neck",        "mixamorig:LeftShoulder", "mixamorig:RightShoulder",
      "mixamorig:Head",        "mixamorig:LeftArm",      "mixamorig:RightArm",
      "mixamorig:LeftForeArm", "mixamorig:RightForeArm", "mixamorig:LeftHand",
      "mixamorig:RightHand"};
  std::vector<std::string> names(mixamo.begin(), mixamo.end());
  auto s = Skeleton::create(names, smpl.parents(), smpl.offsets());
  ASSERT_TRUE(s.ok());
  auto m = make_smpl_joint_map(*s, "auto");
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->matched(), kSmplJoints);
  for (int i = 0; i < kSmplJoints; ++i) EXPECT_EQ(m->role_to_joint[static_cast<std::size_t>(i)], i);
  names = {"Hips",          "LeftUpperLeg", "RightUpperLeg", "Spine",        "LeftLowerLeg",
           "RightLowerLeg", "Chest",        "LeftFoot",      "RightFoot",    "UpperChest",
           "LeftToes",      "RightToes",    "Neck",          "LeftShoulder", "RightShoulder",
           "Head",          "LeftUpperArm", "RightUpperArm", "LeftLowerArm", "RightLowerArm",
           "LeftHand",      "RightHand"};
  auto u = Skeleton::create(names, smpl.parents(), smpl.offsets());
  ASSERT_TRUE(u.ok());
  auto mu = make_smpl_joint_map(*u, "unity");
  ASSERT_TRUE(mu.ok()) << mu.status().to_string();
  EXPECT_EQ(mu->matched(), kSmplJoints);
}

TEST(JointMap, OverridesAndErrors) {
  const Skeleton s = smpl_skeleton();
  auto parsed = parse_joint_map_overrides("# comment\nhead = neck\n\n");
  ASSERT_TRUE(parsed.ok());
  // head -> neck breaks the hierarchy (head must descend from neck strictly).
  EXPECT_FALSE(make_smpl_joint_map(s, "smpl", *parsed).ok());
  EXPECT_FALSE(make_smpl_joint_map(s, "nonsense").ok());
  EXPECT_FALSE(parse_joint_map_overrides("no equals sign").ok());
  EXPECT_FALSE(make_smpl_joint_map(s, "smpl", {{"elbow", "left_elbow"}}).ok());
  EXPECT_FALSE(make_smpl_joint_map(s, "smpl", {{"left_elbow", "no_such_joint"}}).ok());
}

TEST(JointMap, RealCmuAndCcSkeletonsMapAll22) {
  const std::string cmu = std::string(HOI_SHARED_DATA_DIR) + "/motions/cmu_mb/01_03.bvh";
  const std::string cc = std::string(HOI_SHARED_DATA_DIR) + "/motions/cmu_iclone_cc/001_08.bvh";
  if (!std::filesystem::exists(cmu) || !std::filesystem::exists(cc))
    GTEST_SKIP() << "no shared data";
  auto a = read_bvh(cmu, 0.056444);
  ASSERT_TRUE(a.ok());
  auto ma = make_smpl_joint_map(a->skeleton, "auto");
  ASSERT_TRUE(ma.ok()) << ma.status().to_string();
  EXPECT_EQ(ma->matched(), kSmplJoints);
  EXPECT_EQ(a->skeleton.name(ma->role_to_joint[static_cast<std::size_t>(Smpl::kLeftKnee)]),
            "LeftLeg");
  auto b = read_bvh(cc, 0.01);
  ASSERT_TRUE(b.ok());
  auto mb = make_smpl_joint_map(b->skeleton, "auto");
  ASSERT_TRUE(mb.ok()) << mb.status().to_string();
  EXPECT_EQ(mb->matched(), kSmplJoints);
}

}  // namespace
}  // namespace hoi::body
