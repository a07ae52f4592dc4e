// Contacts and penetration on the raw target (the map's distance fields): known answers with a
// raw object that differs from the map's surface I2 by a known amount.
#include <gtest/gtest.h>

#include "core/body/so3.h"
#include "tests/core/retarget/retarget_fixtures.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::retarget {
namespace {

using body::Smpl;

const assets::ChairTemplate kTemplate{.armrests = false, .resolution = 1};

std::shared_ptr<const map::SpatialMap> map_with_raw_target(const geo::TriMesh& a,
                                                           const geo::TriMesh& b,
                                                           const geo::TriMesh& raw_b) {
  pre::BuildMapOptions opt;
  opt.space.floor_mode = true;
  opt.raw_target = &raw_b;
  return map::SpatialMap::create(pre::build_map(a, b, opt).value()).value();
}

double mean_seated_hips_offset(const std::shared_ptr<const map::SpatialMap>& map,
                               RetargetOptions opt) {
  auto rt = test::smpl_retargeter(map, opt);
  const assets::SitDownParams sp;
  const body::Motion motion = assets::make_sit_down_motion(sp);
  body::FkState fa, fp;
  fa.resize(22);
  fp.resize(22);
  body::Pose out;
  double sum = 0;
  int n = 0;
  for (int f = 0; f < static_cast<int>(motion.frames.size()); ++f) {
    EXPECT_TRUE(rt->step(motion.frames[static_cast<std::size_t>(f)], &out).ok());
    if (f < sp.stand_frames + sp.descend_frames + 10) continue;
    body::forward_kinematics(rt->skeleton(), out, &fa);
    body::forward_kinematics(rt->skeleton(), motion.frames[static_cast<std::size_t>(f)], &fp);
    for (Smpl h : {Smpl::kLeftHip, Smpl::kRightHip}) {
      sum += fa.positions[static_cast<std::size_t>(h)].y() -
             fp.positions[static_cast<std::size_t>(h)].y();
      ++n;
    }
  }
  return sum / n;
}

TEST(RawSurface, ContactsKeepTheDistanceToTheRawSeat) {
  // Same stool (a chair with a 3 cm lip for a back), but the raw target stands 2 cm higher
  // than I2 (a clean surface that sank into the real seat): the hips must sit 2 cm higher, as
  // far above the real seat as the person's were above theirs. (With a backrest the spine's
  // contact with it holds the torso where I2's correspondence puts it along the back.)
  const geo::TriMesh a =
      assets::make_chair({.seat_height_m = 0.45, .back_height_m = 0.03}, kTemplate).value();
  geo::TriMesh raw_b = a;
  for (Vec3& p : raw_b.positions) p.y() += 0.02;
  const auto map = map_with_raw_target(a, a, raw_b);
  RetargetOptions on;
  RetargetOptions off;
  off.raw_contacts = false;
  off.penetration_weight = 0;
  const double with_raw = mean_seated_hips_offset(map, on);
  const double on_i2 = mean_seated_hips_offset(map, off);
  std::printf("seated hips above the person's: raw contacts %.4f m, on I2 %.4f m\n", with_raw,
              on_i2);
  EXPECT_NEAR(with_raw, 0.02, 0.004);
  EXPECT_NEAR(on_i2, 0.0, 0.002);
}

TEST(RawSurface, NoJointGoesIntoTheRawTarget) {
  // The target's raw object has a block where the standing person's left wrist is (I2 has
  // not): the wrist is held outside it, by the margin.
  const geo::TriMesh a = assets::make_chair({.seat_height_m = 0.45}, kTemplate).value();
  const body::Motion motion =
      assets::make_sit_down_motion({.stand_frames = 30, .descend_frames = 1, .seated_frames = 1});
  const body::Skeleton s = body::smpl_skeleton();
  body::FkState fp;
  fp.resize(22);
  body::forward_kinematics(s, motion.frames[0], &fp);
  const Vec3 wrist = fp.positions[static_cast<std::size_t>(Smpl::kLeftWrist)];
  // The block's top 2 cm above the wrist.
  const Vec3 lo = wrist - Vec3(0.08, 0.15, 0.08), hi = wrist + Vec3(0.08, 0.02, 0.08);
  const geo::TriMesh raw_b = test::merged(a, test::box_mesh(lo, hi));
  const auto map = map_with_raw_target(a, a, raw_b);
  const geo::DistanceGrid& field = map->data().target_field;
  auto deepest = [&](RetargetOptions opt) {
    auto rt = test::smpl_retargeter(map, opt);
    body::Pose out;
    double worst = 1e9;
    for (int f = 0; f < 30; ++f) {
      EXPECT_TRUE(rt->step(motion.frames[static_cast<std::size_t>(f)], &out).ok());
      for (const Vec3& p : rt->avatar_positions()) worst = std::min(worst, field.value(p));
    }
    return worst;
  };
  RetargetOptions off;
  off.penetration_weight = 0;
  const double without = deepest(off), with = deepest({});
  std::printf("nearest joint to the raw target: %.4f m without the penalty, %.4f m with\n", without,
              with);
  EXPECT_LT(without, -0.015);
  EXPECT_GT(with, -0.001);
}

TEST(RawSurface, AFreeBoneKeepsThePersonsClearance) {
  // A wall beside the standing person's left forearm, 3 cm from it in the raw source and 1 cm
  // in the raw target (I1 = I2, so f_M is the identity): the forearm's capsule keeps it the
  // person's 3 cm from the target's wall (its capsule, 15 % of the forearm, is larger); with
  // capsules of the old fixed 5 mm margin (fraction 0) it stays 1 cm from it.
  const geo::TriMesh a = assets::make_chair({.seat_height_m = 0.45}, kTemplate).value();
  const body::Motion motion =
      assets::make_sit_down_motion({.stand_frames = 30, .descend_frames = 1, .seated_frames = 1});
  const body::Skeleton s = body::smpl_skeleton();
  body::FkState fp;
  fp.resize(22);
  body::forward_kinematics(s, motion.frames[0], &fp);
  const Vec3 elbow = fp.positions[static_cast<std::size_t>(Smpl::kLeftElbow)];
  const Vec3 wrist = fp.positions[static_cast<std::size_t>(Smpl::kLeftWrist)];
  const Vec3 pelvis = fp.positions[static_cast<std::size_t>(Smpl::kPelvis)];
  const double side = elbow.x() > pelvis.x() ? 1.0 : -1.0;  // away from the body
  const double outer = side > 0 ? std::max(elbow.x(), wrist.x()) : std::min(elbow.x(), wrist.x());
  auto wall = [&](double gap) {
    const double x0 = outer + side * gap, x1 = outer + side * 0.25;
    const Vec3 lo(std::min(x0, x1), wrist.y() - 0.05, std::min(elbow.z(), wrist.z()) - 0.1);
    const Vec3 hi(std::max(x0, x1), elbow.y() + 0.05, std::max(elbow.z(), wrist.z()) + 0.1);
    return test::merged(a, test::box_mesh(lo, hi));
  };
  const geo::TriMesh raw_a = wall(0.03), raw_b = wall(0.01);
  pre::BuildMapOptions bo;
  bo.space.floor_mode = true;
  bo.raw_source = &raw_a;
  bo.raw_target = &raw_b;
  const auto map = map::SpatialMap::create(pre::build_map(a, a, bo).value()).value();
  const geo::DistanceGrid& field = map->data().target_field;
  auto nearest = [&](RetargetOptions opt) {
    auto rt = test::smpl_retargeter(map, opt);
    body::Pose out;
    double worst = 1e9;
    for (int f = 0; f < 30; ++f) {
      EXPECT_TRUE(rt->step(motion.frames[static_cast<std::size_t>(f)], &out).ok());
      const auto& p = rt->avatar_positions();
      const Vec3& e = p[static_cast<std::size_t>(Smpl::kLeftElbow)];
      const Vec3& w = p[static_cast<std::size_t>(Smpl::kLeftWrist)];
      if (f < 20) continue;  // settled
      for (double t : {0.0, 0.25, 0.5, 0.75, 1.0})
        worst = std::min(worst, field.value(e + t * (w - e)));
    }
    return worst;
  };
  RetargetOptions fixed;
  fixed.capsule_radius_fraction = 0;
  const double with_capsules = nearest({}), with_fixed = nearest(fixed);
  std::printf("forearm to the target's wall: %.4f m with capsules, %.4f m with the fixed margin\n",
              with_capsules, with_fixed);
  EXPECT_GT(with_capsules, 0.024);
  EXPECT_LT(with_fixed, 0.013);
  EXPECT_GT(with_fixed, 0.006);
}

}  // namespace
}  // namespace hoi::retarget
