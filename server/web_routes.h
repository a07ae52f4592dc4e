#pragma once
/// \file
/// The daemon's browser-facing GET routes on its HTTP port (README "Viewer"):
///   - `/` and the files under it: the built web viewer (clients/web), from the directory
///     `http.web_root` of room.yaml names (default: `web/` next to the hoi-serverd binary);
///   - `/v1/room`: the room as JSON (objects with their placement and mesh URL, pairs,
///     configured performer assignments);
///   - `/v1/objects/{id}/mesh`: an object's surface (the `objects[].mesh` file as it is: OBJ,
///     STL or PLY, which three.js loads), in the object's own frame.
///
/// Every file is read once, at construction, and the objects' meshes again whenever a new
/// config is published (ReloadConfig; the viewer is a few hundred KiB, meshes are bounded by
/// kMaxFileBytes), so a request never touches the disk on an I/O strand and a
/// path from a client never reaches the file system: it is only a key into the in-memory
/// table. Paths are still checked strictly (no `..`, no `.`-prefixed segments, no percent
/// escapes, no backslashes or empty segments) and refused with 400, so a traversal attempt
/// is told apart from a missing file (404). A viewer rebuilt while the daemon runs is served
/// after a restart. `/v1/room` describes the live config's current snapshot.
///
/// Thread safety: the routes may run on any thread; the mesh table is an immutable
/// snapshot swapped when the config is.

#include <atomic>
#include <boost/beast/http.hpp>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/http_router.h"
#include "server/live_config.h"

namespace hoi::srv {

class Room;

using WebResponse = HttpResponse;

class WebRoutes {
 public:
  /// No file served by these routes may exceed this (a larger mesh is left out and logged).
  static constexpr std::size_t kMaxFileBytes = 64u << 20;
  /// At most this many files and bytes are loaded from the web root.
  static constexpr std::size_t kMaxWebFiles = 2000;
  static constexpr std::size_t kMaxWebBytes = 128u << 20;

  /// Loads the web root `web_root` (may be empty or missing: then `/` answers a 404 that
  /// says the viewer is not built) and every object's mesh of the current config, and
  /// registers with `config` to load the meshes of every config published later. `room` (may
  /// be null) says which pairs are loaded. Both must outlive this object.
  WebRoutes(LiveConfig* config, std::string web_root, const Room* room);

  /// Adds GET/HEAD `/v1/room`, `/v1/objects/` and `/` (the web root's files) to `router`.
  /// An If-None-Match that names a file's ETag answers 304.
  void add_routes(HttpRouter* router) const;

  /// True when the web root held an index.html.
  bool viewer_available() const { return files_.count("/index.html") != 0; }
  const std::string& web_root() const { return web_root_; }
  std::size_t file_count() const { return files_.size(); }

  /// Whether `path` (the part of a request target before any '?') is an acceptable static
  /// path: starts with '/', segments of [A-Za-z0-9_.~-] not starting with '.', no empty
  /// segment except a trailing one. Exposed for tests.
  static bool safe_path(std::string_view path);
  /// The Content-Type for a file name, by extension (application/octet-stream if unknown).
  static const char* content_type_for(std::string_view name);

 private:
  struct File {
    std::string bytes;
    std::string content_type;
    std::string etag;           ///< quoted, from the content's SHA-256
    std::string cache_control;  ///< immutable for vite's hashed assets, no-cache otherwise
  };
  struct Mesh {
    std::string path;  ///< the objects[].mesh it was read from
    File file;
  };
  using MeshTable = std::map<std::string, Mesh, std::less<>>;  // object id → its mesh
  /// The mesh of object `o` as the table holds it, or null (none, unreadable, or the table
  /// is of another snapshot that named another file).
  static const File* find_mesh(const MeshTable& meshes, const ObjectConfig& o);
  static std::shared_ptr<const MeshTable> load_meshes(const RoomConfig& config);
  WebResponse file_response(const File& f, bool head, std::string_view if_none_match) const;
  WebResponse room_json() const;
  WebResponse mesh(const HttpRequest& req) const;
  WebResponse static_file(const HttpRequest& req) const;

  std::string web_root_;
  std::map<std::string, File, std::less<>> files_;  // URL path ("/index.html") → file
  // Under a mutex, not std::atomic<std::shared_ptr> (libstdc++ 12's is not ordered between a
  // load and the next store: server/live_config.h).
  std::shared_ptr<const MeshTable> meshes() const {
    std::lock_guard lock(meshes_mu_);
    return meshes_;
  }
  void set_meshes(std::shared_ptr<const MeshTable> next) {
    std::lock_guard lock(meshes_mu_);
    meshes_.swap(next);
  }
  mutable std::mutex meshes_mu_;
  std::shared_ptr<const MeshTable> meshes_;
  const LiveConfig* config_;
  const Room* room_;
};

/// The default web root: `web/` next to the running executable (where the build puts the
/// viewer: build/<preset>/server/web), or "" when the executable's path is unknown.
std::string default_web_root();

}  // namespace hoi::srv
