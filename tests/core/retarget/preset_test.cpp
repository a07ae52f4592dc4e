// The preset table: every name the daemon and hoi-retarget accept, what each sets, and the
// refusal that names them.
#include "core/retarget/preset.h"

#include <gtest/gtest.h>

namespace hoi::retarget {
namespace {

TEST(Preset, TableSetsWeightsAndTheFloorRule) {
  EXPECT_EQ(preset_names(), "chair, bike, hand-glass");
  RetargetOptions o;
  ASSERT_TRUE(apply_preset("bike", &o).ok());
  EXPECT_DOUBLE_EQ(o.weights.position, kBikeWeights.position);
  EXPECT_DOUBLE_EQ(o.weights.balance, kBikeWeights.balance);
  EXPECT_TRUE(o.floor_contacts);
  // A hand on a glass: the floor is neither contact nor support.
  ASSERT_TRUE(apply_preset("hand-glass", &o).ok());
  EXPECT_DOUBLE_EQ(o.weights.position, kHandGlassWeights.position);
  EXPECT_DOUBLE_EQ(o.weights.balance, 0.0);
  EXPECT_FALSE(o.floor_contacts);
  ASSERT_TRUE(apply_preset("chair", &o).ok());
  EXPECT_TRUE(o.floor_contacts);
  EXPECT_DOUBLE_EQ(o.weights.balance, kChairWeights.balance);
}

TEST(Preset, UnknownNamesAreRefusedWithTheKnownOnes) {
  for (const char* bad : {"", "Chair", "boat", "hand_glass"}) {
    RetargetOptions o;
    const Status s = apply_preset(bad, &o);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.message().find("chair, bike, hand-glass"), std::string::npos) << s.message();
    EXPECT_FALSE(find_preset(bad).ok());
  }
}

TEST(RetargetOptionsValidation, BadSolverPostureAndPenetrationSettingsAreRefused) {
  EXPECT_TRUE(RetargetOptions{}.validate().ok());
  auto refused = [](auto edit) {
    RetargetOptions o;
    edit(o);
    return !o.validate().ok();
  };
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.lm.initial_damping = 0; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.lm.max_attempts = 0; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.lm.step_tolerance = -1; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.lm.min_diagonal = 2, o.lm.max_diagonal = 1; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.penetration_weight = -1; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.penetration_radius_m = 0.5; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.capsule_radius_fraction = -0.1; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.capsule_radius_max_m = 1.0; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.posture.falloff = 0; }));
  EXPECT_TRUE(refused([](RetargetOptions& o) { o.posture.bridge_direction_weight = 1.5; }));
}

}  // namespace
}  // namespace hoi::retarget
