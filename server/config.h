#pragma once
/// \file
/// room.yaml: everything hoi-serverd needs to run one room. Every field is documented in
/// config/room.yaml (the reference example) and the README; every field has a default where
/// one makes sense. Parsing is strict: unknown keys, wrong types, missing files and invalid
/// values are errors, all of them reported at once (core/yaml/yaml_reader.h), one per line, each
/// naming the file position and the key path ("room.yaml:12:10: pairs[0].map: ...").

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"

namespace hoi::srv {

/// host:port; port 0 lets the kernel pick one. `enabled` is false for an empty value.
struct Endpoint {
  bool enabled = false;
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::string to_string() const;
  bool operator==(const Endpoint&) const = default;
};

/// A placement on the floor: translation (metres) and a turn about +Y (degrees).
struct FloorPose {
  Vec3 position = Vec3::Zero();
  double yaw_deg = 0.0;
  bool operator==(const FloorPose&) const = default;
};

struct ObjectConfig {
  std::string id;
  std::string mesh;  ///< optional: the object's surface (for viewers), absolute path
  /// Where the object stands in the room: room.yaml's, or the store's when one was set over
  /// the admin RPC (SetObjectPlacement, server/placement_store.h), which then wins.
  FloorPose room_from_object;
  /// room.yaml's placement while a stored one overrides it (ClearObjectPlacement goes back to
  /// it); empty when room_from_object is room.yaml's.
  std::optional<FloorPose> config_room_from_object;
  bool operator==(const ObjectConfig&) const = default;
};

struct PairConfig {
  std::string id;
  std::string map;                ///< .hoimap file, absolute path
  std::string target_object;      ///< an ObjectConfig id: the local object
  std::string source_object;      ///< free text: the object at the remote site
  FloorPose capture_from_source;  ///< where the source object stands in the capture frame
  std::string preset = "chair";   ///< chair | bike | hand-glass
  double follow = 1.0;            ///< w of Eq. 2
  double contact_distance_m = 0.12;
  std::string smoothness = "follow-person";  ///< follow-person | paper
  /// true: latest frame wins (stale frames are skipped). false: every frame is solved in
  /// order (a bounded queue of limits.frame_queue frames; overflow drops the oldest).
  bool latest_frame_wins = true;
  bool operator==(const PairConfig&) const = default;
};

struct PerformerConfig {
  std::string name;
  std::string pair;
  bool operator==(const PerformerConfig&) const = default;
};

struct LimitsConfig {
  int max_connections = 256;  ///< per listener
  std::size_t max_message_bytes = 65536;
  double idle_timeout_s = 30.0;      ///< a connection silent this long is closed
  int subscriber_queue = 64;         ///< poses queued per subscriber before the oldest drops
  double performer_linger_s = 60.0;  ///< a rig may come back this long and resume
  int frame_queue = 256;             ///< lossless pairs: frames queued per performer
  int max_performers = 64;
  /// SO_SNDBUF of subscriber connections, bytes (0: the kernel's autotuning). A small buffer
  /// bounds what a stuck subscriber holds in the kernel and makes the daemon's own
  /// drop-oldest queue take over sooner.
  int send_buffer_bytes = 0;
  /// Connections one source address may hold on each listener (0: no per-address limit).
  int max_connections_per_address = 32;
  /// Frames per second a performer's rig may send; more are dropped and counted (token bucket
  /// with a burst of one second's worth). 0: no limit.
  double max_frame_rate_hz = 240.0;
  bool operator==(const LimitsConfig&) const = default;
};

struct LogConfig {
  std::string level = "info";  ///< trace | debug | info | warn | error | off
  std::string file;            ///< optional rotating log file (absolute path)
  std::size_t max_file_bytes = 10 * 1024 * 1024;
  int max_files = 5;
  bool operator==(const LogConfig&) const = default;
};

struct AuthConfig {
  /// File holding the admin RPC's bearer token (absolute path). Empty: STORE/admin.token,
  /// created (mode 0600) on first start. The admin RPC is never open without a token.
  std::string admin_token_file;
  /// Files holding the room's tokens for rigs (Hello as rig) and subscribers. Empty: that
  /// role needs no token — allowed only when the ingest/subscribe listeners are on loopback
  /// or `allow_open` is set, and logged at start.
  std::string rig_token_file;
  std::string subscriber_token_file;
  bool allow_open = false;
  bool operator==(const AuthConfig&) const = default;
};

/// TLS on the TCP stream listeners and the HTTP port (Asio + OpenSSL). Off when cert_file is
/// empty. `listeners` names which: ingest_tcp, subscribe_tcp, http (default: all three).
struct TlsConfig {
  std::string cert_file;  ///< PEM certificate chain, absolute path
  std::string key_file;   ///< PEM private key, absolute path
  std::vector<std::string> listeners = {"ingest_tcp", "subscribe_tcp", "http"};
  bool on(std::string_view listener) const {
    if (cert_file.empty()) return false;
    for (const auto& l : listeners) {
      if (l == listener) return true;
    }
    return false;
  }
  bool operator==(const TlsConfig&) const = default;
};

/// Background preprocessing jobs (admin RegisterPair from a pair spec).
struct JobsConfig {
  std::string preprocess;     ///< hoi-preprocess binary; empty: next to hoi-serverd, then PATH
  double time_limit_s = 900;  ///< a job running longer is killed and fails
  int nice = 10;              ///< the child's niceness (0-19): serving comes first
  int max_queued = 8;         ///< jobs waiting; more is resource_exhausted
  bool operator==(const JobsConfig&) const = default;
};

/// One VMC receiver (outputs.vmc): an avatar app that gets `performer`'s avatar as VMC (OSC over
/// UDP, server/vmc_sender.h). `host` is an IP address.
struct VmcReceiverConfig {
  std::string host;
  std::uint16_t port = 39539;  ///< VMC's customary receiver port
  std::string performer;
  bool operator==(const VmcReceiverConfig&) const = default;
};

/// One VMC sender the input accepts (inputs.vmc.performers): datagrams from `address` (an IP
/// address) and, when `port` is not 0, from that source port only, drive performer `name`.
struct VmcSourceConfig {
  std::string name;
  std::string address;
  std::uint16_t port = 0;  ///< 0: any source port
  bool operator==(const VmcSourceConfig&) const = default;
};

/// inputs.vmc: a UDP listener for VMC performer streams (server/vmc_input.h). Off unless
/// configured; VMC has no authentication, so only the listed sources are accepted.
struct VmcInputConfig {
  Endpoint listen{false, "127.0.0.1", 39540};
  std::vector<VmcSourceConfig> performers;
  bool operator==(const VmcInputConfig&) const = default;
};

struct RoomConfig {
  std::string room = "room";
  Endpoint ingest_tcp{true, "127.0.0.1", 7400};
  Endpoint ingest_udp{true, "127.0.0.1", 7401};
  Endpoint subscribe_tcp{true, "127.0.0.1", 7402};
  Endpoint http{true, "127.0.0.1", 7480};
  std::string store = "store";  ///< absolute path
  /// http.web_root: the built viewer (clients/web) served at `/` on the HTTP listener,
  /// absolute path. Empty: `web/` next to the hoi-serverd executable (default_web_root()).
  std::string web_root;
  LogConfig log;
  int io_threads = 1;
  int worker_threads = 0;  ///< 0: one per core
  std::vector<ObjectConfig> objects;
  std::vector<PairConfig> pairs;
  std::vector<PerformerConfig> performers;
  LimitsConfig limits;
  AuthConfig auth;
  JobsConfig jobs;
  TlsConfig tls;
  VmcInputConfig vmc_input;                      ///< inputs.vmc
  std::vector<VmcReceiverConfig> vmc_receivers;  ///< outputs.vmc (live: ReloadConfig applies it)
  std::string source_path;  ///< where it was read from ("<embedded>" for the default)

  const PairConfig* find_pair(std::string_view id) const;
  const ObjectConfig* find_object(std::string_view id) const;
  /// Field by field (C++20 defaulted): the typed diff of ReloadConfig builds on it.
  bool operator==(const RoomConfig&) const = default;
};

/// Parses `text`; relative paths resolve against `base_dir`. `check_files`: map and mesh
/// files must exist and be readable (the embedded default builds them first).
Result<RoomConfig> parse_room_config(std::string_view text, const std::string& base_dir,
                                     const std::string& source_name, bool check_files = true);
Result<RoomConfig> load_room_config(const std::string& path);

/// ReloadConfig's typed diff. The live parts of a room (objects, pairs, performers,
/// outputs.vmc and the file it came from) take effect on reload; every other top-level key is
/// fixed while the daemon runs. Returns the keys of the fixed parts that differ between
/// `running` and `fresh` (room, listen, http.web_root, store, log, threads, limits, auth,
/// jobs, tls, inputs.vmc), in that order.
/// Every field of RoomConfig belongs to exactly one part (checked: a field added to RoomConfig
/// and to no part trips a HOI_CHECK the first time it differs).
std::vector<std::string> restart_required(const RoomConfig& running, const RoomConfig& fresh);
/// What the daemon serves after a reload: `running` with the live parts of `fresh`.
RoomConfig with_live_parts(const RoomConfig& running, const RoomConfig& fresh);

/// The embedded default room (README "The demo"): two template chairs in `store`/demo.
std::string embedded_default_config(const std::string& store);

}  // namespace hoi::srv
