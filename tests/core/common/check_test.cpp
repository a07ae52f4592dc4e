#include "core/common/check.h"

#include <gtest/gtest.h>

namespace hoi {
namespace {

TEST(Check, PassingChecksDoNothing) {
  int evaluations = 0;
  HOI_CHECK(++evaluations == 1);
  HOI_CHECK_MSG(++evaluations == 2, "never printed");
  EXPECT_EQ(evaluations, 2);  // the condition is evaluated exactly once
}

TEST(CheckDeathTest, FailingCheckAbortsWithConditionAndLocation) {
  const int two = 2;
  EXPECT_DEATH(HOI_CHECK(two + two == 5),
               "HOI_CHECK failed at .*check_test\\.cpp:[0-9]+: two \\+ two == 5");
}

TEST(CheckDeathTest, FailingCheckMsgPrintsMessage) {
  const bool ready = false;
  EXPECT_DEATH(HOI_CHECK_MSG(ready, "the locator was not built"),
               "ready the locator was not built");
}

TEST(CheckDeathTest, AbortsRatherThanExits) {
  EXPECT_EXIT(HOI_CHECK(false), ::testing::KilledBySignal(SIGABRT), "HOI_CHECK failed");
}

}  // namespace
}  // namespace hoi
