#include "server/message.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "tests/core/allocation_counter.h"

namespace hoi::srv {
namespace {

hoi::v1::Envelope pose_envelope(std::uint64_t seq) {
  hoi::v1::Envelope e;
  hoi::v1::AvatarPose* p = e.mutable_pose();
  p->set_source_sequence(seq);
  for (int k = 0; k < 22 * 3; ++k)
    p->add_joint_positions_m(static_cast<float>(k) * 0.01f + static_cast<float>(seq));
  return e;
}

TEST(OutMessage, FramesTheEnvelopeWithItsSizePrefix) {
  const hoi::v1::Envelope e = pose_envelope(7);
  const OutMessagePtr m = make_message(e, true, true);
  EXPECT_TRUE(m->droppable);
  EXPECT_TRUE(m->is_pose);
  hoi::v1::Envelope back;
  ASSERT_TRUE(back.ParseFromArray(m->envelope().data(), static_cast<int>(m->envelope().size())));
  EXPECT_EQ(back.pose().source_sequence(), 7u);
  EXPECT_EQ(m->framed().size(), m->prefix + e.ByteSizeLong());
  // 272 bytes: a two-byte varint prefix.
  ASSERT_EQ(e.ByteSizeLong(), 272u);
  ASSERT_EQ(m->prefix, 2u);
  const auto b0 = static_cast<unsigned char>(m->bytes[0]),
             b1 = static_cast<unsigned char>(m->bytes[1]);
  EXPECT_EQ((b0 & 0x7f) | (static_cast<std::size_t>(b1) << 7), e.ByteSizeLong());
}

TEST(OutMessage, ARecycledMessageCarriesOnlyItsNewContent) {
  // A long message, released, then a short one: the recycled buffer must not keep the tail.
  hoi::v1::Envelope big = pose_envelope(1);
  for (int k = 0; k < 500; ++k) big.mutable_pose()->add_joint_positions_m(1.0f);
  { const OutMessagePtr m = make_message(big, false, false); }
  const hoi::v1::Envelope small = pose_envelope(2);
  const OutMessagePtr m = make_message(small, true, true);
  EXPECT_EQ(m->envelope(), small.SerializeAsString());
  EXPECT_TRUE(m->droppable);
  // Two live messages never share a buffer.
  const OutMessagePtr n = make_message(pose_envelope(3), true, true);
  EXPECT_NE(m.get(), n.get());
  EXPECT_EQ(m->envelope(), small.SerializeAsString());
}

TEST(OutMessage, PublishingPosesAllocatesNothingOnceThePoolIsWarm) {
  // A performer publishing to 8 subscriber queues that each hold up to 4 poses: after a warm-up
  // that puts as many messages in flight, making and releasing poses allocates nothing (the
  // protobuf Envelope is reused as Performer does; the queues keep their capacity).
  hoi::v1::Envelope e = pose_envelope(0);
  std::vector<std::vector<OutMessagePtr>> queues(8);
  for (auto& q : queues) q.reserve(8);
  auto publish = [&](std::uint64_t seq) {
    e.mutable_pose()->set_source_sequence(seq);
    const OutMessagePtr m = make_message(e, true, true);
    for (auto& q : queues) {
      if (q.size() == 4) q.erase(q.begin());
      q.push_back(m);
    }
  };
  for (std::uint64_t s = 0; s < 64; ++s) publish(s);
  const std::size_t allocated_before = message_pool_stats().allocated;
  long allocations = 0;
  {
    test::AllocationCounter counter;
    for (std::uint64_t s = 64; s < 2064; ++s) publish(s);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(message_pool_stats().allocated, allocated_before);
  // What the queues hold is the last four poses, intact.
  for (const auto& q : queues) {
    ASSERT_EQ(q.size(), 4u);
    for (std::size_t i = 0; i < q.size(); ++i) {
      hoi::v1::Envelope back;
      ASSERT_TRUE(
          back.ParseFromArray(q[i]->envelope().data(), static_cast<int>(q[i]->envelope().size())));
      EXPECT_EQ(back.pose().source_sequence(), 2060u + i);
    }
  }
}

TEST(OutMessage, MessagesCrossThreadsAndComeBackIntact) {
  // Producers make messages, consumers check and drop them on other threads (the daemon's
  // workers and connection strands): every message read is the one made.
  constexpr int kPerProducer = 2000;
  std::vector<OutMessagePtr> slots(4 * kPerProducer);
  std::vector<std::thread> producers;
  for (int t = 0; t < 4; ++t) {
    producers.emplace_back([t, &slots] {
      for (int i = 0; i < kPerProducer; ++i) {
        slots[static_cast<std::size_t>(t * kPerProducer + i)] = make_message(
            pose_envelope(static_cast<std::uint64_t>(t * kPerProducer + i)), true, true);
      }
    });
  }
  for (auto& p : producers) p.join();
  std::vector<std::thread> consumers;
  std::atomic<int> bad{0};
  for (int t = 0; t < 4; ++t) {
    consumers.emplace_back([t, &slots, &bad] {
      for (int i = t; i < 4 * kPerProducer; i += 4) {
        hoi::v1::Envelope back;
        const OutMessagePtr m = std::move(slots[static_cast<std::size_t>(i)]);
        if (!back.ParseFromArray(m->envelope().data(), static_cast<int>(m->envelope().size())) ||
            back.pose().source_sequence() != static_cast<std::uint64_t>(i)) {
          bad.fetch_add(1);
        }
        // Reuse right away, on this thread, while others still release theirs.
        const OutMessagePtr again =
            make_message(pose_envelope(static_cast<std::uint64_t>(i) + 1), true, true);
        if (again->envelope() !=
            pose_envelope(static_cast<std::uint64_t>(i) + 1).SerializeAsString())
          bad.fetch_add(1);
      }
    });
  }
  for (auto& c : consumers) c.join();
  EXPECT_EQ(bad.load(), 0);
}

}  // namespace
}  // namespace hoi::srv
