#pragma once
/// \file
/// The admin RPC (proto/hoi/v1/admin.proto), Twirp-style over the HTTP port:
/// POST /twirp/hoi.v1.Admin/<Method> with `Authorization: Bearer <admin token>`, bodies in
/// protobuf's JSON mapping (application/json) or binary (application/protobuf), errors as
/// Twirp's JSON error object. The token is compared in constant time and never logged.
///
/// Thread safety: handle() may run on any thread (the HTTP session posts it to the worker
/// pool: registering a pair reads and validates a whole map).

#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "server/context.h"
#include "server/jobs.h"
#include "server/registry.h"

namespace hoi::srv {

struct HttpReply {
  unsigned status = 200;
  std::string content_type = "application/json";
  std::string body;
};

class AdminService {
 public:
  /// `config_path`: the room.yaml ReloadConfig re-reads (empty: the embedded default, which
  /// cannot be reloaded). `jobs` may be set later (set_jobs), before serving.
  AdminService(ServerContext* ctx, Registry* registry, std::string admin_token, std::string config_path);
  void set_jobs(JobRunner* jobs) { jobs_ = jobs; }

  /// `path` is the request target (/twirp/hoi.v1.Admin/Method), `authorization` the header.
  HttpReply handle(const std::string& path, const std::string& content_type, const std::string& authorization,
                   const std::string& body);

  /// Loads the registry's pairs into the room at start; logs and skips entries that fail
  /// (corrupt or missing map), so the daemon serves the others.
  int restore();

  /// Stores, registers and serves a finished map for `req` (RegisterPair from map_path, and
  /// finished jobs). The map is stored before the registry names it and the registry is
  /// written before the room serves the pair, so a kill at any point leaves a consistent
  /// store. With req.replace, performers on the pair switch at their next frame boundary.
  Result<hoi::v1::Pair> install(const hoi::v1::RegisterPairRequest& req, const std::string& map_path);

 private:
  /// Checks a request before anything starts (under mu_).
  Status validate(const hoi::v1::RegisterPairRequest& req);
  /// Whether the id is free (or replaceable); also at install time, since the id may have been
  /// taken while a job ran. Under mu_.
  Status validate_existing_locked(const hoi::v1::RegisterPairRequest& req);
  Result<hoi::v1::ReloadConfigResponse> reload();
  Result<hoi::v1::Pair> find_pair(const std::string& id) const;
  /// A map file's size and modification time: a config pair whose map file changed under the
  /// same path is loaded again by ReloadConfig.
  static std::string map_stamp(const std::string& path);
  /// Where `pair`'s target object stands in `room` (nullopt: no such object).
  static std::optional<FloorPose> placement(const RoomConfig& room, const PairConfig& pair);

  ServerContext* ctx_;
  Registry* registry_;
  JobRunner* jobs_ = nullptr;
  std::string token_;
  std::string config_path_;
  // Serializes install / remove / reload, so the registry and the room agree.
  std::mutex mu_;
  // Config pair id → map_stamp() of the map file it was loaded from.
  std::map<std::string, std::string> map_stamps_;
  // Registered pairs whose map failed to load at start: id → why (GetPair reports it).
  std::map<std::string, std::string> unrestored_;
};

/// The Twirp error body and HTTP status for a Status.
HttpReply twirp_error(const Status& status);

/// Reads the admin token from `file`, or (empty `file`) from STORE/admin.token, creating it
/// (32 random bytes as hex, mode 0600) on first start. Returns the token; `*created_path` is
/// set when a new one was made.
Result<std::string> load_admin_token(const std::string& file, const std::string& store, std::string* created_path);

}  // namespace hoi::srv
