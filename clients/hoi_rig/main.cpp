// hoi-rig: replays a motion into hoi-serverd as a capture rig does.
//   hoi-rig --server HOST:PORT --motion file.bvh --performer NAME [--joint-map cmu] [--udp]
//           [--rate HZ] [--loop] [--performers N] [--duration S] [--token T] [--pair ID]
// Each frame is stamped with the steady clock when it is sent (its capture time), so a
// subscriber on the same host measures end-to-end latency. --performers N runs N
// independent streams (NAME-0 … NAME-N-1), one thread each, for load.
#include <CLI/CLI.hpp>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "clients/stream/stream_client.h"
#include "core/body/bvh.h"
#include "core/body/object_track.h"
#include "protocol/codec.h"
#include "protocol/host_port.h"
#include "protocol/recording.h"

namespace {

using hoi::Status;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Source {
  hoi::v1::SkeletonDefinition skeleton;  // metres
  std::vector<hoi::v1::SkeletonFrame> frames;
  double frame_time_s = 1.0 / 60.0;
};

hoi::Result<Source> load(const std::string& path, double scale, const std::string& joint_map) {
  Source src;
  if (path.size() >= 7 && path.substr(path.size() - 7) == ".hoirec") {
    HOI_ASSIGN_OR_RETURN(auto envelopes, hoi::wire::read_recording(path));
    HOI_ASSIGN_OR_RETURN(auto rec, hoi::wire::recorded_motion(envelopes, ""));
    src.skeleton = rec.skeleton;
    src.frames = std::move(rec.frames);
    src.frame_time_s = rec.frame_time_s;
    if (!joint_map.empty()) src.skeleton.set_joint_map(joint_map);
    return src;
  }
  double mpu = scale;
  if (mpu <= 0) {
    HOI_ASSIGN_OR_RETURN(auto raw, hoi::body::read_bvh(path, 1.0));
    mpu = hoi::body::guess_metres_per_unit(raw.skeleton);
  }
  HOI_ASSIGN_OR_RETURN(auto motion, hoi::body::read_bvh(path, mpu));
  hoi::wire::encode_skeleton(motion.skeleton, joint_map.empty() ? "auto" : joint_map,
                             &src.skeleton);
  for (const auto& pose : motion.frames) {
    hoi::v1::SkeletonFrame f;
    hoi::wire::encode_frame(pose, &f);
    src.frames.push_back(std::move(f));
  }
  if (motion.frame_time_s > 0) src.frame_time_s = motion.frame_time_s;
  return src;
}

struct Args {
  std::string server, performer, token, pair, record, tls_ca;
  bool udp = false, loop = false;
  double rate = 0, duration = 0;
};

struct Result {
  std::uint64_t sent = 0, errors = 0, packed = 0;
  bool failed = false;
};

void run_performer(const Args& a, const Source& src, const std::string& name, Result* out) {
  auto client = hoi::stream::StreamClient::connect(a.server, 5.0, a.tls_ca);
  if (!client.ok()) {
    std::fprintf(stderr, "hoi-rig %s: %s\n", name.c_str(), client.status().message().c_str());
    out->failed = true;
    return;
  }
  hoi::v1::Hello hello;
  hello.set_role(hoi::v1::ROLE_RIG);
  hello.set_performer(name);
  hello.set_auth_token(a.token);
  hello.set_pair_id(a.pair);
  hello.set_client_name("hoi-rig 0.1");
  *hello.mutable_skeleton() = src.skeleton;
  auto welcome = (*client)->hello(hello);
  if (!welcome.ok()) {
    std::fprintf(stderr, "hoi-rig %s: %s\n", name.c_str(), welcome.status().message().c_str());
    out->failed = true;
    return;
  }
  // UDP goes to the same host as the TCP control connection.
  boost::asio::io_context io;
  boost::asio::ip::udp::socket udp(io);
  boost::asio::ip::udp::endpoint udp_to;
  if (a.udp) {
    if (welcome->udp_port() == 0) {
      std::fprintf(stderr, "hoi-rig %s: the daemon has no UDP ingest\n", name.c_str());
      out->failed = true;
      return;
    }
    // The daemon answered on a.server, so it parses; a tls:// or ws:// address has no UDP.
    const auto hp = hoi::wire::parse_host_port(a.server, hoi::wire::PortZero::kRefused);
    const std::string host = hp.ok() ? hp->host : "127.0.0.1";
    boost::system::error_code ec;
    udp_to = boost::asio::ip::udp::endpoint(
        boost::asio::ip::make_address(host == "localhost" ? "127.0.0.1" : host, ec),
        static_cast<std::uint16_t>(welcome->udp_port()));
    udp.open(udp_to.protocol(), ec);
    if (ec) {
      std::fprintf(stderr, "hoi-rig %s: UDP: %s\n", name.c_str(), ec.message().c_str());
      out->failed = true;
      return;
    }
  }
  const double period_s = a.rate > 0 ? 1.0 / a.rate : src.frame_time_s;
  const auto period = std::chrono::microseconds(static_cast<long>(period_s * 1e6));
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  auto last_heartbeat = start;
  hoi::v1::Envelope env, reply;
  std::string datagram;
  // --record: what this stream sends, as a rig recording (one file per performer).
  hoi::wire::RecordingWriter recording;
  if (!a.record.empty()) {
    const std::string path = a.record + (name == a.performer ? "" : "." + name);
    if (Status s = recording.open(path); !s.ok()) {
      std::fprintf(stderr, "hoi-rig %s: %s\n", name.c_str(), s.message().c_str());
      out->failed = true;
      return;
    }
    hoi::v1::Envelope h;
    *h.mutable_hello() = hello;
    (void)recording.write(h);
  }
  std::uint64_t seq = 0;
  for (std::size_t i = 0;; ++i) {
    if (i >= src.frames.size()) {
      if (!a.loop) break;
      i = 0;
    }
    const auto now = std::chrono::steady_clock::now();
    if (a.duration > 0 &&
        now - start >= std::chrono::microseconds(static_cast<long>(a.duration * 1e6)))
      break;
    std::this_thread::sleep_until(next);
    next += period;
    hoi::v1::SkeletonFrame* f = env.mutable_frame();
    *f = src.frames[i];
    f->set_sequence(++seq);
    f->set_capture_time_us(now_us());
    if (a.udp) {
      env.set_session_token(welcome->session_token());
      datagram.clear();
      env.SerializeToString(&datagram);
      if (datagram.size() > hoi::wire::kMaxDatagramBytes) {
        // Too big as floats: the rotations packed in 6 bytes a joint (stream.proto).
        hoi::wire::pack_frame_rotations(f);
        datagram.clear();
        env.SerializeToString(&datagram);
        ++out->packed;
        if (datagram.size() > hoi::wire::kMaxDatagramBytes) {
          std::fprintf(
              stderr,
              "hoi-rig %s: a frame of this skeleton (%d joints) is %zu bytes over UDP even "
              "with packed rotations, above the %zu-byte datagram limit; nothing more is "
              "sent: send over TCP (without --udp)\n",
              name.c_str(), src.skeleton.names_size(), datagram.size(),
              hoi::wire::kMaxDatagramBytes);
          out->failed = true;
          return;
        }
      }
      boost::system::error_code ec;
      udp.send_to(boost::asio::buffer(datagram), udp_to, 0, ec);
      if (ec) ++out->errors;
      if (std::chrono::steady_clock::now() - last_heartbeat > std::chrono::seconds(1)) {
        hoi::v1::Envelope hb;
        hb.mutable_heartbeat()->set_time_us(now_us());
        (void)(*client)->send(hb);
        last_heartbeat = std::chrono::steady_clock::now();
      }
    } else if (Status s = (*client)->send(env); !s.ok()) {
      std::fprintf(stderr, "hoi-rig %s: %s\n", name.c_str(), s.message().c_str());
      out->failed = true;
      return;
    }
    ++out->sent;
    if (!a.record.empty()) {
      hoi::v1::Envelope rec;
      *rec.mutable_frame() = *f;
      (void)recording.write(rec);
    }
    // Read what the daemon says (Errors, heartbeat echoes) without waiting.
    for (;;) {
      auto got = (*client)->receive(&reply, 0.0);
      if (!got.ok()) {
        std::fprintf(stderr, "hoi-rig %s: %s\n", name.c_str(), got.status().message().c_str());
        out->failed = true;
        return;
      }
      if (!*got) break;
      if (reply.has_error()) {
        ++out->errors;
        if (out->errors <= 5)
          std::fprintf(stderr, "hoi-rig %s: daemon: %s\n", name.c_str(),
                       reply.error().message().c_str());
        if (reply.error().fatal()) {
          out->failed = true;
          return;
        }
      }
    }
  }
  (*client)->close_gracefully();
  if (Status s = recording.close(); !s.ok()) {
    std::fprintf(stderr, "hoi-rig %s: %s\n", name.c_str(), s.message().c_str());
    out->failed = true;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hoi-rig: replay a motion into hoi-serverd as a capture rig"};
  Args a;
  std::string motion, joint_map;
  double scale = 0;
  int performers = 1;
  app.add_option("--server", a.server,
                 "The daemon's ingest TCP endpoint HOST:PORT (tls://HOST:PORT with TLS)")
      ->required();
  app.add_option("--motion", motion, "BVH file, or a .hoirec recording (rig or subscriber)")
      ->required();
  app.add_option("--performer", a.performer, "Performer name")->default_val("performer");
  app.add_option("--joint-map", joint_map,
                 "Joint table: auto|cmu|mixamo|unity|cc|asf|smpl (default auto)");
  app.add_option("--scale", scale, "Metres per BVH unit (default: guessed)");
  app.add_flag("--udp", a.udp, "Send frames over UDP (the TCP connection stays for control)");
  app.add_option("--rate", a.rate, "Frames per second (default: the motion's)");
  app.add_flag("--loop", a.loop, "Loop the motion");
  app.add_option("--performers", performers, "Independent streams NAME-0..NAME-(N-1)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--duration", a.duration, "Stop after this many seconds");
  app.add_option("--token", a.token, "Room token for rigs");
  app.add_option(
      "--tls-ca", a.tls_ca,
      "With tls://HOST:PORT: CA certificate to verify the daemon (default $HOI_TLS_CA, system)");
  app.add_option("--pair", a.pair, "Object pair id (default: the room's assignment)");
  std::string object_poses;
  app.add_option("--object-poses", object_poses,
                 "CSV of the source object's pose per motion frame (FRAME,X,Y,Z,QX,QY,QZ,QW: a "
                 "lifted glass), sent with each frame; the target object moves with it");
  app.add_option("--record", a.record,
                 "Record the frames sent (.hoirec; NAME-i suffixes with --performers)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  auto src = load(motion, scale, joint_map);
  if (!src.ok()) {
    std::fprintf(stderr, "hoi-rig: %s\n", src.status().message().c_str());
    return 2;
  }
  if (src->frames.empty()) {
    std::fprintf(stderr, "hoi-rig: %s has no frames\n", motion.c_str());
    return 2;
  }
  if (!object_poses.empty()) {
    auto track = hoi::body::read_object_track(object_poses, src->frames.size());
    if (!track.ok()) {
      std::fprintf(stderr, "hoi-rig: --object-poses: %s\n", track.status().message().c_str());
      return 2;
    }
    for (std::size_t i = 0; i < src->frames.size(); ++i) {
      hoi::wire::encode_object_pose((*track)[i].position, (*track)[i].rotation,
                                    src->frames[i].mutable_source_object_pose());
    }
  }
  if (!hoi::wire::valid_name(a.performer)) {
    std::fprintf(stderr, "hoi-rig: --performer must be 1-64 characters of [A-Za-z0-9_.-]\n");
    return 2;
  }
  std::vector<Result> results(static_cast<std::size_t>(performers));
  std::vector<std::thread> threads;
  for (int i = 0; i < performers; ++i) {
    const std::string name = performers == 1 ? a.performer : a.performer + "-" + std::to_string(i);
    threads.emplace_back(run_performer, std::cref(a), std::cref(*src), name,
                         &results[static_cast<std::size_t>(i)]);
  }
  std::uint64_t sent = 0, errors = 0, packed = 0;
  int failed = 0;
  for (int i = 0; i < performers; ++i) {
    threads[static_cast<std::size_t>(i)].join();
    sent += results[static_cast<std::size_t>(i)].sent;
    errors += results[static_cast<std::size_t>(i)].errors;
    packed += results[static_cast<std::size_t>(i)].packed;
    failed += results[static_cast<std::size_t>(i)].failed ? 1 : 0;
  }
  std::printf("hoi-rig: %d performer(s), %llu frames sent over %s%s, %llu errors, %d failed\n",
              performers, static_cast<unsigned long long>(sent), a.udp ? "UDP" : "TCP",
              packed > 0 ? (" (" + std::to_string(packed) + " with packed rotations)").c_str() : "",
              static_cast<unsigned long long>(errors), failed);
  return failed > 0 ? 1 : 0;
}
