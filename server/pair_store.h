#pragma once
/// \file
/// The pairs registered over the admin RPC: validated, their maps stored (content-addressed,
/// server/registry.h), loaded into the room, restored at start. The map is stored before the
/// registry names it and the registry is written before the room serves the pair, so a kill
/// at any point leaves a consistent store.
///
/// Thread safety: every public member may run on any thread; install, remove and ReloadConfig
/// (which takes lock()) are serialized, so the registry and the room agree.

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "hoi/v1/admin.pb.h"
#include "server/context.h"
#include "server/registry.h"

namespace hoi::srv {

class PairStore {
 public:
  /// Both must outlive the store.
  PairStore(ServerContext* ctx, Registry* registry);

  /// Loads the registry's pairs into the room at start; logs and skips entries that fail
  /// (corrupt or missing map), so the daemon serves the others. Returns how many it loaded.
  int restore();

  /// Checks a RegisterPair request before anything starts.
  Status validate(const hoi::v1::RegisterPairRequest& req);

  /// Stores, registers and serves a finished map for `req` (RegisterPair with map_path, and
  /// finished jobs). With req.replace, performers on the pair switch at their next frame
  /// boundary.
  Result<hoi::v1::Pair> install(const hoi::v1::RegisterPairRequest& req,
                                const std::string& map_path);

  /// Removes a registered pair (also one whose map failed to load at start).
  Status remove(const std::string& pair_id);

  /// A loaded pair (config or registry) as the RPC describes it; a registered pair whose map
  /// did not load is a DATA_LOSS error that says why.
  Result<hoi::v1::Pair> get(const std::string& pair_id);
  /// Every loaded pair.
  hoi::v1::ListPairsResponse list() const;

  /// Held while the room's pair set changes (ReloadConfig takes it too).
  std::unique_lock<std::mutex> lock() { return std::unique_lock(mu_); }

  /// A registered pair's runtime: loaded like a config pair, marked as the registry's, with
  /// the SHA-256 of its stored map.
  static Result<std::shared_ptr<const PairRuntime>> load_registered(const PairConfig& pc,
                                                                    const RoomConfig& room,
                                                                    const std::string& map_sha256);

 private:
  /// Whether the id is free (or replaceable); also at install time, since the id may have been
  /// taken while a job ran. Under mu_.
  Status validate_existing_locked(const hoi::v1::RegisterPairRequest& req);
  Result<hoi::v1::Pair> find(const std::string& id) const;

  ServerContext* ctx_;
  Registry* registry_;
  std::mutex mu_;
  // Registered pairs whose map failed to load at start: id → why (GetPair reports it).
  std::map<std::string, std::string> unrestored_;
};

}  // namespace hoi::srv
