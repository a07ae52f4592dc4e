// hoi-sub: subscribes to hoi-serverd and prints, records or converts avatar poses.
//   hoi-sub --server HOST:PORT|tls://HOST:PORT|ws://HOST:PORT/v1/stream|wss://HOST:PORT/v1/stream
//   [--performer NAME]... [--count N]
//           [--duration S] [--stats] [--stats-json F] [--record out.hoirec] [--bvh out.bvh]
// Latency is capture time (the rig's steady clock) → receipt here, so it is end to end when
// rig and subscriber share a host (CLOCK_MONOTONIC).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "clients/stream/stream_client.h"
#include "core/body/bvh.h"
#include "hoi/v1/subscriber.pb.h"
#include "proto/json_text.h"
#include "protocol/codec.h"
#include "protocol/recording.h"

namespace {

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)));
  return v[std::min(i, v.size() - 1)];
}

struct PerformerTrack {
  hoi::v1::PerformerInfo info;
  std::uint64_t poses = 0, gaps = 0, last_seq = 0;
  std::vector<hoi::body::Pose> frames;  // for --bvh
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hoi-sub: subscribe to hoi-serverd's avatar poses"};
  std::string server, record, bvh, stats_json, token, room, tls_ca;
  std::vector<std::string> performers;
  long count = 0;
  double duration = 0, frame_time = 1.0 / 60.0, bvh_units = 0.01, idle_exit = 0;
  bool stats = false, quiet = false;
  app.add_option("--server", server,
                 "Subscribe endpoint HOST:PORT, tls://HOST:PORT, ws://HOST:PORT/v1/stream or "
                 "wss://HOST:PORT/v1/stream")
      ->required();
  app.add_option("--performer", performers, "Only these performers (repeatable; default all)");
  app.add_option("--room", room, "Room id (default: the daemon's)");
  app.add_option("--count", count, "Stop after N poses");
  app.add_option("--duration", duration, "Stop after S seconds");
  app.add_option("--idle-exit", idle_exit, "Stop S seconds after the last pose (once one arrived)");
  app.add_flag("--stats", stats, "Print a rate and latency summary at the end");
  app.add_option("--stats-json", stats_json, "Write the summary as JSON");
  app.add_option("--record", record, "Record PerformerInfo and AvatarPose envelopes (.hoirec)");
  app.add_option("--bvh", bvh, "Write the poses of one performer as BVH");
  app.add_option("--bvh-units", bvh_units, "Metres per BVH unit (default 0.01: centimetres)");
  app.add_option("--frame-time", frame_time, "BVH frame time in seconds (default 1/60)");
  app.add_option("--token", token, "Room token for subscribers");
  app.add_option(
      "--tls-ca", tls_ca,
      "With tls://HOST:PORT: CA certificate to verify the daemon (default $HOI_TLS_CA, system)");
  app.add_flag("--quiet", quiet, "No per-performer lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  auto client = hoi::stream::StreamClient::connect(server, 5.0, tls_ca);
  if (!client.ok()) {
    std::fprintf(stderr, "hoi-sub: %s\n", client.status().message().c_str());
    return 1;
  }
  hoi::v1::Hello hello;
  hello.set_role(hoi::v1::ROLE_SUBSCRIBER);
  hello.set_auth_token(token);
  hello.set_client_name("hoi-sub 0.1");
  auto welcome = (*client)->hello(hello);
  if (!welcome.ok()) {
    std::fprintf(stderr, "hoi-sub: %s\n", welcome.status().message().c_str());
    return 1;
  }
  hoi::v1::Envelope sub;
  sub.mutable_subscribe()->set_room(room);
  for (const auto& p : performers) sub.mutable_subscribe()->add_performers(p);
  if (auto s = (*client)->send(sub); !s.ok()) {
    std::fprintf(stderr, "hoi-sub: %s\n", s.message().c_str());
    return 1;
  }
  hoi::wire::RecordingWriter writer;
  if (!record.empty()) {
    if (auto s = writer.open(record); !s.ok()) {
      std::fprintf(stderr, "hoi-sub: %s\n", s.message().c_str());
      return 1;
    }
  }
  std::map<std::string, PerformerTrack> tracks;
  std::vector<double> latency_ms, server_ms;
  long poses = 0;
  int exit_code = 0;
  const std::int64_t start = now_us();
  std::int64_t last_heartbeat = start, first_pose = 0, last_pose = 0;
  hoi::v1::Envelope e;
  for (;;) {
    const std::int64_t now = now_us();
    if (count > 0 && poses >= count) break;
    if (duration > 0 && now - start >= static_cast<std::int64_t>(duration * 1e6)) break;
    if (idle_exit > 0 && last_pose > 0 &&
        now - last_pose >= static_cast<std::int64_t>(idle_exit * 1e6))
      break;
    if (now - last_heartbeat > 2'000'000) {
      hoi::v1::Envelope hb;
      hb.mutable_heartbeat()->set_time_us(now);
      (void)(*client)->send(hb);
      last_heartbeat = now;
    }
    auto got = (*client)->receive(&e, 0.2);
    if (!got.ok()) {
      std::fprintf(stderr, "hoi-sub: %s\n", got.status().message().c_str());
      exit_code = 1;
      break;
    }
    if (!*got) continue;
    const std::int64_t received = now_us();
    if (e.has_error()) {
      std::fprintf(stderr, "hoi-sub: daemon: %s: %s\n",
                   hoi::v1::Error::Code_Name(e.error().code()).c_str(),
                   e.error().message().c_str());
      if (e.error().fatal()) {
        exit_code = e.error().code() == hoi::v1::Error::UNAVAILABLE ? 0 : 1;
        break;
      }
      continue;
    }
    if (e.has_performer_info()) {
      PerformerTrack& t = tracks[e.performer_info().performer()];
      t.info = e.performer_info();
      if (!quiet) {
        std::fprintf(stderr, "hoi-sub: performer '%s' %s on pair '%s' (%d joints)\n",
                     t.info.performer().c_str(), t.info.active() ? "active" : "left",
                     t.info.pair_id().c_str(), t.info.skeleton().names_size());
      }
      if (!record.empty()) (void)writer.write(e);
      continue;
    }
    if (!e.has_pose()) continue;
    const hoi::v1::AvatarPose& p = e.pose();
    ++poses;
    if (first_pose == 0) first_pose = received;
    last_pose = received;
    PerformerTrack& t = tracks[p.performer()];
    if (t.poses > 0 && p.source_sequence() > t.last_seq + 1)
      t.gaps += p.source_sequence() - t.last_seq - 1;
    t.last_seq = p.source_sequence();
    ++t.poses;
    latency_ms.push_back(static_cast<double>(received - p.capture_time_us()) * 1e-3);
    server_ms.push_back(static_cast<double>(p.server_send_time_us() - p.server_receive_time_us()) *
                        1e-3);
    if (!record.empty()) (void)writer.write(e);
    if (!bvh.empty() && t.info.skeleton().names_size() * 4 == p.local_rotations_size()) {
      hoi::body::Pose pose;
      pose.root_position =
          hoi::Vec3(p.root_position_m(0), p.root_position_m(1), p.root_position_m(2));
      for (int j = 0; j < t.info.skeleton().names_size(); ++j) {
        pose.local_rotations.emplace_back(p.local_rotations(4 * j + 3), p.local_rotations(4 * j),
                                          p.local_rotations(4 * j + 1),
                                          p.local_rotations(4 * j + 2));
        pose.local_rotations.back().normalize();
      }
      t.frames.push_back(std::move(pose));
    }
  }
  (*client)->close();
  if (!record.empty()) {
    if (auto s = writer.close(); !s.ok()) {
      std::fprintf(stderr, "hoi-sub: %s\n", s.message().c_str());
      exit_code = 1;
    }
  }
  if (!bvh.empty()) {
    const PerformerTrack* t = nullptr;
    for (const auto& [name, tr] : tracks) {
      if (!tr.frames.empty() && (t == nullptr)) t = &tr;
    }
    if (t == nullptr) {
      std::fprintf(stderr, "hoi-sub: no poses to write to %s\n", bvh.c_str());
      exit_code = 1;
    } else {
      auto skeleton = hoi::wire::decode_skeleton(t->info.skeleton());
      if (!skeleton.ok()) {
        std::fprintf(stderr, "hoi-sub: %s\n", skeleton.status().message().c_str());
        exit_code = 1;
      } else {
        hoi::body::Motion m;
        m.skeleton = *skeleton;
        m.frame_time_s = frame_time;
        m.frames = t->frames;
        m.channels = hoi::body::zxy_channels(m.skeleton);
        if (auto s = hoi::body::write_bvh(bvh, m, bvh_units); !s.ok()) {
          std::fprintf(stderr, "hoi-sub: %s\n", s.message().c_str());
          exit_code = 1;
        }
      }
    }
  }
  const double span_s =
      last_pose > first_pose ? static_cast<double>(last_pose - first_pose) * 1e-6 : 0.0;
  std::uint64_t gaps = 0;
  for (const auto& [name, t] : tracks) gaps += t.gaps;
  hoi::v1::SubscriberStats summary_msg;
  summary_msg.set_poses(static_cast<std::uint32_t>(poses));
  summary_msg.set_performers(static_cast<std::uint32_t>(tracks.size()));
  summary_msg.set_rate_hz(span_s > 0 ? static_cast<double>(poses - 1) / span_s : 0.0);
  summary_msg.set_sequence_gaps(static_cast<std::uint32_t>(gaps));
  for (auto [out, ms] : {std::pair{summary_msg.mutable_latency_ms(), &latency_ms},
                         std::pair{summary_msg.mutable_server_ms(), &server_ms}}) {
    out->set_p50(percentile(*ms, 0.5));
    out->set_p99(percentile(*ms, 0.99));
    out->set_max(percentile(*ms, 1.0));
  }
  const std::string summary = hoi::proto::report_json(summary_msg);
  if (stats) std::fputs(summary.c_str(), stdout);
  if (!stats_json.empty()) {
    std::ofstream out(stats_json);
    out << summary;
    if (!out) {
      std::fprintf(stderr, "hoi-sub: cannot write %s\n", stats_json.c_str());
      exit_code = 1;
    }
  }
  return exit_code;
}
