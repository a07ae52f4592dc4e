#include "core/common/conventions.h"

#include <gtest/gtest.h>

namespace hoi {
namespace {

TEST(Conventions, UpIsPlusY) {
  EXPECT_EQ(kUpAxis, 1);
  EXPECT_EQ(kUp, Vec3(0.0, 1.0, 0.0));
  EXPECT_EQ(kUp[kUpAxis], 1.0);
  EXPECT_DOUBLE_EQ(kUp.norm(), 1.0);
}

TEST(Conventions, FloorAndTimeUnits) {
  EXPECT_EQ(kFloorHeightM, 0.0);
  EXPECT_EQ(kMicrosPerSecond, 1000000);
}

TEST(Conventions, RightHandedAxes) {
  // +X cross +Y is +Z in a right-handed frame.
  EXPECT_EQ(Vec3::UnitX().cross(kUp), Vec3::UnitZ());
}

}  // namespace
}  // namespace hoi
