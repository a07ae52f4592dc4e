// Balance (Eq. 7, the paper's Fig. 6 situation): a balanced person whose mapped pose would
// topple gets a balanced avatar.
#include "core/retarget/balance.h"

#include <gtest/gtest.h>

#include <limits>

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
    // The retargeter's own verdict is on the avatar's polygon (balance.h), with or without Eb.
    EXPECT_EQ(stats.avatar_balanced, sd <= 1e-3) << "CoM " << sd << " m outside";
    if (sd <= 0.005) ++r.balanced_avatar;
    r.worst_outside_m = std::max(r.worst_outside_m, sd);
  }
  return r;
}

TEST(SupportPolygon, KnownAnswers) {
  SupportPolygon poly;
  poly.reserve(8);
  EXPECT_TRUE(poly.empty());
  EXPECT_EQ(poly.signed_distance(Vec3::Zero()), std::numeric_limits<double>::infinity());
  // A 1 m square on the ground from four contacts at different heights (only x, z count),
  // plus one inside it that the hull drops.
  for (const Vec3& p :
       {Vec3(0, 0, 0), Vec3(1, 0.4, 0), Vec3(1, 0, 1), Vec3(0, 0.9, 1), Vec3(0.5, 0.2, 0.5)}) {
    poly.add(p);
  }
  poly.build();
  EXPECT_EQ(poly.hull().size(), 4u);
  EXPECT_NEAR(poly.signed_distance(Vec3(0.5, 3.0, 0.5)), -0.5, 1e-12);
  EXPECT_NEAR(poly.signed_distance(Vec3(0.5, 0.0, 0.1)), -0.1, 1e-12);
  EXPECT_NEAR(poly.signed_distance(Vec3(1.3, 0.0, 0.5)), 0.3, 1e-12);
  EXPECT_NEAR(poly.signed_distance(Vec3(-0.3, 0.0, -0.4)), 0.5, 1e-12);  // nearest a corner
  EXPECT_TRUE(poly.supports(Vec3(0.9, 0, 0.9)));
  EXPECT_FALSE(poly.supports(Vec3(1.002, 0, 0.5)));
  EXPECT_TRUE(poly.supports(Vec3(1.002, 0, 0.5), 0.003));
  // Two contacts: a segment, on which the CoM is supported and beside which it is not.
  poly.clear();
  poly.add(Vec3(0, 0, 0));
  poly.add(Vec3(1, 0, 0));
  poly.build();
  EXPECT_NEAR(poly.signed_distance(Vec3(0.5, 1, 0)), 0.0, 1e-12);
  EXPECT_NEAR(poly.signed_distance(Vec3(0.5, 1, 0.2)), 0.2, 1e-12);
  poly.clear();
  EXPECT_TRUE(poly.empty());
  EXPECT_TRUE(poly.hull().empty());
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
