// Balance (Eq. 7, the paper's Fig. 6 situation): a balanced person whose mapped pose would
// topple gets a balanced avatar.
#include <gtest/gtest.h>

#include "core/body/mass_model.h"
#include "core/geometry/polygon_2d.h"
#include "tests/core/retarget/retarget_fixtures.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::retarget {
namespace {

struct BalanceRun {
  int balanced_source = 0;
  int balanced_avatar = 0;
  double worst_outside_m = 0;  // largest distance of the avatar's CoM outside its support
};

BalanceRun run(const std::shared_ptr<const map::SpatialMap>& map, const body::Motion& motion,
               double balance_weight, bool posture = true) {
  RetargetOptions opt;
  opt.weights.balance = balance_weight;
  opt.posture.enabled = posture;
  auto rt = test::smpl_retargeter(map, opt);
  BalanceRun r;
  body::Pose out;
  for (const body::Pose& p : motion.frames) {
    FrameStats stats;
    EXPECT_TRUE(rt->step(p, &out, &stats).ok());
    if (!stats.person_balanced) continue;
    ++r.balanced_source;
    // Judge the avatar independently: CoM against the hull of its mapped contact targets.
    std::vector<Eigen::Vector2d> pts, hull;
    for (int k = 0; k < body::kSmplJoints; ++k) {
      if ((stats.contacts >> k) & 1u)
        pts.emplace_back(rt->targets()[static_cast<std::size_t>(k)].x(),
                         rt->targets()[static_cast<std::size_t>(k)].z());
    }
    hull.reserve(pts.size() + 1);
    geo::convex_hull_2d(&pts, &hull);
    const Vec3 c = body::center_of_mass(rt->mass_model(), rt->avatar_positions());
    const double sd = geo::signed_distance_to_convex(hull, Eigen::Vector2d(c.x(), c.z()));
    if (sd <= 0.005) ++r.balanced_avatar;
    r.worst_outside_m = std::max(r.worst_outside_m, sd);
  }
  return r;
}

// A tall pillar standing on the floor, and a copy sheared sideways (x' = x + 0.4 y): the space
// beside it leans with it, so the mapped upper body of a person standing next to the pillar
// drifts sideways off their feet while the feet stay put.
std::shared_ptr<const map::SpatialMap> leaning_pillar_map() {
  const geo::TriMesh pillar =
      test::subdivided_box(Vec3(-0.15, 0.0, -0.15), Vec3(0.15, 1.4, 0.15), 4);
  geo::TriMesh leaning = pillar;
  for (Vec3& p : leaning.positions) p.x() += 0.4 * p.y();
  pre::BuildMapOptions opt;
  opt.space.floor_mode = true;
  opt.space.outer_radius_m = 2.5;
  return map::SpatialMap::create(pre::build_map(pillar, leaning, opt).value()).value();
}

TEST(Balance, APersonBesideALeaningPillarStaysOnTheirFeet) {
  const auto map = leaning_pillar_map();
  // The person stands (the sit-down motion's standing frames) 0.2 m in front of the pillar.
  const body::Motion sit =
      assets::make_sit_down_motion({.stand_frames = 40, .descend_frames = 1, .seated_frames = 1});
  body::Motion motion = sit;
  motion.frames.resize(40);
  // Eb alone (the posture off: every joint follows its own f_M image, as in the paper).
  const BalanceRun off = run(map, motion, 0.0, false);
  const BalanceRun on = run(map, motion, kChairWeights.balance, false);
  std::printf(
      "balanced source frames %d: avatar balanced %d without Eb (worst %.3f m outside), %d with "
      "(worst %.3f m)\n",
      off.balanced_source, off.balanced_avatar, off.worst_outside_m, on.balanced_avatar,
      on.worst_outside_m);
  ASSERT_EQ(on.balanced_source, 40);
  // Without Eb the mapped pose topples; with it every frame is balanced.
  EXPECT_LT(off.balanced_avatar, off.balanced_source / 2);
  EXPECT_GT(off.worst_outside_m, 0.03);
  EXPECT_EQ(on.balanced_avatar, on.balanced_source);
  // With the posture the upper body rides with the feet on the floor: balanced without Eb.
  const BalanceRun ride = run(map, motion, 0.0, true);
  std::printf("with the posture and without Eb: %d balanced (worst %.3f m outside)\n",
              ride.balanced_avatar, ride.worst_outside_m);
  EXPECT_EQ(ride.balanced_avatar, ride.balanced_source);
}

}  // namespace
}  // namespace hoi::retarget
