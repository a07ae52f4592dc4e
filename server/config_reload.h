#pragma once
/// \file
/// ReloadConfig: re-reads room.yaml and applies what can change while serving — objects,
/// pairs, performer assignments — publishing the new snapshot to the live config (the one
/// owner every reader asks). A config pair is loaded again when its settings, its object's
/// placement or its map file (size and modification time) changed; a pair that fails to load
/// keeps serving the old one and the reply says why; registered pairs standing at a moved
/// object are loaded again at the new placement. Settings that need a restart (listeners,
/// TLS, threads) are listed in the reply, not applied.
///
/// Thread safety: reload() may run on any thread; it holds the pair store's lock.

#include <map>
#include <string>

#include "hoi/v1/admin.pb.h"
#include "server/context.h"
#include "server/pair_store.h"

namespace hoi::srv {

class ConfigReloader {
 public:
  /// `config_path`: the room.yaml to re-read (empty: the embedded default, which cannot be
  /// reloaded). Both pointers must outlive this object.
  ConfigReloader(ServerContext* ctx, PairStore* store, std::string config_path);

  Result<hoi::v1::ReloadConfigResponse> reload();

 private:
  /// A map file's size and modification time.
  static std::string map_stamp(const std::string& path);

  ServerContext* ctx_;
  PairStore* store_;
  std::string config_path_;
  // Config pair id → map_stamp() of the map file it was loaded from (under the store's lock).
  std::map<std::string, std::string> map_stamps_;
};

}  // namespace hoi::srv
