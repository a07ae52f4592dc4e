// The posture model (core/retarget/posture.h) on small role trees with known answers.
#include "core/retarget/posture.h"

#include <gtest/gtest.h>

namespace hoi::retarget {
namespace {

// A leg: 0 pelvis, 1 hip, 2 knee, 3 ankle, 4 foot; and a spine: 5 spine, 6 head.
const std::vector<int> kParents{-1, 0, 1, 2, 3, 0, 5};
const std::vector<bool> kPresent(7, true);

TEST(Posture, StrengthIsOneInContactAndFallsOverTheBand) {
  const PostureModel m(kParents, kPresent, {});
  EXPECT_EQ(m.strength(0.05, 0.12), 1.0);
  EXPECT_EQ(m.strength(0.12, 0.12), 1.0);
  EXPECT_NEAR(m.strength(0.15, 0.12), 0.5, 1e-12);
  EXPECT_EQ(m.strength(0.18, 0.12), 0.0);
  EXPECT_EQ(m.strength(1.0, 0.12), 0.0);
}

TEST(Posture, FreeJointsRideWithTheNearestContact) {
  const PostureModel m(kParents, kPresent, {});
  std::vector<Vec3> person(7), near(7), target(7);
  for (int r = 0; r < 7; ++r) person[static_cast<std::size_t>(r)] = Vec3(0.0, 0.1 * r, 0.0);
  near = person;
  // The hip is in contact and moved up 0.1 m (a higher seat); f_M barely moves the head.
  near[1] += Vec3(0, 0.1, 0);
  near[6] += Vec3(0, 0.005, 0);
  std::vector<double> anchor{0, 1, 0, 0, 0, 0, 0};
  m.ride(person, near, anchor, &target);
  EXPECT_LT((target[1] - near[1]).norm(), 1e-12);  // the contact keeps its target
  for (int r : {0, 2, 5, 6}) {
    // Every free joint rides with the only contact: up 0.1 m (up to the tiny own-f_M weight).
    EXPECT_NEAR(target[static_cast<std::size_t>(r)].y() - person[static_cast<std::size_t>(r)].y(),
                0.1, 1e-6)
        << r;
  }
}

TEST(Posture, TheNearerContactDominatesByTheFalloff) {
  PostureOptions o;
  o.falloff = 8.0;
  const PostureModel m(kParents, kPresent, o);
  std::vector<Vec3> person(7, Vec3::Zero()), near(7, Vec3::Zero()), target(7);
  near[1] = Vec3(0, 0.1, 0);  // hip: 3 bones from the head (6 → 5 → 0 → 1)
  near[4] = Vec3(0, 0, 0);    // foot on the floor, unmoved: 6 bones from the head
  std::vector<double> anchor{0, 1, 0, 0, 1, 0, 0};
  m.ride(person, near, anchor, &target);
  // Head: weights 8^-3 (hip) and 8^-6 (foot) → 0.1 · 512 / 513.
  EXPECT_NEAR(target[6].y(), 0.1 * 512.0 / 513.0, 1e-6);
}

TEST(Posture, IdentityInIdentityOut) {
  const PostureModel m(kParents, kPresent, {});
  std::vector<Vec3> person(7), target(7);
  for (int r = 0; r < 7; ++r)
    person[static_cast<std::size_t>(r)] = Vec3(0.3 * r, -0.1 * r, 0.05 * r * r);
  for (const std::vector<double>& anchor :
       {std::vector<double>(7, 0.0), std::vector<double>{0, 1, 0.5, 1, 1, 0, 0}}) {
    m.ride(person, person, anchor, &target);
    for (int r = 0; r < 7; ++r)
      EXPECT_LT((target[static_cast<std::size_t>(r)] - person[static_cast<std::size_t>(r)]).norm(),
                1e-15);
  }
}

TEST(Posture, NoContactFallsBackToTheJointsOwnMap) {
  const PostureModel m(kParents, kPresent, {});
  std::vector<Vec3> person(7, Vec3::Zero()), near(7), target(7);
  for (int r = 0; r < 7; ++r) near[static_cast<std::size_t>(r)] = Vec3(0.01 * r, 0, 0);
  m.ride(person, near, std::vector<double>(7, 0.0), &target);
  for (int r = 0; r < 7; ++r)
    EXPECT_LT((target[static_cast<std::size_t>(r)] - near[static_cast<std::size_t>(r)]).norm(),
              1e-12);
}

TEST(Posture, ALegFromSeatToFloorIsABridge) {
  const PostureModel m(kParents, kPresent, {});
  std::vector<double> anchor(7), dw(7);
  // Hip on the seat (object), knee near the seat's edge (object), ankle and foot on the floor.
  const std::vector<double> strength{1, 1, 1, 1, 1, 0, 0};
  const std::vector<std::uint8_t> kind{1, 1, 1, 2, 2, 0, 0};
  m.bridges(strength, kind, &anchor, &dw);
  EXPECT_EQ(anchor[2], 0.0);  // the knee is where the leg puts it
  EXPECT_EQ(anchor[1], 1.0);  // the hips stay on the seat (pelvis → ankle is 3 bones: no bridge)
  EXPECT_EQ(anchor[0], 1.0);
  EXPECT_EQ(anchor[3], 1.0);  // the floor keeps its contacts
  EXPECT_EQ(anchor[4], 1.0);
  EXPECT_NEAR(dw[2], 0.1, 1e-12);  // thigh and shank: Ed at the bridge weight
  EXPECT_NEAR(dw[3], 0.1, 1e-12);
  EXPECT_EQ(dw[5], 1.0);  // the spine keeps the person's directions
  EXPECT_EQ(dw[6], 1.0);
  EXPECT_EQ(dw[1], 1.0);  // pelvis → hip: both on the seat
}

TEST(Posture, AKneeOnTheSeatAboveAFootOnTheFloorYields) {
  const PostureModel m(kParents, kPresent, {});
  std::vector<double> anchor(7), dw(7);
  const std::vector<double> strength{0, 0, 0.8, 1, 0, 0, 0};
  const std::vector<std::uint8_t> kind{0, 0, 1, 2, 0, 0, 0};
  m.bridges(strength, kind, &anchor, &dw);
  // Softly, by the bridge's strength min(0.8, 1): the knee keeps 0.8 · (1 − 0.8) of its anchor.
  EXPECT_NEAR(anchor[2], 0.16, 1e-12);
  EXPECT_EQ(anchor[3], 1.0);
  EXPECT_NEAR(dw[3], 1.0 - 0.8 * 0.9, 1e-12);
  // Fully in contact: the knee is no anchor at all.
  m.bridges({0, 0, 1, 1, 0, 0, 0}, kind, &anchor, &dw);
  EXPECT_EQ(anchor[2], 0.0);
  EXPECT_NEAR(dw[3], 0.1, 1e-12);
}

TEST(Posture, ChainsOnOneSurfaceAreNoBridges) {
  const PostureModel m(kParents, kPresent, {});
  std::vector<double> anchor(7), dw(7);
  const std::vector<double> strength{1, 1, 1, 0, 0, 1, 0};
  const std::vector<std::uint8_t> kind{1, 1, 1, 0, 0, 1, 0};
  m.bridges(strength, kind, &anchor, &dw);
  for (int r = 0; r < 7; ++r) {
    EXPECT_EQ(anchor[static_cast<std::size_t>(r)], strength[static_cast<std::size_t>(r)]);
    EXPECT_EQ(dw[static_cast<std::size_t>(r)], 1.0);
  }
}

TEST(Posture, DisabledPassesTheTargetsThrough) {
  PostureOptions o;
  o.enabled = false;
  const PostureModel m(kParents, kPresent, o);
  std::vector<Vec3> person(7, Vec3::Zero()), near(7, Vec3(0, 0.2, 0)), target(7);
  m.ride(person, near, std::vector<double>(7, 1.0), &target);
  for (const Vec3& t : target) EXPECT_EQ(t, Vec3(0, 0.2, 0));
}

TEST(Posture, OptionsAreValidated) {
  PostureOptions o;
  EXPECT_TRUE(o.validate().ok());
  o.falloff = 0.5;
  EXPECT_FALSE(o.validate().ok());
  o = {};
  o.band_m = -1;
  EXPECT_FALSE(o.validate().ok());
  o = {};
  o.bridge_direction_weight = 2;
  EXPECT_FALSE(o.validate().ok());
}

}  // namespace
}  // namespace hoi::retarget
