#pragma once
// Stream-protocol helpers shared by the daemon integration tests: the test room's YAML, the
// scripted sit-down as wire frames, rig and subscriber connections, waits with deadlines.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "clients/stream/stream_client.h"
#include "core/body/bvh.h"
#include "protocol/codec.h"
#include "tests/server/daemon_harness.h"

namespace hoi::test {

using hoi::v1::Envelope;
using hoi::v1::Error;
using stream::StreamClient;

inline std::string pair_yaml(bool latest_frame_wins, const std::string& extra_limits = "") {
  const TestAssets& a = test_assets();
  return "room: test\nobjects:\n  - id: local_chair\n    mesh: " + a.local_chair +
         "\npairs:\n  - id: chairs\n    map: " + a.map +
         "\n    target_object: local_chair\n    latest_frame_wins: " +
         (latest_frame_wins ? "true" : "false") + "\nlimits:\n  idle_timeout_s: 30\n" +
         extra_limits;
}

struct Motion {
  hoi::v1::SkeletonDefinition skeleton;
  std::vector<hoi::v1::SkeletonFrame> frames;
};

// The scripted sit-down, as hoi-rig sends it (float on the wire).
inline const Motion& sit_motion() {
  static Motion m = [] {
    Motion out;
    auto raw = body::read_bvh(test_assets().sit_bvh, 1.0);
    EXPECT_TRUE(raw.ok());
    auto motion = body::read_bvh(test_assets().sit_bvh, body::guess_metres_per_unit(raw->skeleton));
    EXPECT_TRUE(motion.ok());
    wire::encode_skeleton(motion->skeleton, "auto", &out.skeleton);
    for (const auto& p : motion->frames) {
      hoi::v1::SkeletonFrame f;
      wire::encode_frame(p, &f);
      out.frames.push_back(f);
    }
    return out;
  }();
  return m;
}

inline std::unique_ptr<StreamClient> connect_or_die(const std::string& address) {
  auto c = StreamClient::connect(address);
  EXPECT_TRUE(c.ok()) << c.status().to_string();
  return c.ok() ? std::move(c).value() : nullptr;
}

inline std::unique_ptr<StreamClient> rig(const Daemon& d, const std::string& performer,
                                         hoi::v1::Welcome* welcome = nullptr,
                                         const std::string& pair = "",
                                         const std::string& token = "") {
  auto c = connect_or_die(d.endpoint("ingest_tcp"));
  if (!c) return nullptr;
  hoi::v1::Hello h;
  h.set_role(hoi::v1::ROLE_RIG);
  h.set_performer(performer);
  h.set_pair_id(pair);
  h.set_auth_token(token);
  *h.mutable_skeleton() = sit_motion().skeleton;
  auto w = c->hello(h);
  EXPECT_TRUE(w.ok()) << w.status().to_string();
  if (!w.ok()) return nullptr;
  if (welcome != nullptr) *welcome = *w;
  return c;
}

inline std::unique_ptr<StreamClient> subscriber(const std::string& address,
                                                const std::vector<std::string>& filter = {},
                                                const std::string& token = "") {
  auto c = connect_or_die(address);
  if (!c) return nullptr;
  hoi::v1::Hello h;
  h.set_role(hoi::v1::ROLE_SUBSCRIBER);
  h.set_auth_token(token);
  auto w = c->hello(h);
  EXPECT_TRUE(w.ok()) << w.status().to_string();
  Envelope s;
  s.mutable_subscribe();
  for (const auto& f : filter) s.mutable_subscribe()->add_performers(f);
  EXPECT_TRUE(c->send(s).ok());
  return c;
}

inline Status send_frame(StreamClient* c, std::size_t index, std::uint64_t seq) {
  Envelope e;
  *e.mutable_frame() = sit_motion().frames[index % sit_motion().frames.size()];
  e.mutable_frame()->set_sequence(seq);
  e.mutable_frame()->set_capture_time_us(static_cast<std::int64_t>(seq));
  return c->send(e);
}

// Receives until a message satisfying `pred` or the deadline.
template <typename Pred>
inline bool receive_until(StreamClient* c, Envelope* e, Pred pred, double timeout_s = 20.0) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    auto got = c->receive(e, 0.1);
    if (!got.ok()) return false;
    if (*got && pred(*e)) return true;
  }
  return false;
}

// The next Error on a connection (or a close), within the deadline.
inline Result<Error> expect_error(StreamClient* c, double timeout_s = 10.0) {
  Envelope e;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    auto got = c->receive(&e, 0.1);
    if (!got.ok()) return got.status();
    if (*got && e.has_error()) return e.error();
  }
  return Status(StatusCode::kDeadlineExceeded, "no Error");
}

}  // namespace hoi::test
