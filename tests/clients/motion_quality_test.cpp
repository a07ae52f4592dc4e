// Unit tests of hoi-retarget's metrics (clients/hoi_retarget/motion_quality.h): bone length error,
// contact distance error, penetration and the geometric balance rule, on hand-built joint
// positions with known answers.
#include "clients/hoi_retarget/motion_quality.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/assets/chair_template.h"
#include "core/body/joint_map.h"
#include "hoi/v1/retarget.pb.h"

namespace hoi::quality {
namespace {

// metrics.json back into its message (fails the test on bad JSON).
hoi::v1::RetargetMetrics parse(const std::string& json) {
  hoi::v1::RetargetMetrics m;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &m).ok()) << json;
  return m;
}

using body::Smpl;

class MotionQualityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    skeleton_ = body::smpl_skeleton();
    auto jm = body::make_smpl_joint_map(skeleton_, "smpl");
    ASSERT_TRUE(jm.ok());
    joint_map_ = *jm;
    roles_ = retarget::smpl_roles(joint_map_);
    mass_ = body::smpl_mass_model(skeleton_, joint_map_);
    body::FkState fk;
    fk.resize(skeleton_.num_joints());
    body::forward_kinematics(skeleton_, body::Pose::rest(skeleton_), &fk);
    rest_ = fk.positions;
    solved_.solved = true;
  }
  static std::size_t j(Smpl s) { return static_cast<std::size_t>(s); }

  body::Skeleton skeleton_;
  body::JointMap joint_map_;
  retarget::RoleSet roles_;
  body::MassModel mass_;
  std::vector<Vec3> rest_;
  retarget::FrameStats solved_;
};

TEST_F(MotionQualityTest, BoneLengthErrorIsZeroForRigidMotionAndMeasuresAStretch) {
  MotionQuality m(skeleton_, roles_, &mass_, nullptr, nullptr, 0.12, 1.0 / 30);
  std::vector<Vec3> moved = rest_;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  for (auto& p : moved) p = q * p + Vec3(0.3, 0.1, -2.0);
  m.add_frame(rest_, moved, nullptr, solved_, 0.0);
  EXPECT_LT(m.records()[0].bone_error_m, 1e-12);
  // Move the left wrist 3 cm along its forearm: that bone is 3 cm longer, nothing else changes.
  std::vector<Vec3> stretched = rest_;
  const Vec3 forearm = (rest_[j(Smpl::kLeftWrist)] - rest_[j(Smpl::kLeftElbow)]).normalized();
  stretched[j(Smpl::kLeftWrist)] += 0.03 * forearm;
  m.add_frame(rest_, stretched, nullptr, solved_, 0.0);
  EXPECT_NEAR(m.records()[1].bone_error_m, 0.03, 1e-9);
  EXPECT_NEAR(parse(m.json("no-ik")).bone_length_error_m(), 0.03, 5e-4) << m.json("no-ik");
}

TEST_F(MotionQualityTest, ContactErrorComparesDistancesToEachSurface) {
  const geo::TriMesh i1 = assets::make_chair({.seat_height_m = 0.45}).value();
  const geo::TriMesh i2 = assets::make_chair({.seat_height_m = 0.40}).value();
  MotionQuality m(skeleton_, roles_, &mass_, &i1, &i2, 0.12, 1.0 / 30);
  // Every joint 3 m up (no contact) except the pelvis, 5 cm above the source seat's centre.
  std::vector<Vec3> person(rest_.size(), Vec3(0, 3, 0));
  person[j(Smpl::kPelvis)] = Vec3(0, 0.50, 0);
  // copy: the same point is 10 cm above the lower seat -> 5 cm error.
  m.add_frame(person, person, nullptr, solved_, 0.0);
  // on the lower seat at the same offset -> no error.
  std::vector<Vec3> avatar = person;
  avatar[j(Smpl::kPelvis)] = Vec3(0, 0.45, 0);
  m.add_frame(person, avatar, nullptr, solved_, 0.0);
  ASSERT_EQ(m.records().size(), 2u);
  EXPECT_EQ(m.records()[0].contact_joints, 1);
  EXPECT_NEAR(m.records()[0].contact_error_cm, 5.0, 1e-6);
  EXPECT_NEAR(m.records()[1].contact_error_cm, 0.0, 1e-6);
  EXPECT_NEAR(m.records()[0].pelvis_y_avatar_m, 0.50, 1e-12);
  EXPECT_NEAR(m.records()[1].pelvis_y_avatar_m, 0.45, 1e-12);
  // Inside the target seat: penetration measured, 2 cm deep below its top.
  avatar[j(Smpl::kPelvis)] = Vec3(0, 0.38, 0);
  m.add_frame(person, avatar, nullptr, solved_, 0.0);
  EXPECT_NEAR(m.records()[2].penetration_cm, 2.0, 1e-6);
  // No joint near I1: no contact, NaN in the record and "nan" in the CSV.
  std::vector<Vec3> far(rest_.size(), Vec3(0, 3, 0));
  m.add_frame(far, far, nullptr, solved_, 0.0);
  EXPECT_TRUE(std::isnan(m.records()[3].contact_error_cm));
  EXPECT_NE(m.frames_csv().find(",nan,0,"), std::string::npos);
}

TEST_F(MotionQualityTest, RawPenetrationIsMeasuredOnEveryJointAgainstTheField) {
  // The raw target: everything below y = 0.40 (a plane's field on a 5 cm grid).
  geo::DistanceGrid field;
  field.origin = Vec3(-1, 0, -1);
  field.cell_m = 0.05;
  field.points = Eigen::Vector3i(41, 41, 41);
  for (int k = 0; k < 41; ++k) {
    for (int jj = 0; jj < 41; ++jj) {
      for (int i = 0; i < 41; ++i) field.values.push_back(static_cast<float>(jj * 0.05 - 0.40));
    }
  }
  MotionQuality m(skeleton_, roles_, &mass_, nullptr, nullptr, 0.12, 1.0 / 30);
  m.set_raw_target(&field);
  std::vector<Vec3> person(rest_.size(), Vec3(0, 1, 0));
  std::vector<Vec3> avatar = person;
  avatar.back() = Vec3(0.1, 0.37, 0.2);  // a finger or toe (any joint counts): 3 cm deep
  m.add_frame(person, avatar, nullptr, solved_, 0.0);
  m.add_frame(person, person, nullptr, solved_, 0.0);
  EXPECT_NEAR(m.records()[0].raw_penetration_cm, 3.0, 1e-4);
  EXPECT_EQ(m.records()[1].raw_penetration_cm, 0.0);
  const std::string json = m.json("ours");
  // The JSON (protobuf's mapping of hoi.v1.RetargetMetrics) carries it with the field names.
  const hoi::v1::RetargetMetrics parsed = parse(json);
  EXPECT_NEAR(parsed.raw_penetration_cm().max(), 3.0, 1e-4);
  EXPECT_TRUE(parsed.raw_penetration_cm().measured());
  EXPECT_FALSE(parsed.penetration_cm().measured());  // no I2 given
  EXPECT_EQ(parsed.raw_penetration_cm().joint_frames(), 1u);
  EXPECT_EQ(parsed.method(), "ours");
  EXPECT_TRUE(parsed.has_solver_balance_agreement());
  EXPECT_FALSE(hoi::v1::RetargetMetrics{}.has_solver_balance_agreement());
}

TEST_F(MotionQualityTest, StaticBalanceNeedsTheCentreOfMassOverTheSupport) {
  // Feet at the corners of a 20 cm square on the floor, the rest of the body above its centre.
  std::vector<Vec3> body(rest_.size(), Vec3(0, 1.0, 0));
  body[j(Smpl::kLeftAnkle)] = Vec3(0.1, 0.05, -0.1);
  body[j(Smpl::kRightAnkle)] = Vec3(-0.1, 0.05, -0.1);
  body[j(Smpl::kLeftFoot)] = Vec3(0.1, 0.02, 0.1);
  body[j(Smpl::kRightFoot)] = Vec3(-0.1, 0.02, 0.1);
  EXPECT_TRUE(MotionQuality::statically_balanced(mass_, roles_, body, nullptr, true, 0.12));
  // The upper body 1 m forward: the CoM leaves the square.
  std::vector<Vec3> leaning = body;
  for (std::size_t k = 0; k < leaning.size(); ++k) {
    if (leaning[k].y() > 0.5) leaning[k].x() += 1.0;
  }
  EXPECT_FALSE(MotionQuality::statically_balanced(mass_, roles_, leaning, nullptr, true, 0.12));
  // Without the floor as a support nothing touches: not balanced.
  EXPECT_FALSE(MotionQuality::statically_balanced(mass_, roles_, body, nullptr, false, 0.12));
  // The agreement counts only frames where the person is balanced.
  MotionQuality m(skeleton_, roles_, &mass_, nullptr, nullptr, 0.12, 1.0 / 30);
  m.add_frame(body, body, nullptr, solved_, 0.0);
  m.add_frame(body, leaning, nullptr, solved_, 0.0);
  m.add_frame(leaning, leaning, nullptr, solved_, 0.0);
  EXPECT_DOUBLE_EQ(parse(m.json()).balance_agreement(), 0.5) << m.json();
  EXPECT_EQ(parse(m.json()).balanced_source_frames(), 2u);
}

}  // namespace
}  // namespace hoi::quality
