#pragma once
/// \file
/// The admin RPC (proto/hoi/v1/admin.proto, service hoi.v1.Admin) as Twirp methods over the
/// HTTP port (server/twirp.h): the pair store's calls (server/pair_store.h), the background
/// jobs' (server/jobs.h), session listings, ReloadConfig and the object placements
/// (server/config_reload.h, server/placement_store.h), the VMC receivers.
///
/// Thread safety: the methods may run on any thread (the router runs them on the worker
/// pool: registering a pair reads and validates a whole map).

#include <memory>
#include <string>

#include "server/config_reload.h"
#include "server/context.h"
#include "server/http_router.h"
#include "server/jobs.h"
#include "server/pair_store.h"
#include "server/placement_store.h"
#include "server/registry.h"
#include "server/twirp.h"

namespace hoi::srv {

class AdminService {
 public:
  /// `config_path`: the room.yaml ReloadConfig re-reads (empty: the embedded default, which
  /// cannot be reloaded). `placements`: the store's object placements, already loaded (and
  /// laid over the config the daemon started with). `jobs` may be set later (set_jobs),
  /// before serving.
  AdminService(ServerContext* ctx, Registry* registry, PlacementStore* placements,
               std::string admin_token, std::string config_path);
  void set_jobs(JobRunner* jobs) { jobs_ = jobs; }

  /// Adds every method's route to `router`.
  void add_routes(HttpRouter* router) const { twirp_.add_routes(router); }

  PairStore& pairs() { return store_; }

 private:
  void add_methods();
  void add_vmc_methods();        // ListVmcReceivers, AddVmcReceiver, RemoveVmcReceiver
  void add_placement_methods();  // SetObjectPlacement, ClearObjectPlacement

  ServerContext* ctx_;
  PairStore store_;
  ConfigReloader reloader_;
  JobRunner* jobs_ = nullptr;
  TwirpService twirp_;
};

/// Reads the admin token from `file`, or (empty `file`) from STORE/admin.token, creating it
/// (32 random bytes as hex, mode 0600) on first start. Returns the token; `*created_path` is
/// set when a new one was made.
Result<std::string> load_admin_token(const std::string& file, const std::string& store,
                                     std::string* created_path);

}  // namespace hoi::srv
