// Fuzz target: the UDP ingest path (server/listeners.cpp handle_datagram) on a real room with
// one performer on a real (hand-built) map: datagrams of any bytes, and — when the first byte
// is odd — decodable envelopes given the performer's live session token, so mutated frames
// reach frame validation and the solver on the worker pool. Nothing may crash.
#include <google/protobuf/arena.h>
#include <google/protobuf/stubs/logging.h>
#include <unistd.h>

#include <boost/asio/thread_pool.hpp>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "core/body/joint_map.h"
#include "core/map/map_file.h"
#include "protocol/codec.h"
#include "server/listeners.h"
#include "tests/core/map/test_maps.h"
#include "tests/fuzz/fuzz_driver.h"

namespace {

struct World {
  hoi::srv::RoomConfig config;
  std::unique_ptr<hoi::srv::LiveConfig> live;
  hoi::srv::Counters counters;
  boost::asio::thread_pool workers{1};
  std::unique_ptr<hoi::srv::Room> room;
  hoi::srv::ServerContext ctx;
  google::protobuf::Arena arena;
  std::string token;
  World() {
    google::protobuf::SetLogHandler(nullptr);
    const std::string dir = hoi_fuzz_temp_dir("udp");
    hoi::srv::PairConfig pc;
    pc.id = "p";
    pc.map = dir + "/grid.hoimap";
    if (!hoi::map::write_map_file(
             pc.map, hoi::test::make_test_map(hoi::test::floor_preserving_affine(),
                                              hoi::test::floor_preserving_shift(), true))
             .ok()) {
      std::abort();
    }
    config.pairs.push_back(pc);
    config.limits.max_frame_rate_hz = 0;
    live = std::make_unique<hoi::srv::LiveConfig>(config);
    room = std::make_unique<hoi::srv::Room>(live.get(), &counters, &workers);
    if (room->load_pairs() != 1) std::abort();
    ctx.config = live.get();
    ctx.room = room.get();
    ctx.counters = &counters;
    bool resumed = false;
    auto performer = room->attach_rig("fuzz", hoi::body::smpl_skeleton(), "smpl", "p", 1, &resumed);
    if (!performer.ok()) std::abort();
    const hoi::srv::SessionToken t = room->issue_token(*performer);
    token.assign(reinterpret_cast<const char*>(t.data()), t.size());
  }
};

World& world() {
  static World* w = new World();  // outlives every input; never torn down mid-run
  return *w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  World& w = world();
  std::string datagram(reinterpret_cast<const char*>(data) + 1, size - 1);
  if ((data[0] & 1) != 0) {
    hoi::v1::Envelope e;
    if (e.ParseFromString(datagram)) {
      e.set_session_token(w.token);
      datagram = e.SerializeAsString();
    }
  }
  hoi::srv::handle_datagram(&w.ctx, &w.arena, datagram.data(), datagram.size());
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  const hoi::body::Skeleton s = hoi::body::smpl_skeleton();
  hoi::body::Pose pose = hoi::body::Pose::rest(s);
  std::vector<std::string> out;
  for (int i = 0; i < 3; ++i) {
    pose.root_position = hoi::Vec3(0.1 * i, 0.9, 0.0);
    hoi::v1::Envelope e;
    hoi::wire::encode_frame(pose, e.mutable_frame());
    e.mutable_frame()->set_sequence(static_cast<std::uint64_t>(i) + 1);
    out.push_back("\1" + e.SerializeAsString());
  }
  // The compact form big skeletons use over UDP: the same frames with packed_rotations.
  for (int i = 0; i < 2; ++i) {
    pose.root_position = hoi::Vec3(0.0, 0.9, 0.1 * i);
    hoi::v1::Envelope e;
    hoi::wire::encode_frame(pose, e.mutable_frame());
    e.mutable_frame()->set_sequence(static_cast<std::uint64_t>(i) + 10);
    if (!hoi::wire::pack_frame_rotations(e.mutable_frame())) std::abort();
    out.push_back("\1" + e.SerializeAsString());
  }
  out.push_back(std::string("\0", 1) + "garbage datagram");
  return out;
}
