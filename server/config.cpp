#include "server/config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/common/check.h"
#include "server/protocol/codec.h"

namespace hoi::srv {

namespace fs = std::filesystem;

std::string Endpoint::to_string() const { return host.find(':') != std::string::npos ? "[" + host + "]:" + std::to_string(port) : host + ":" + std::to_string(port); }

const PairConfig* RoomConfig::find_pair(std::string_view id) const {
  for (const PairConfig& p : pairs) {
    if (p.id == id) return &p;
  }
  return nullptr;
}
const ObjectConfig* RoomConfig::find_object(std::string_view id) const {
  for (const ObjectConfig& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

namespace {

// A part of a room config: copies its fields from `from` into `to`.
struct ConfigPart {
  const char* key;
  void (*take)(RoomConfig* to, const RoomConfig& from);
};

// The parts the running daemon cannot change (listeners are bound, threads started, the
// store and the token files read, TLS contexts built).
constexpr ConfigPart kFixedParts[] = {
    {"room", [](RoomConfig* t, const RoomConfig& f) { t->room = f.room; }},
    {"listen",
     [](RoomConfig* t, const RoomConfig& f) {
       t->ingest_tcp = f.ingest_tcp;
       t->ingest_udp = f.ingest_udp;
       t->subscribe_tcp = f.subscribe_tcp;
       t->http = f.http;
     }},
    {"http.web_root", [](RoomConfig* t, const RoomConfig& f) { t->web_root = f.web_root; }},
    {"store", [](RoomConfig* t, const RoomConfig& f) { t->store = f.store; }},
    {"log", [](RoomConfig* t, const RoomConfig& f) { t->log = f.log; }},
    {"threads",
     [](RoomConfig* t, const RoomConfig& f) {
       t->io_threads = f.io_threads;
       t->worker_threads = f.worker_threads;
     }},
    {"limits", [](RoomConfig* t, const RoomConfig& f) { t->limits = f.limits; }},
    {"auth", [](RoomConfig* t, const RoomConfig& f) { t->auth = f.auth; }},
    {"jobs", [](RoomConfig* t, const RoomConfig& f) { t->jobs = f.jobs; }},
    {"tls", [](RoomConfig* t, const RoomConfig& f) { t->tls = f.tls; }},
};

void take_live_parts(RoomConfig* to, const RoomConfig& from) {
  to->objects = from.objects;
  to->pairs = from.pairs;
  to->performers = from.performers;
  to->source_path = from.source_path;
}

}  // namespace

std::vector<std::string> restart_required(const RoomConfig& running, const RoomConfig& fresh) {
  std::vector<std::string> keys;
  RoomConfig all = running;
  take_live_parts(&all, fresh);
  for (const ConfigPart& part : kFixedParts) {
    RoomConfig probe = running;
    part.take(&probe, fresh);
    if (!(probe == running)) keys.emplace_back(part.key);
    part.take(&all, fresh);
  }
  HOI_CHECK_MSG(all == fresh, "a RoomConfig field belongs to no part of restart_required()");
  return keys;
}

RoomConfig with_live_parts(const RoomConfig& running, const RoomConfig& fresh) {
  RoomConfig out = running;
  take_live_parts(&out, fresh);
  return out;
}

namespace {

// Thrown inside the parser only, turned into a Status at its edge.
struct ConfigError {
  std::string message;
};

std::string where(const std::string& path, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return path;
  return path + " (line " + std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1) + ")";
}

[[noreturn]] void fail(const std::string& path, const YAML::Node& node, const std::string& what) {
  throw ConfigError{where(path, node) + ": " + what};
}

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

void expect_map(const YAML::Node& node, const std::string& path) {
  if (!node.IsMap()) fail(path.empty() ? "(top level)" : path, node, "must be a mapping of keys to values");
}

void check_keys(const YAML::Node& node, const std::string& path, std::initializer_list<const char*> allowed) {
  expect_map(node, path);
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(join(path, key), kv.first, "unknown key (allowed here: " + list + ")");
    }
  }
}

template <typename T>
T scalar(const YAML::Node& node, const std::string& path, const char* type_name) {
  if (!node.IsScalar()) fail(path, node, std::string("must be ") + type_name);
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(path, node, std::string("must be ") + type_name + ", got '" + node.Scalar() + "'");
  }
}

template <typename T>
void read(const YAML::Node& parent, const char* key, const std::string& path, T* out, const char* type_name) {
  const YAML::Node n = parent[key];
  if (!n || n.IsNull()) return;
  *out = scalar<T>(n, join(path, key), type_name);
}

void read_string(const YAML::Node& p, const char* key, const std::string& path, std::string* out) {
  read(p, key, path, out, "a string");
}
void read_double(const YAML::Node& p, const char* key, const std::string& path, double* out, double lo, double hi) {
  read(p, key, path, out, "a number");
  if (!(*out >= lo && *out <= hi)) {
    fail(join(path, key), p[key], "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}
void read_int(const YAML::Node& p, const char* key, const std::string& path, int* out, int lo, int hi) {
  read(p, key, path, out, "an integer");
  if (*out < lo || *out > hi) {
    fail(join(path, key), p[key], "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}
void read_bool(const YAML::Node& p, const char* key, const std::string& path, bool* out) {
  read(p, key, path, out, "true or false");
}

// "host:port", "[v6]:port", "" (disabled).
Endpoint parse_endpoint(const YAML::Node& parent, const char* key, const std::string& path, Endpoint def) {
  const YAML::Node n = parent[key];
  if (!n) return def;
  if (n.IsNull()) return Endpoint{};
  const std::string p = join(path, key);
  const std::string text = scalar<std::string>(n, p, "HOST:PORT or empty");
  Endpoint e;
  if (text.empty()) return e;
  std::string host, port;
  if (text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      fail(p, n, "must be HOST:PORT or [IPV6]:PORT, got '" + text + "'");
    }
    host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || text.find(':') != colon) fail(p, n, "must be HOST:PORT or [IPV6]:PORT, got '" + text + "'");
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  char* end = nullptr;
  const long v = std::strtol(port.c_str(), &end, 10);
  if (host.empty() || port.empty() || *end != '\0' || v < 0 || v > 65535) {
    fail(p, n, "must be HOST:PORT with a port in 0..65535, got '" + text + "'");
  }
  e.enabled = true;
  e.host = host;
  e.port = static_cast<std::uint16_t>(v);
  return e;
}

FloorPose parse_floor_pose(const YAML::Node& parent, const char* key, const std::string& path) {
  FloorPose pose;
  const YAML::Node n = parent[key];
  if (!n || n.IsNull()) return pose;
  const std::string p = join(path, key);
  check_keys(n, p, {"position", "yaw_deg"});
  if (const YAML::Node pos = n["position"]; pos && !pos.IsNull()) {
    if (!pos.IsSequence() || pos.size() != 3) fail(join(p, "position"), pos, "must be [x, y, z] in metres");
    for (std::size_t k = 0; k < 3; ++k) {
      pose.position[static_cast<int>(k)] =
          scalar<double>(pos[k], join(p, "position") + "[" + std::to_string(k) + "]", "a number");
    }
    if (!pose.position.allFinite() || pose.position.norm() > 1000.0) fail(join(p, "position"), pos, "must be finite and within 1 km");
  }
  read_double(n, "yaw_deg", p, &pose.yaw_deg, -360.0, 360.0);
  return pose;
}

std::string resolve(const std::string& base_dir, const std::string& file) {
  if (file.empty()) return file;
  const fs::path f(file);
  return (f.is_absolute() ? f : fs::path(base_dir) / f).lexically_normal().string();
}

void check_readable(const std::string& path, const YAML::Node& node, const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(path, node, "file '" + file + "' does not exist or cannot be read");
}

void check_id(const YAML::Node& node, const std::string& path, const std::string& id) {
  if (!proto::valid_name(id)) fail(path, node, "must be 1-64 characters of [A-Za-z0-9_.-], got '" + id + "'");
}

RoomConfig parse(const YAML::Node& root, const std::string& base_dir, bool check_files) {
  RoomConfig c;
  if (!root || root.IsNull()) return c;
  check_keys(root, "", {"room", "listen", "http", "store", "log", "threads", "objects", "pairs", "performers", "limits",
                        "auth", "jobs", "tls"});
  read_string(root, "room", "", &c.room);
  check_id(root["room"], "room", c.room);

  if (const YAML::Node l = root["listen"]; l && !l.IsNull()) {
    check_keys(l, "listen", {"ingest_tcp", "ingest_udp", "subscribe_tcp", "http"});
    c.ingest_tcp = parse_endpoint(l, "ingest_tcp", "listen", c.ingest_tcp);
    c.ingest_udp = parse_endpoint(l, "ingest_udp", "listen", c.ingest_udp);
    c.subscribe_tcp = parse_endpoint(l, "subscribe_tcp", "listen", c.subscribe_tcp);
    c.http = parse_endpoint(l, "http", "listen", c.http);
  }
  if (const YAML::Node h = root["http"]; h && !h.IsNull()) {
    check_keys(h, "http", {"web_root"});
    read_string(h, "web_root", "http", &c.web_root);
    c.web_root = resolve(base_dir, c.web_root);
    if (check_files && !c.web_root.empty()) {
      std::error_code ec;
      if (!fs::is_directory(c.web_root, ec)) {
        fail("http.web_root", h["web_root"], "directory '" + c.web_root + "' does not exist");
      }
    }
  }
  read_string(root, "store", "", &c.store);
  if (c.store.empty()) fail("store", root["store"], "must name a directory");
  c.store = resolve(base_dir, c.store);

  if (const YAML::Node l = root["log"]; l && !l.IsNull()) {
    check_keys(l, "log", {"level", "file", "max_file_bytes", "max_files"});
    read_string(l, "level", "log", &c.log.level);
    static const std::set<std::string> levels = {"trace", "debug", "info", "warn", "error", "off"};
    if (levels.count(c.log.level) == 0) fail("log.level", l["level"], "must be trace, debug, info, warn, error or off");
    read_string(l, "file", "log", &c.log.file);
    c.log.file = resolve(base_dir, c.log.file);
    double bytes = static_cast<double>(c.log.max_file_bytes);
    read_double(l, "max_file_bytes", "log", &bytes, 4096, 1e12);
    c.log.max_file_bytes = static_cast<std::size_t>(bytes);
    read_int(l, "max_files", "log", &c.log.max_files, 1, 1000);
  }
  if (const YAML::Node t = root["threads"]; t && !t.IsNull()) {
    check_keys(t, "threads", {"io", "workers"});
    read_int(t, "io", "threads", &c.io_threads, 1, 64);
    read_int(t, "workers", "threads", &c.worker_threads, 0, 256);
  }

  if (const YAML::Node objs = root["objects"]; objs && !objs.IsNull()) {
    if (!objs.IsSequence()) fail("objects", objs, "must be a list");
    for (std::size_t i = 0; i < objs.size(); ++i) {
      const std::string p = "objects[" + std::to_string(i) + "]";
      const YAML::Node o = objs[i];
      check_keys(o, p, {"id", "mesh", "room_from_object"});
      ObjectConfig oc;
      read_string(o, "id", p, &oc.id);
      check_id(o["id"] ? o["id"] : o, join(p, "id"), oc.id);
      if (c.find_object(oc.id) != nullptr) fail(join(p, "id"), o["id"], "object '" + oc.id + "' is defined twice");
      read_string(o, "mesh", p, &oc.mesh);
      oc.mesh = resolve(base_dir, oc.mesh);
      if (check_files && !oc.mesh.empty()) check_readable(join(p, "mesh"), o["mesh"], oc.mesh);
      oc.room_from_object = parse_floor_pose(o, "room_from_object", p);
      c.objects.push_back(oc);
    }
  }
  if (const YAML::Node pairs = root["pairs"]; pairs && !pairs.IsNull()) {
    if (!pairs.IsSequence()) fail("pairs", pairs, "must be a list");
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const std::string p = "pairs[" + std::to_string(i) + "]";
      const YAML::Node n = pairs[i];
      check_keys(n, p, {"id", "map", "target_object", "source_object", "capture_from_source", "preset", "follow",
                        "contact_distance_m", "smoothness", "latest_frame_wins"});
      PairConfig pc;
      read_string(n, "id", p, &pc.id);
      check_id(n["id"] ? n["id"] : n, join(p, "id"), pc.id);
      if (c.find_pair(pc.id) != nullptr) fail(join(p, "id"), n["id"], "pair '" + pc.id + "' is defined twice");
      read_string(n, "map", p, &pc.map);
      if (pc.map.empty()) fail(join(p, "map"), n["map"] ? n["map"] : n, "is required: the pair's .hoimap file");
      pc.map = resolve(base_dir, pc.map);
      if (check_files) check_readable(join(p, "map"), n["map"], pc.map);
      read_string(n, "target_object", p, &pc.target_object);
      if (!pc.target_object.empty() && c.find_object(pc.target_object) == nullptr) {
        fail(join(p, "target_object"), n["target_object"], "names no object in 'objects'");
      }
      read_string(n, "source_object", p, &pc.source_object);
      pc.capture_from_source = parse_floor_pose(n, "capture_from_source", p);
      read_string(n, "preset", p, &pc.preset);
      if (pc.preset != "chair" && pc.preset != "bike" && pc.preset != "hand-glass") {
        fail(join(p, "preset"), n["preset"], "must be chair, bike or hand-glass");
      }
      read_double(n, "follow", p, &pc.follow, 1e-3, 1.0);
      read_double(n, "contact_distance_m", p, &pc.contact_distance_m, 0.0, 1.0);
      read_string(n, "smoothness", p, &pc.smoothness);
      if (pc.smoothness != "follow-person" && pc.smoothness != "paper") {
        fail(join(p, "smoothness"), n["smoothness"], "must be follow-person or paper");
      }
      read_bool(n, "latest_frame_wins", p, &pc.latest_frame_wins);
      c.pairs.push_back(pc);
    }
  }
  if (const YAML::Node perf = root["performers"]; perf && !perf.IsNull()) {
    if (!perf.IsSequence()) fail("performers", perf, "must be a list");
    for (std::size_t i = 0; i < perf.size(); ++i) {
      const std::string p = "performers[" + std::to_string(i) + "]";
      const YAML::Node n = perf[i];
      check_keys(n, p, {"name", "pair"});
      PerformerConfig pc;
      read_string(n, "name", p, &pc.name);
      check_id(n["name"] ? n["name"] : n, join(p, "name"), pc.name);
      for (const PerformerConfig& other : c.performers) {
        if (other.name == pc.name) fail(join(p, "name"), n["name"], "performer '" + pc.name + "' is assigned twice");
      }
      read_string(n, "pair", p, &pc.pair);
      if (c.find_pair(pc.pair) == nullptr) fail(join(p, "pair"), n["pair"] ? n["pair"] : n, "names no pair in 'pairs'");
      c.performers.push_back(pc);
    }
  }
  if (const YAML::Node a = root["auth"]; a && !a.IsNull()) {
    check_keys(a, "auth", {"admin_token_file", "rig_token_file", "subscriber_token_file", "allow_open"});
    for (auto [key, field] : {std::pair{"admin_token_file", &c.auth.admin_token_file},
                              std::pair{"rig_token_file", &c.auth.rig_token_file},
                              std::pair{"subscriber_token_file", &c.auth.subscriber_token_file}}) {
      read_string(a, key, "auth", field);
      *field = resolve(base_dir, *field);
      if (check_files && !field->empty()) check_readable(std::string("auth.") + key, a[key], *field);
    }
    read_bool(a, "allow_open", "auth", &c.auth.allow_open);
  }
  if (const YAML::Node t = root["tls"]; t && !t.IsNull()) {
    check_keys(t, "tls", {"cert_file", "key_file", "listeners"});
    read_string(t, "cert_file", "tls", &c.tls.cert_file);
    read_string(t, "key_file", "tls", &c.tls.key_file);
    c.tls.cert_file = resolve(base_dir, c.tls.cert_file);
    c.tls.key_file = resolve(base_dir, c.tls.key_file);
    if (c.tls.cert_file.empty() != c.tls.key_file.empty()) {
      fail(c.tls.cert_file.empty() ? "tls.cert_file" : "tls.key_file", t, "give both cert_file and key_file");
    }
    if (check_files && !c.tls.cert_file.empty()) {
      check_readable("tls.cert_file", t["cert_file"], c.tls.cert_file);
      check_readable("tls.key_file", t["key_file"], c.tls.key_file);
    }
    if (const YAML::Node l = t["listeners"]; l) {
      if (!l.IsSequence()) fail("tls.listeners", l, "must be a list of ingest_tcp, subscribe_tcp, http");
      c.tls.listeners.clear();
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string name = scalar<std::string>(l[i], "tls.listeners[" + std::to_string(i) + "]", "a string");
        if (name != "ingest_tcp" && name != "subscribe_tcp" && name != "http") {
          fail("tls.listeners[" + std::to_string(i) + "]", l[i], "must be ingest_tcp, subscribe_tcp or http");
        }
        c.tls.listeners.push_back(name);
      }
    }
  }
  if (const YAML::Node j = root["jobs"]; j && !j.IsNull()) {
    check_keys(j, "jobs", {"preprocess", "time_limit_s", "nice", "max_queued"});
    read_string(j, "preprocess", "jobs", &c.jobs.preprocess);
    c.jobs.preprocess = resolve(base_dir, c.jobs.preprocess);
    if (check_files && !c.jobs.preprocess.empty()) check_readable("jobs.preprocess", j["preprocess"], c.jobs.preprocess);
    read_double(j, "time_limit_s", "jobs", &c.jobs.time_limit_s, 1.0, 86400.0);
    read_int(j, "nice", "jobs", &c.jobs.nice, 0, 19);
    read_int(j, "max_queued", "jobs", &c.jobs.max_queued, 0, 1000);
  }
  if (const YAML::Node l = root["limits"]; l && !l.IsNull()) {
    check_keys(l, "limits", {"max_connections", "max_message_bytes", "idle_timeout_s", "subscriber_queue",
                             "performer_linger_s", "frame_queue", "max_performers", "send_buffer_bytes",
                             "max_connections_per_address", "max_frame_rate_hz"});
    read_int(l, "max_connections", "limits", &c.limits.max_connections, 1, 100000);
    int bytes = static_cast<int>(c.limits.max_message_bytes);
    read_int(l, "max_message_bytes", "limits", &bytes, 1024, 64 << 20);
    c.limits.max_message_bytes = static_cast<std::size_t>(bytes);
    read_double(l, "idle_timeout_s", "limits", &c.limits.idle_timeout_s, 0.1, 86400.0);
    read_int(l, "subscriber_queue", "limits", &c.limits.subscriber_queue, 1, 100000);
    read_double(l, "performer_linger_s", "limits", &c.limits.performer_linger_s, 0.0, 86400.0);
    read_int(l, "frame_queue", "limits", &c.limits.frame_queue, 1, 100000);
    read_int(l, "max_performers", "limits", &c.limits.max_performers, 1, 100000);
    read_int(l, "send_buffer_bytes", "limits", &c.limits.send_buffer_bytes, 0, 64 << 20);
    read_int(l, "max_connections_per_address", "limits", &c.limits.max_connections_per_address, 0, 100000);
    read_double(l, "max_frame_rate_hz", "limits", &c.limits.max_frame_rate_hz, 0.0, 100000.0);
  }
  // Open rig/subscriber access only where nobody else can reach it, or when asked for.
  auto loopback = [](const Endpoint& e) {
    return !e.enabled || e.host == "127.0.0.1" || e.host == "::1" || e.host == "localhost";
  };
  if (!c.auth.allow_open) {
    if (c.auth.rig_token_file.empty() && (!loopback(c.ingest_tcp) || !loopback(c.ingest_udp) || !loopback(c.http))) {
      fail("auth.rig_token_file", root["auth"] ? root["auth"] : root,
           "is required when ingest listeners are not on loopback (or set auth.allow_open: true)");
    }
    if (c.auth.subscriber_token_file.empty() && (!loopback(c.subscribe_tcp) || !loopback(c.http))) {
      fail("auth.subscriber_token_file", root["auth"] ? root["auth"] : root,
           "is required when subscriber listeners are not on loopback (or set auth.allow_open: true)");
    }
  }
  return c;
}

}  // namespace

Result<RoomConfig> parse_room_config(std::string_view text, const std::string& base_dir,
                                     const std::string& source_name, bool check_files) {
  try {
    const YAML::Node root = YAML::Load(std::string(text));
    RoomConfig c = parse(root, base_dir, check_files);
    c.source_path = source_name;
    return c;
  } catch (const ConfigError& e) {
    return invalid_argument(source_name + ": " + e.message);
  } catch (const YAML::Exception& e) {
    return invalid_argument(source_name + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                            std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

Result<RoomConfig> load_room_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("config file " + path + " does not exist or cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string base = fs::absolute(fs::path(path)).parent_path().string();
  return parse_room_config(ss.str(), base, path);
}

std::string embedded_default_config(const std::string& store) {
  std::string text = R"(# The embedded default room: two template chairs, built into @STORE@/demo on first start.
room: demo
listen:
  ingest_tcp: 127.0.0.1:7400
  ingest_udp: 127.0.0.1:7401
  subscribe_tcp: 127.0.0.1:7402
  http: 127.0.0.1:7480
store: @STORE@
objects:
  - id: local_chair
    mesh: @STORE@/demo/local_chair.obj
pairs:
  - id: demo_chairs
    map: @STORE@/demo/demo_chairs.hoimap
    target_object: local_chair
    source_object: template chair (seat 0.45 m)
    preset: chair
)";
  for (std::size_t at = 0; (at = text.find("@STORE@", at)) != std::string::npos; at += store.size()) {
    text.replace(at, 7, store);
  }
  return text;
}

}  // namespace hoi::srv
