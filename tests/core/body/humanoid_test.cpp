#include "core/body/humanoid.h"

#include <gtest/gtest.h>

#include <random>

namespace hoi::body {
namespace {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;

int joint_of(Smpl role) { return static_cast<int>(role); }

TEST(Humanoid, NamesAndHierarchyAreUnitys) {
  EXPECT_EQ(humanoid_bone_name(0), "Hips");
  EXPECT_EQ(humanoid_bone_name(54), "UpperChest");
  EXPECT_EQ(humanoid_bone_name(27), "LeftIndexProximal");
  EXPECT_EQ(humanoid_bone_name(53), "RightLittleDistal");
  for (int b = 0; b < kHumanoidBones; ++b) {
    EXPECT_EQ(find_humanoid_bone(humanoid_bone_name(b)), b);
    // Every chain ends at the Hips within a few steps (no cycles).
    int at = b, steps = 0;
    while (humanoid_bone_parent(at) >= 0 && steps < 10) {
      at = humanoid_bone_parent(at);
      ++steps;
    }
    EXPECT_EQ(at, 0) << humanoid_bone_name(b);
  }
  EXPECT_EQ(find_humanoid_bone("hips"), -1);
  EXPECT_EQ(humanoid_bone_name(humanoid_bone_parent(find_humanoid_bone("LeftThumbDistal"))),
            "LeftThumbIntermediate");
  EXPECT_EQ(humanoid_bone_name(humanoid_bone_parent(find_humanoid_bone("Neck"))), "UpperChest");
}

// The mirror is a change of frame: converting, then rotating, equals rotating, then converting;
// it is its own inverse and keeps quaternions unit.
TEST(Humanoid, FrameChangeCommutesWithRotation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 200; ++i) {
    const Quaterniond q = Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Vec3 v(n(rng), n(rng), n(rng));
    EXPECT_LT((unity_from_ours(q) * unity_from_ours(v) - unity_from_ours(Vec3(q * v))).norm(),
              1e-12);
    EXPECT_LT((ours_from_unity(unity_from_ours(v)) - v).norm(), 1e-15);
    EXPECT_LT(ours_from_unity(unity_from_ours(q)).angularDistance(q), 1e-12);
    EXPECT_NEAR(unity_from_ours(q).norm(), 1.0, 1e-12);
    // Composition survives: (q1 q2)' = q1' q2'.
    const Quaterniond r = Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    EXPECT_LT((unity_from_ours(q) * unity_from_ours(r)).angularDistance(unity_from_ours(q * r)),
              1e-12);
  }
}

// A Unity humanoid's left arm as a VMC receiver has it at rest, written down in Unity's own
// terms (facing +Z, its left on -X, every rotation identity): upper arm, lower arm, hand.
struct UnityArm {
  std::array<Vec3, 3> offsets = {Vec3(-0.12, 0.0, 0.0), Vec3(-0.26, 0.0, 0.0),
                                 Vec3(-0.25, 0.0, 0.0)};
  // Local rotations of LeftUpperArm, LeftLowerArm, LeftHand → the hand's position relative to
  // the shoulder, by Unity's own Transform arithmetic (p = p_parent + R_parent · offset).
  Vec3 hand(const std::array<Quaterniond, 3>& local) const {
    Quaterniond world = Quaterniond::Identity();
    Vec3 p = offsets[0];  // the upper arm's joint
    for (int k = 0; k < 2; ++k) {
      world = world * local[static_cast<std::size_t>(k)];
      p += world * offsets[static_cast<std::size_t>(k) + 1];
    }
    return p;
  }
};

// The left arm of our SMPL body raised straight up (a quarter turn about +Z takes the arm's +X
// to +Y), sent to a Unity humanoid: its left hand is above its shoulder, on its left side. And
// the same arm pointed forward (+Z) points forward on the Unity body too.
TEST(Humanoid, RaisedLeftArmStaysRaisedOursToUnity) {
  const Skeleton s = smpl_skeleton();
  auto roles = make_smpl_joint_map(s, "smpl");
  ASSERT_TRUE(roles.ok());
  auto map = make_humanoid_map(s, *roles);
  ASSERT_TRUE(map.ok()) << map.status().to_string();
  const UnityArm arm;
  auto unity_hand = [&](const Quaterniond& upper_arm, bool mirror_z) {
    Pose pose = Pose::rest(s);
    pose.local_rotations[static_cast<std::size_t>(joint_of(Smpl::kLeftShoulder))] = upper_arm;
    FkState fk;
    fk.resize(s.num_joints());
    forward_kinematics(s, pose, &fk);
    // Ours: the wrist is where we meant it.
    const Vec3 ours = fk.positions[static_cast<std::size_t>(joint_of(Smpl::kLeftWrist))] -
                      fk.positions[static_cast<std::size_t>(joint_of(Smpl::kLeftShoulder))];
    EXPECT_GT((upper_arm * Vec3::UnitX()).dot(ours), 0.5);
    std::vector<Quaterniond> rot;
    std::vector<Vec3> pos;
    humanoid_local_poses(*map, fk, &rot, &pos);
    std::array<Quaterniond, 3> local{};
    for (std::size_t i = 0; i < map->joints.size(); ++i) {
      const std::string_view bone = humanoid_bone_name(map->bones[i]);
      const int k = bone == "LeftUpperArm"   ? 0
                    : bone == "LeftLowerArm" ? 1
                    : bone == "LeftHand"     ? 2
                                             : -1;
      if (k < 0) continue;
      const Quaterniond& q = rot[i];
      // The rejected alternative, for contrast: mirroring z, (-qx, -qy, qz, qw).
      local[static_cast<std::size_t>(k)] =
          mirror_z ? Quaterniond(q.w(), -q.x(), -q.y(), q.z()) : unity_from_ours(q);
    }
    return Vec3(arm.hand(local) - arm.offsets[0]);
  };
  const Quaterniond raise(AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  const Vec3 raised = unity_hand(raise, false);
  EXPECT_NEAR(raised.y(), 0.51, 1e-9);  // straight up: lower arm + hand
  EXPECT_NEAR(raised.x(), 0.0, 1e-9);
  EXPECT_NEAR(raised.z(), 0.0, 1e-9);
  // Mirroring z instead lowers the arm on the receiver's body.
  EXPECT_NEAR(unity_hand(raise, true).y(), -0.51, 1e-9);
  // Forward (our +Z; a turn of -90° about +Y takes +X to +Z) is forward in Unity (+Z).
  const Vec3 forward = unity_hand(Quaterniond(AngleAxisd(-M_PI / 2, Vec3::UnitY())), false);
  EXPECT_NEAR(forward.z(), 0.51, 1e-9);
  EXPECT_NEAR(forward.x(), 0.0, 1e-9);
  // At rest the arm hangs out to the body's left: -X in Unity.
  EXPECT_NEAR(unity_hand(Quaterniond::Identity(), false).x(), -0.51, 1e-9);
}

// The other way: a Unity sender raises its humanoid's left arm (a turn of -90° about Unity's
// +Z takes its -X arm to +Y); on our SMPL body the left wrist ends up above the left shoulder.
TEST(Humanoid, RaisedLeftArmStaysRaisedUnityToOurs) {
  const UnityArm arm;
  const Quaterniond raise_unity(AngleAxisd(-M_PI / 2, Vec3::UnitZ()));
  const Vec3 in_unity =
      arm.hand({raise_unity, Quaterniond::Identity(), Quaterniond::Identity()}) - arm.offsets[0];
  ASSERT_NEAR(in_unity.y(), 0.51, 1e-9);  // the sender's arm is up

  const Skeleton s = smpl_skeleton();
  Pose pose = Pose::rest(s);
  pose.local_rotations[static_cast<std::size_t>(joint_of(Smpl::kLeftShoulder))] =
      ours_from_unity(raise_unity);
  // The whole body turned to face +X, to check the arm goes with the body, not the world.
  pose.local_rotations[0] = Quaterniond(AngleAxisd(M_PI / 2, Vec3::UnitY()));
  FkState fk;
  fk.resize(s.num_joints());
  forward_kinematics(s, pose, &fk);
  const Vec3 shoulder = fk.positions[static_cast<std::size_t>(joint_of(Smpl::kLeftShoulder))];
  const Vec3 wrist = fk.positions[static_cast<std::size_t>(joint_of(Smpl::kLeftWrist))];
  EXPECT_NEAR(wrist.y() - shoulder.y(), 0.51, 1e-9);
  // The body's left (its left hip minus its right hip) still has the shoulder on it.
  const Vec3 left = fk.positions[static_cast<std::size_t>(joint_of(Smpl::kLeftHip))] -
                    fk.positions[static_cast<std::size_t>(joint_of(Smpl::kRightHip))];
  const Vec3 pelvis = fk.positions[0];
  EXPECT_GT((shoulder - pelvis).dot(left.normalized()), 0.15);
  EXPECT_NEAR((wrist - shoulder).dot(left.normalized()), 0.0, 1e-9);
}

TEST(Humanoid, MapsSmplRolesNamesAndMixamoFingers) {
  const Skeleton smpl = smpl_skeleton();
  auto roles = make_smpl_joint_map(smpl, "smpl");
  ASSERT_TRUE(roles.ok());
  auto m = make_humanoid_map(smpl, *roles);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m->joints.size(), static_cast<std::size_t>(kSmplJoints));
  EXPECT_EQ(m->joints[0], 0);
  EXPECT_EQ(m->parent[0], -1);
  for (std::size_t i = 0; i < m->joints.size(); ++i) {
    const Smpl role = static_cast<Smpl>(m->joints[i]);
    EXPECT_EQ(m->bones[i], humanoid_bone_of_role(role));
    if (i > 0) {  // SMPL's parents are the humanoid parents
      EXPECT_EQ(m->joints[static_cast<std::size_t>(m->parent[i])], smpl_parent(role));
    }
  }
  // A Mixamo hand under a rig with an unmapped joint between hips and spine.
  std::vector<std::string> names = {"mixamorig:Hips",
                                    "Extra",
                                    "mixamorig:Spine",
                                    "mixamorig:LeftHandIndex1",
                                    "mixamorig:LeftHandIndex2",
                                    "mixamorig:LeftHandIndex4",
                                    "Jaw"};
  auto s = Skeleton::create(names, {-1, 0, 1, 2, 3, 4, 2},
                            {Vec3(0, 1, 0), Vec3(0, 0.1, 0), Vec3(0, 0.1, 0), Vec3(0.1, 0, 0),
                             Vec3(0.03, 0, 0), Vec3(0.02, 0, 0), Vec3(0, 0.2, 0)});
  ASSERT_TRUE(s.ok());
  auto r = make_smpl_joint_map(*s, "mixamo");
  ASSERT_TRUE(r.ok());
  auto h = make_humanoid_map(*s, *r);
  ASSERT_TRUE(h.ok()) << h.status().to_string();
  std::vector<std::string> got;
  for (int b : h->bones) got.emplace_back(humanoid_bone_name(b));
  EXPECT_EQ(got, (std::vector<std::string>{"Hips", "Spine", "LeftIndexProximal",
                                           "LeftIndexIntermediate", "Jaw"}));
  EXPECT_EQ(h->parent, (std::vector<int>{-1, 0, 1, 2, 1}));

  // No Hips: refused.
  auto bare = Skeleton::create({"root", "a"}, {-1, 0}, {Vec3::Zero(), Vec3(0, 1, 0)});
  ASSERT_TRUE(bare.ok());
  JointMap none;
  none.role_to_joint.assign(kSmplJoints, -1);
  EXPECT_FALSE(make_humanoid_map(*bare, none).ok());
}

// A joint between two bones folds into the child's local pose: the child's local rotation is
// the in-between joint's and its own, and its position is measured from the bone parent.
TEST(Humanoid, LocalPosesFoldUnmappedJoints) {
  auto s = Skeleton::create({"Hips", "Extra", "Spine"}, {-1, 0, 1},
                            {Vec3(0, 1, 0), Vec3(0, 0.1, 0), Vec3(0, 0.2, 0)});
  ASSERT_TRUE(s.ok());
  JointMap none;
  none.role_to_joint.assign(kSmplJoints, -1);
  auto m = make_humanoid_map(*s, none);
  ASSERT_TRUE(m.ok());
  Pose pose = Pose::rest(*s);
  pose.root_position = Vec3(0.5, 0.9, -1.0);
  pose.local_rotations[0] = Quaterniond(AngleAxisd(0.3, Vec3::UnitY()));
  pose.local_rotations[1] = Quaterniond(AngleAxisd(0.4, Vec3::UnitX()));
  pose.local_rotations[2] = Quaterniond(AngleAxisd(-0.2, Vec3::UnitZ()));
  FkState fk;
  fk.resize(3);
  forward_kinematics(*s, pose, &fk);
  std::vector<Quaterniond> rot;
  std::vector<Vec3> pos;
  humanoid_local_poses(*m, fk, &rot, &pos);
  ASSERT_EQ(rot.size(), 2u);
  EXPECT_LT(rot[0].angularDistance(pose.local_rotations[0]), 1e-12);
  EXPECT_LT((pos[0] - pose.root_position).norm(), 1e-12);
  EXPECT_LT(rot[1].angularDistance(pose.local_rotations[1] * pose.local_rotations[2]), 1e-12);
  EXPECT_LT((pos[1] - Vec3(0, 0.1, 0) - pose.local_rotations[1] * Vec3(0, 0.2, 0)).norm(), 1e-12);
}

}  // namespace
}  // namespace hoi::body
