#pragma once
/// \file
/// HOI_KNOWN_BUG("..."): skips a test that documents a library bug which is not fixed yet, so
/// the suite stays green. Run with HOI_RUN_KNOWN_BUGS=1 in the environment to see them fail.

#include <gtest/gtest.h>

#include <cstdlib>

namespace hoi::test {
// The tests never call setenv, so this getenv cannot race with one.
inline bool run_known_bugs() {
  return std::getenv("HOI_RUN_KNOWN_BUGS") != nullptr;  // NOLINT(concurrency-mt-unsafe)
}
}  // namespace hoi::test

#define HOI_KNOWN_BUG(message)         \
  if (::hoi::test::run_known_bugs()) { \
  } else                               \
    GTEST_SKIP() << "BUG: " << (message)
