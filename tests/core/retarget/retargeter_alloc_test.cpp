// No heap allocation on the per-frame path (STYLE rule 10): counts calls to operator new
// around Retargeter::step after the first frames.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "tests/core/retarget/retarget_fixtures.h"

// Replacement allocation functions pair malloc with free by design.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace hoi::retarget {
namespace {

TEST(RetargeterAllocations, NonePerFrameOnAChairPair) {
  auto rt = test::smpl_retargeter(test::chair_map(0.45, 0.38));
  const body::Motion motion = assets::make_sit_down_motion();
  body::Pose out = motion.frames[0];
  FrameStats stats;
  ASSERT_TRUE(rt->step(motion.frames[0], &out, &stats).ok());
  ASSERT_TRUE(rt->step(motion.frames[1], &out, &stats).ok());
  long total = 0;
  for (std::size_t f = 2; f < motion.frames.size(); ++f) {
    g_allocations = 0;
    g_counting = true;
    const Status s = rt->step(motion.frames[f], &out, &stats);
    g_counting = false;
    ASSERT_TRUE(s.ok());
    total += g_allocations.load();
    EXPECT_EQ(g_allocations.load(), 0) << "frame " << f;
  }
  EXPECT_EQ(total, 0);
}

}  // namespace
}  // namespace hoi::retarget
