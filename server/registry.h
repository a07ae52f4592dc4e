#pragma once
/// \file
/// The daemon's store (DESIGN.md "Persistence"): map files named by their content hash in
/// STORE/maps, and STORE/registry.json listing the pairs registered over the admin RPC.
/// Every write is atomic (temp file, fsync, rename, fsync of the directory), so a daemon
/// killed at any moment leaves either the old or the new registry, never a mix; a map is
/// stored before the registry names it, so a registry never points at a missing map.
///
/// Thread safety: one Registry per daemon; calls are serialized by its mutex.

#include <mutex>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "hoi/v1/admin.pb.h"

namespace hoi::srv {

class Registry {
 public:
  /// `store_dir` is created if missing.
  explicit Registry(std::string store_dir) : dir_(std::move(store_dir)) {}

  /// Reads STORE/registry.json (none: empty). A corrupt registry is data_loss naming the
  /// file; the daemon then serves its config pairs only and refuses registry writes.
  Result<std::vector<hoi::v1::RegistryEntry>> load();

  /// Validates `map_path` as a .hoimap (header, checksum, contents) and copies it to
  /// STORE/maps/<sha256>.hoimap (if not already there). Returns the hash.
  Result<std::string> store_map(const std::string& map_path);
  std::string map_path(const std::string& sha256) const;

  /// Adds (or, for remove, drops) one entry and rewrites the registry atomically. The
  /// in-memory list changes only if the write succeeded (disk full → error, registry intact).
  Status add(const hoi::v1::RegistryEntry& entry, bool replace = false);
  Status remove(const std::string& pair_id);

  const std::string& dir() const { return dir_; }

  /// Deletes map files no entry names (a daemon killed between storing a map and writing
  /// the registry leaves one) and stale temp files. Returns how many were removed.
  int collect_garbage();

 private:
  Status write_locked(const std::vector<hoi::v1::RegistryEntry>& entries);
  std::string dir_;
  std::mutex mu_;
  std::vector<hoi::v1::RegistryEntry> entries_;
  bool loaded_ = false;
  bool corrupt_ = false;
};

/// Writes `bytes` to `path` atomically: PATH.tmp, fsync, rename, fsync of the directory.
Status write_file_atomically(const std::string& path, const std::string& bytes,
                             unsigned mode = 0644);

}  // namespace hoi::srv
