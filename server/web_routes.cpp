#include "server/web_routes.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "core/common/sha256.h"
#include "hoi/v1/web.pb.h"
#include "server/json_reply.h"
#include "server/room.h"

namespace hoi::srv {

namespace fs = std::filesystem;
namespace http = boost::beast::http;

namespace {

std::string lower_extension(std::string_view name) {
  const auto slash = name.rfind('/');
  const auto dot = name.rfind('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return "";
  std::string ext(name.substr(dot + 1));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string etag_of(const std::string& bytes) {
  Sha256 h;
  h.update(bytes);
  const Sha256Digest d = h.finish();
  static const char* hex = "0123456789abcdef";
  std::string tag = "\"";
  for (std::size_t i = 0; i < 12; ++i) {
    tag += hex[d[i] >> 4];
    tag += hex[d[i] & 15];
  }
  return tag + "\"";
}

// Reads a whole regular file of at most `limit` bytes; nullopt (and *why) otherwise.
std::optional<std::string> read_small_file(const fs::path& path, std::size_t limit,
                                           std::string* why) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) {
    *why = ec.message();
    return std::nullopt;
  }
  if (size > limit) {
    *why = std::to_string(size) + " bytes, over the limit of " + std::to_string(limit);
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot be read";
    return std::nullopt;
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size) {
    *why = "changed while being read";
    return std::nullopt;
  }
  return bytes;
}

WebResponse text_response(http::status status, std::string body) {
  WebResponse r(status, 11);
  r.set(http::field::content_type, "text/plain; charset=utf-8");
  r.set(http::field::cache_control, "no-store");
  r.body() = std::move(body);
  r.prepare_payload();
  return r;
}

}  // namespace

std::string default_web_root() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return (self.parent_path() / "web").lexically_normal().string();
}

bool WebRoutes::safe_path(std::string_view path) {
  if (path.empty() || path.front() != '/' || path.size() > 1024) return false;
  std::size_t seg_start = 1;
  for (std::size_t i = 1; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      const std::string_view seg = path.substr(seg_start, i - seg_start);
      // An empty segment is allowed only at the very end ("/" or "/dir/").
      if (seg.empty() && i != path.size()) return false;
      if (!seg.empty() && seg.front() == '.') return false;  // ".", "..", hidden files
      seg_start = i + 1;
      continue;
    }
    const char c = path[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.' || c == '~';
    if (!ok) return false;  // '%', '\\', ':', NUL, spaces, non-ASCII ...
  }
  return true;
}

const char* WebRoutes::content_type_for(std::string_view name) {
  static const std::map<std::string, const char*, std::less<>> kTypes = {
      {"html", "text/html; charset=utf-8"},
      {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"},
      {"mjs", "text/javascript; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},
      {"json", "application/json"},
      {"map", "application/json"},
      {"txt", "text/plain; charset=utf-8"},
      {"proto", "text/plain; charset=utf-8"},
      {"svg", "image/svg+xml"},
      {"png", "image/png"},
      {"jpg", "image/jpeg"},
      {"jpeg", "image/jpeg"},
      {"gif", "image/gif"},
      {"webp", "image/webp"},
      {"ico", "image/x-icon"},
      {"wasm", "application/wasm"},
      {"woff", "font/woff"},
      {"woff2", "font/woff2"},
      {"obj", "model/obj"},
      {"stl", "model/stl"},
      {"ply", "application/octet-stream"},
      {"glb", "model/gltf-binary"},
      {"gltf", "model/gltf+json"},
  };
  const auto it = kTypes.find(lower_extension(name));
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

WebRoutes::WebRoutes(LiveConfig* config, std::string web_root, const Room* room)
    : web_root_(std::move(web_root)), config_(config), room_(room) {
  std::error_code ec;
  if (!web_root_.empty() && fs::is_directory(web_root_, ec)) {
    std::size_t total = 0;
    // Regular files only: symlinks are neither followed nor served, so nothing outside the
    // web root can be reached through one.
    fs::recursive_directory_iterator it(web_root_, fs::directory_options::none, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
      const fs::directory_entry& e = *it;
      if (e.is_symlink(ec) || !e.is_regular_file(ec)) continue;
      const std::string rel = "/" + fs::relative(e.path(), web_root_, ec).generic_string();
      if (ec || !safe_path(rel)) continue;  // names we would refuse to serve are not loaded
      if (files_.size() >= kMaxWebFiles) {
        spdlog::warn("web root {}: more than {} files; the rest are not served", web_root_,
                     kMaxWebFiles);
        break;
      }
      std::string why;
      auto bytes = read_small_file(e.path(), kMaxFileBytes, &why);
      if (!bytes) {
        spdlog::warn("web root: {} not served: {}", e.path().string(), why);
        continue;
      }
      total += bytes->size();
      if (total > kMaxWebBytes) {
        spdlog::warn("web root {}: over {} bytes; the rest are not served", web_root_,
                     kMaxWebBytes);
        break;
      }
      File f;
      f.content_type = content_type_for(rel);
      f.etag = etag_of(*bytes);
      // vite names its bundles by content hash under assets/: safe to cache for good.
      f.cache_control =
          rel.rfind("/assets/", 0) == 0 ? "public, max-age=31536000, immutable" : "no-cache";
      f.bytes = std::move(*bytes);
      files_.emplace(rel, std::move(f));
    }
    if (ec) spdlog::warn("web root {}: {}", web_root_, ec.message());
  }
  if (viewer_available()) {
    spdlog::info("viewer: serving {} file(s) from {}", files_.size(), web_root_);
  } else {
    spdlog::info("viewer: not built (no index.html in '{}'); / answers 404", web_root_);
  }
  set_meshes(load_meshes(*config->get()));
  config->on_publish([this](const RoomConfig& next) { set_meshes(load_meshes(next)); });
}

std::shared_ptr<const WebRoutes::MeshTable> WebRoutes::load_meshes(const RoomConfig& config) {
  auto meshes = std::make_shared<MeshTable>();
  for (const ObjectConfig& o : config.objects) {
    if (o.mesh.empty()) continue;
    std::string why;
    auto bytes = read_small_file(o.mesh, kMaxFileBytes, &why);
    if (!bytes) {
      spdlog::warn("object '{}': mesh {} not served: {}", o.id, o.mesh, why);
      continue;
    }
    Mesh m;
    m.path = o.mesh;
    m.file.content_type = content_type_for(o.mesh);
    m.file.etag = etag_of(*bytes);
    m.file.cache_control = "no-cache";
    m.file.bytes = std::move(*bytes);
    meshes->emplace(o.id, std::move(m));
  }
  return meshes;
}

const WebRoutes::File* WebRoutes::find_mesh(const MeshTable& meshes, const ObjectConfig& o) {
  const auto it = meshes.find(o.id);
  return it == meshes.end() || it->second.path != o.mesh ? nullptr : &it->second.file;
}

WebResponse WebRoutes::file_response(const File& f, bool head,
                                     std::string_view if_none_match) const {
  const bool not_modified =
      !if_none_match.empty() && if_none_match.find(f.etag) != std::string_view::npos;
  WebResponse r(not_modified ? http::status::not_modified : http::status::ok, 11);
  r.set(http::field::content_type, f.content_type);
  r.set(http::field::etag, f.etag);
  r.set(http::field::cache_control, f.cache_control);
  r.set("X-Content-Type-Options", "nosniff");
  if (not_modified) return r;
  if (head) {
    r.content_length(f.bytes.size());
  } else {
    r.body() = f.bytes;
    r.prepare_payload();
  }
  return r;
}

WebResponse WebRoutes::room_json() const {
  std::vector<std::string> loaded;
  if (room_ != nullptr) loaded = room_->pair_ids();
  const auto config = config_->get();
  const auto meshes = this->meshes();
  hoi::v1::RoomView view;
  view.set_room(config->room);
  view.set_viewer(viewer_available());
  for (const ObjectConfig& o : config->objects) {
    hoi::v1::RoomObject* out = view.add_objects();
    out->set_id(o.id);
    if (find_mesh(*meshes, o) != nullptr) {
      out->set_mesh_url("/v1/objects/" + o.id + "/mesh");
      out->set_mesh_format(lower_extension(o.mesh));
    }
    const FloorPose& p = o.room_from_object;
    for (int k = 0; k < 3; ++k) out->mutable_room_from_object()->add_position(p.position[k]);
    out->mutable_room_from_object()->set_yaw_deg(p.yaw_deg);
    out->set_placement_origin(o.config_room_from_object ? "store" : "config");
  }
  for (const PairConfig& pc : config->pairs) {
    hoi::v1::RoomPair* out = view.add_pairs();
    out->set_id(pc.id);
    out->set_target_object(pc.target_object);
    out->set_source_object(pc.source_object);
    out->set_preset(pc.preset);
    out->set_loaded(std::find(loaded.begin(), loaded.end(), pc.id) != loaded.end());
  }
  for (const PerformerConfig& pf : config->performers) {
    hoi::v1::PerformerAssignment* out = view.add_performers();
    out->set_name(pf.name);
    out->set_pair(pf.pair);
  }
  view.set_stream("/v1/stream");
  auto json = to_json(view);
  if (!json.ok()) {
    // Text of room.yaml that is not UTF-8 (the config reader takes the bytes as they are).
    spdlog::error("/v1/room: {}", json.status().message());
    return text_response(http::status::internal_server_error,
                         "the room cannot be described: " + json.status().message() + "\n");
  }
  WebResponse r(http::status::ok, 11);
  r.set(http::field::content_type, "application/json");
  r.set(http::field::cache_control, "no-store");
  r.body() = std::move(*json) + "\n";
  r.prepare_payload();
  return r;
}

namespace {
bool is_head(const HttpRequest& req) { return req.method() == http::verb::head; }
std::string_view if_none_match(const HttpRequest& req) {
  const auto v = req[http::field::if_none_match];
  return std::string_view(v.data(), v.size());
}
std::string_view path_of(const HttpRequest& req) {
  return HttpRouter::path_of(std::string_view(req.target().data(), req.target().size()));
}
}  // namespace

void WebRoutes::add_routes(HttpRouter* router) const {
  router->get(HttpRouter::Match::kExact, "/v1/room", [this](const HttpRequest& req) {
    WebResponse r = room_json();
    if (is_head(req)) {
      const std::size_t n = r.body().size();
      r.body().clear();
      r.content_length(n);
    }
    return r;
  });
  router->get(HttpRouter::Match::kPrefix, "/v1/objects/",
              [this](const HttpRequest& req) { return mesh(req); });
  router->get(HttpRouter::Match::kPrefix, "/",
              [this](const HttpRequest& req) { return static_file(req); });
}

WebResponse WebRoutes::mesh(const HttpRequest& req) const {
  const std::string_view path = path_of(req);
  constexpr std::string_view kObjects = "/v1/objects/";
  constexpr std::string_view kMesh = "/mesh";
  const bool shaped = path.size() > kObjects.size() + kMesh.size() &&
                      path.substr(path.size() - kMesh.size()) == kMesh;
  if (!shaped)
    return text_response(http::status::not_found,
                         "not found (objects: GET /v1/objects/{id}/mesh)\n");
  const std::string_view id =
      path.substr(kObjects.size(), path.size() - kObjects.size() - kMesh.size());
  const auto config = config_->get();
  const ObjectConfig* object = config->find_object(id);
  const auto meshes = this->meshes();  // held: `mesh` points into it
  const File* mesh = object == nullptr ? nullptr : find_mesh(*meshes, *object);
  if (mesh == nullptr) {
    return text_response(http::status::not_found,
                         object != nullptr
                             ? "this object has no mesh (set objects[].mesh in room.yaml)\n"
                             : "no such object (see GET /v1/room)\n");
  }
  return file_response(*mesh, is_head(req), if_none_match(req));
}

WebResponse WebRoutes::static_file(const HttpRequest& req) const {
  const std::string_view path = path_of(req);
  if (!safe_path(path)) return text_response(http::status::bad_request, "bad path\n");
  std::string key(path);
  if (key.back() == '/') key += "index.html";
  const auto it = files_.find(key);
  if (it == files_.end()) {
    if (key == "/index.html") {
      return text_response(
          http::status::not_found,
          "The hoi viewer is not built, or hoi-serverd cannot find it (looked in '" + web_root_ +
              "'). Run scripts/setup.sh (npm ci and the vite build of clients/web), or set "
              "http.web_root in room.yaml.\n");
    }
    return text_response(http::status::not_found, "not found\n");
  }
  return file_response(it->second, is_head(req), if_none_match(req));
}

}  // namespace hoi::srv
