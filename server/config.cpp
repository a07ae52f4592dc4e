#include "server/config.h"

#include <boost/asio/ip/address.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include "core/common/check.h"
#include "core/retarget/preset.h"
#include "core/yaml/yaml_reader.h"
#include "protocol/codec.h"
#include "protocol/host_port.h"

namespace hoi::srv {

namespace fs = std::filesystem;

std::string Endpoint::to_string() const { return wire::HostPort{host, port}.to_string(); }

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
    {"inputs.vmc", [](RoomConfig* t, const RoomConfig& f) { t->vmc_input = f.vmc_input; }},
};

void take_live_parts(RoomConfig* to, const RoomConfig& from) {
  to->objects = from.objects;
  to->pairs = from.pairs;
  to->performers = from.performers;
  to->vmc_receivers = from.vmc_receivers;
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

using yaml::Reader;

std::string join(const std::string& path, const std::string& key) {
  return Reader::join(path, key);
}

// The node itself when present, else `parent`: where a message about a missing key points.
YAML::Node at(const YAML::Node& node, const YAML::Node& parent) { return node ? node : parent; }

// A present, non-null section (`key: ~` means "the defaults", as an absent one).
bool present(const YAML::Node& node) { return node && !node.IsNull(); }

// "host:port", "[v6]:port", "" (disabled); `def` when absent.
Endpoint read_endpoint(Reader& r, const YAML::Node& parent, const char* key,
                       const std::string& path, Endpoint def) {
  const YAML::Node n = parent[key];
  if (!n) return def;
  if (n.IsNull()) return Endpoint{};
  const std::string p = join(path, key);
  std::string text;
  if (!r.text(n, p, &text)) return def;
  if (text.empty()) return Endpoint{};
  auto e = wire::parse_host_port(text, wire::PortZero::kAllowed);
  if (!e.ok()) {
    r.error(n.Mark(), p, e.status().message());
    return def;
  }
  return Endpoint{true, e->host, e->port};
}

FloorPose read_floor_pose(Reader& r, const YAML::Node& parent, const char* key,
                          const std::string& path) {
  FloorPose pose;
  const YAML::Node n = parent[key];
  if (!present(n)) return pose;
  const std::string p = join(path, key);
  if (!r.expect_map(n, p, {"position", "yaw_deg"})) return pose;
  if (const YAML::Node pos = n["position"]; present(pos)) {
    Vec3 v;
    if (r.vec3(pos, join(p, "position"), &v)) {
      if (v.norm() > 1000.0) {
        r.error(pos.Mark(), join(p, "position"), "must be within 1 km of the origin (metres)");
      } else {
        pose.position = v;
      }
    }
  }
  r.number(n["yaw_deg"], join(p, "yaw_deg"), -360.0, 360.0, &pose.yaw_deg);
  return pose;
}

std::string resolve(const std::string& base_dir, const std::string& file) {
  if (file.empty()) return file;
  const fs::path f(file);
  return (f.is_absolute() ? f : fs::path(base_dir) / f).lexically_normal().string();
}

// A path key: read, resolved against the config's directory, and (when asked) checked.
void read_file_path(Reader& r, const YAML::Node& parent, const char* key, const std::string& path,
                    const std::string& base_dir, bool check, std::string* out) {
  const YAML::Node n = parent[key];
  if (!present(n) || !r.text(n, join(path, key), out)) return;
  *out = resolve(base_dir, *out);
  if (check && !out->empty()) {
    std::ifstream in(*out, std::ios::binary);
    if (!in)
      r.missing_file(n.Mark(), join(path, key),
                     "file '" + *out + "' does not exist or cannot be read");
  }
}

void check_id(Reader& r, const YAML::Node& node, const std::string& path, const std::string& id) {
  if (!wire::valid_name(id))
    r.error(node.Mark(), path, "must be 1-64 characters of [A-Za-z0-9_.-], got '" + id + "'");
}

// A string key that must be one of `allowed`.
void read_choice(Reader& r, const YAML::Node& node, const std::string& path,
                 std::initializer_list<std::string_view> allowed, std::string* out) {
  std::string v;
  if (!r.string(node, path, &v)) return;
  for (std::string_view a : allowed) {
    if (a == v) {
      *out = v;
      return;
    }
  }
  std::string list;
  for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  r.error(node.Mark(), path, "must be one of " + list + ", got '" + v + "'");
}

void read_objects(Reader& r, const YAML::Node& objs, const std::string& base_dir, bool check_files,
                  RoomConfig* c) {
  if (!objs.IsSequence()) {
    r.error(objs.Mark(), "objects", "expected a list of objects, got " + Reader::describe(objs));
    return;
  }
  for (std::size_t i = 0; i < objs.size(); ++i) {
    const std::string p = "objects[" + std::to_string(i) + "]";
    const YAML::Node o = objs[i];
    if (!r.expect_map(o, p, {"id", "mesh", "room_from_object"})) continue;
    ObjectConfig oc;
    r.text(o["id"], join(p, "id"), &oc.id);
    check_id(r, at(o["id"], o), join(p, "id"), oc.id);
    if (c->find_object(oc.id) != nullptr)
      r.error(at(o["id"], o).Mark(), join(p, "id"), "object '" + oc.id + "' is defined twice");
    read_file_path(r, o, "mesh", p, base_dir, check_files, &oc.mesh);
    oc.room_from_object = read_floor_pose(r, o, "room_from_object", p);
    c->objects.push_back(oc);
  }
}

void read_pairs(Reader& r, const YAML::Node& pairs, const std::string& base_dir, bool check_files,
                RoomConfig* c) {
  if (!pairs.IsSequence()) {
    r.error(pairs.Mark(), "pairs", "expected a list of pairs, got " + Reader::describe(pairs));
    return;
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const std::string p = "pairs[" + std::to_string(i) + "]";
    const YAML::Node n = pairs[i];
    if (!r.expect_map(
            n, p,
            {"id", "map", "target_object", "source_object", "capture_from_source", "preset",
             "follow", "contact_distance_m", "smoothness", "latest_frame_wins"})) {
      continue;
    }
    PairConfig pc;
    r.text(n["id"], join(p, "id"), &pc.id);
    check_id(r, at(n["id"], n), join(p, "id"), pc.id);
    if (c->find_pair(pc.id) != nullptr)
      r.error(at(n["id"], n).Mark(), join(p, "id"), "pair '" + pc.id + "' is defined twice");
    if (!present(n["map"])) {
      r.error(n.Mark(), join(p, "map"), "is required: the pair's .hoimap file");
    } else {
      read_file_path(r, n, "map", p, base_dir, check_files, &pc.map);
    }
    r.text(n["target_object"], join(p, "target_object"), &pc.target_object);
    if (!pc.target_object.empty() && c->find_object(pc.target_object) == nullptr) {
      r.error(n["target_object"].Mark(), join(p, "target_object"), "names no object in 'objects'");
    }
    r.text(n["source_object"], join(p, "source_object"), &pc.source_object);
    pc.capture_from_source = read_floor_pose(r, n, "capture_from_source", p);
    if (std::string preset; r.string(n["preset"], join(p, "preset"), &preset)) {
      if (retarget::find_preset(preset).ok()) {
        pc.preset = preset;
      } else {
        r.error(n["preset"].Mark(), join(p, "preset"),
                "must be one of " + retarget::preset_names() + ", got '" + preset + "'");
      }
    }
    r.number(n["follow"], join(p, "follow"), 1e-3, 1.0, &pc.follow);
    r.number(n["contact_distance_m"], join(p, "contact_distance_m"), 0.0, 1.0,
             &pc.contact_distance_m);
    read_choice(r, n["smoothness"], join(p, "smoothness"), {"follow-person", "paper"},
                &pc.smoothness);
    r.boolean(n["latest_frame_wins"], join(p, "latest_frame_wins"), &pc.latest_frame_wins);
    c->pairs.push_back(pc);
  }
}

void read_performers(Reader& r, const YAML::Node& perf, RoomConfig* c) {
  if (!perf.IsSequence()) {
    r.error(perf.Mark(), "performers",
            "expected a list of {name, pair}, got " + Reader::describe(perf));
    return;
  }
  for (std::size_t i = 0; i < perf.size(); ++i) {
    const std::string p = "performers[" + std::to_string(i) + "]";
    const YAML::Node n = perf[i];
    if (!r.expect_map(n, p, {"name", "pair"})) continue;
    PerformerConfig pc;
    r.text(n["name"], join(p, "name"), &pc.name);
    check_id(r, at(n["name"], n), join(p, "name"), pc.name);
    for (const PerformerConfig& other : c->performers) {
      if (other.name == pc.name)
        r.error(at(n["name"], n).Mark(), join(p, "name"),
                "performer '" + pc.name + "' is assigned twice");
    }
    r.text(n["pair"], join(p, "pair"), &pc.pair);
    if (c->find_pair(pc.pair) == nullptr)
      r.error(at(n["pair"], n).Mark(), join(p, "pair"), "names no pair in 'pairs'");
    c->performers.push_back(pc);
  }
}

// An IP address literal (VMC peers are matched and sent to by address; no name lookups).
bool read_ip(Reader& r, const YAML::Node& n, const std::string& path, std::string* out) {
  std::string text;
  if (!r.string(n, path, &text)) return false;
  boost::system::error_code ec;
  boost::asio::ip::make_address(text == "localhost" ? "127.0.0.1" : text, ec);
  if (ec) {
    r.error(n.Mark(), path,
            "must be an IP address (e.g. 127.0.0.1 or 192.168.1.20), got '" + text + "'");
    return false;
  }
  *out = text == "localhost" ? "127.0.0.1" : text;
  return true;
}

void read_port(Reader& r, const YAML::Node& n, const std::string& path, int min,
               std::uint16_t* out) {
  int port = *out;
  if (r.integer(n, path, min, 65535, &port)) *out = static_cast<std::uint16_t>(port);
}

void read_vmc_outputs(Reader& r, const YAML::Node& list, RoomConfig* c) {
  if (!list.IsSequence()) {
    r.error(list.Mark(), "outputs.vmc",
            "expected a list of {host, port, performer}, got " + Reader::describe(list));
    return;
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = "outputs.vmc[" + std::to_string(i) + "]";
    const YAML::Node n = list[i];
    if (!r.expect_map(n, p, {"host", "port", "performer"})) continue;
    VmcReceiverConfig rc;
    if (!present(n["host"])) {
      r.error(n.Mark(), join(p, "host"), "is required: the receiver's IP address");
    } else {
      read_ip(r, n["host"], join(p, "host"), &rc.host);
    }
    if (present(n["port"])) read_port(r, n["port"], join(p, "port"), 1, &rc.port);
    if (!present(n["performer"])) {
      r.error(n.Mark(), join(p, "performer"),
              "is required: the performer whose avatar this receiver gets");
    } else if (r.text(n["performer"], join(p, "performer"), &rc.performer)) {
      check_id(r, n["performer"], join(p, "performer"), rc.performer);
    }
    for (const VmcReceiverConfig& other : c->vmc_receivers) {
      if (other.host == rc.host && other.port == rc.port && !rc.host.empty()) {
        r.error(n.Mark(), p,
                "receiver " + rc.host + ":" + std::to_string(rc.port) + " is listed twice");
      }
    }
    c->vmc_receivers.push_back(rc);
  }
}

void read_vmc_input(Reader& r, const YAML::Node& v, VmcInputConfig* in) {
  if (!r.expect_map(v, "inputs.vmc", {"host", "port", "performers"})) return;
  in->listen.enabled = true;
  if (present(v["host"])) read_ip(r, v["host"], "inputs.vmc.host", &in->listen.host);
  if (present(v["port"])) read_port(r, v["port"], "inputs.vmc.port", 0, &in->listen.port);
  const YAML::Node perf = v["performers"];
  if (!present(perf) || (perf.IsSequence() && perf.size() == 0)) {
    r.error(at(perf, v).Mark(), "inputs.vmc.performers",
            "is required: VMC has no authentication, so each sender is named by its address "
            "(a list of {name, address, port})");
    return;
  }
  if (!perf.IsSequence()) {
    r.error(perf.Mark(), "inputs.vmc.performers",
            "expected a list of {name, address, port}, got " + Reader::describe(perf));
    return;
  }
  for (std::size_t i = 0; i < perf.size(); ++i) {
    const std::string p = "inputs.vmc.performers[" + std::to_string(i) + "]";
    const YAML::Node n = perf[i];
    if (!r.expect_map(n, p, {"name", "address", "port"})) continue;
    VmcSourceConfig sc;
    if (r.text(n["name"], join(p, "name"), &sc.name)) {
      check_id(r, at(n["name"], n), join(p, "name"), sc.name);
    } else if (!n["name"]) {
      r.error(n.Mark(), join(p, "name"), "is required: the performer this sender drives");
    }
    if (!present(n["address"])) {
      r.error(n.Mark(), join(p, "address"), "is required: the sender's IP address");
    } else {
      read_ip(r, n["address"], join(p, "address"), &sc.address);
    }
    if (present(n["port"])) read_port(r, n["port"], join(p, "port"), 1, &sc.port);
    for (const VmcSourceConfig& other : in->performers) {
      if (!sc.name.empty() && other.name == sc.name) {
        r.error(at(n["name"], n).Mark(), join(p, "name"),
                "performer '" + sc.name + "' is listed twice");
      } else if (!sc.address.empty() && other.address == sc.address &&
                 (other.port == sc.port || other.port == 0 || sc.port == 0)) {
        r.error(n.Mark(), p,
                "sender " + sc.address + (sc.port == 0 ? "" : ":" + std::to_string(sc.port)) +
                    " is also performer '" + other.name + "' (give each a distinct port)");
      }
    }
    in->performers.push_back(sc);
  }
}

void read_tls(Reader& r, const YAML::Node& t, const std::string& base_dir, bool check_files,
              TlsConfig* tls) {
  if (!r.expect_map(t, "tls", {"cert_file", "key_file", "listeners"})) return;
  read_file_path(r, t, "cert_file", "tls", base_dir, false, &tls->cert_file);
  read_file_path(r, t, "key_file", "tls", base_dir, false, &tls->key_file);
  if (tls->cert_file.empty() != tls->key_file.empty()) {
    r.error(t.Mark(), tls->cert_file.empty() ? "tls.cert_file" : "tls.key_file",
            "give both cert_file and key_file");
  } else if (check_files && !tls->cert_file.empty()) {
    read_file_path(r, t, "cert_file", "tls", base_dir, true, &tls->cert_file);
    read_file_path(r, t, "key_file", "tls", base_dir, true, &tls->key_file);
  }
  if (const YAML::Node l = t["listeners"]; l) {
    if (!l.IsSequence()) {
      r.error(l.Mark(), "tls.listeners",
              "expected a list of ingest_tcp, subscribe_tcp, http, got " + Reader::describe(l));
      return;
    }
    tls->listeners.clear();
    for (std::size_t i = 0; i < l.size(); ++i) {
      std::string name;
      read_choice(r, l[i], "tls.listeners[" + std::to_string(i) + "]",
                  {"ingest_tcp", "subscribe_tcp", "http"}, &name);
      if (!name.empty()) tls->listeners.push_back(name);
    }
  }
}

void read_limits(Reader& r, const YAML::Node& l, LimitsConfig* limits) {
  if (!r.expect_map(l, "limits",
                    {"max_connections", "max_message_bytes", "idle_timeout_s", "subscriber_queue",
                     "performer_linger_s", "frame_queue", "max_performers", "send_buffer_bytes",
                     "max_connections_per_address", "max_frame_rate_hz"})) {
    return;
  }
  r.integer(l["max_connections"], "limits.max_connections", 1, 100000, &limits->max_connections);
  int bytes = static_cast<int>(limits->max_message_bytes);
  if (r.integer(l["max_message_bytes"], "limits.max_message_bytes", 1024, 64 << 20, &bytes)) {
    limits->max_message_bytes = static_cast<std::size_t>(bytes);
  }
  r.number(l["idle_timeout_s"], "limits.idle_timeout_s", 0.1, 86400.0, &limits->idle_timeout_s);
  r.integer(l["subscriber_queue"], "limits.subscriber_queue", 1, 100000, &limits->subscriber_queue);
  r.number(l["performer_linger_s"], "limits.performer_linger_s", 0.0, 86400.0,
           &limits->performer_linger_s);
  r.integer(l["frame_queue"], "limits.frame_queue", 1, 100000, &limits->frame_queue);
  r.integer(l["max_performers"], "limits.max_performers", 1, 100000, &limits->max_performers);
  r.integer(l["send_buffer_bytes"], "limits.send_buffer_bytes", 0, 64 << 20,
            &limits->send_buffer_bytes);
  r.integer(l["max_connections_per_address"], "limits.max_connections_per_address", 0, 100000,
            &limits->max_connections_per_address);
  r.number(l["max_frame_rate_hz"], "limits.max_frame_rate_hz", 0.0, 100000.0,
           &limits->max_frame_rate_hz);
}

RoomConfig parse(Reader& r, const YAML::Node& root, const std::string& base_dir, bool check_files) {
  RoomConfig c;
  if (!present(root)) return c;
  if (!r.expect_map(root, "",
                    {"room", "listen", "http", "store", "log", "threads", "objects", "pairs",
                     "performers", "limits", "auth", "jobs", "tls", "inputs", "outputs"})) {
    return c;
  }
  if (r.text(root["room"], "room", &c.room)) check_id(r, root["room"], "room", c.room);

  if (const YAML::Node l = root["listen"];
      present(l) &&
      r.expect_map(l, "listen", {"ingest_tcp", "ingest_udp", "subscribe_tcp", "http"})) {
    c.ingest_tcp = read_endpoint(r, l, "ingest_tcp", "listen", c.ingest_tcp);
    c.ingest_udp = read_endpoint(r, l, "ingest_udp", "listen", c.ingest_udp);
    c.subscribe_tcp = read_endpoint(r, l, "subscribe_tcp", "listen", c.subscribe_tcp);
    c.http = read_endpoint(r, l, "http", "listen", c.http);
  }
  if (const YAML::Node h = root["http"]; present(h) && r.expect_map(h, "http", {"web_root"})) {
    read_file_path(r, h, "web_root", "http", base_dir, false, &c.web_root);
    std::error_code ec;
    if (check_files && !c.web_root.empty() && !fs::is_directory(c.web_root, ec)) {
      r.missing_file(h["web_root"].Mark(), "http.web_root",
                     "directory '" + c.web_root + "' does not exist");
    }
  }
  if (present(root["store"])) {
    std::string store;
    if (r.string(root["store"], "store", &store)) c.store = store;
  } else if (root["store"]) {
    r.error(root["store"].Mark(), "store", "must name a directory");
  }
  c.store = resolve(base_dir, c.store);

  if (const YAML::Node l = root["log"];
      present(l) && r.expect_map(l, "log", {"level", "file", "max_file_bytes", "max_files"})) {
    read_choice(r, l["level"], "log.level", {"trace", "debug", "info", "warn", "error", "off"},
                &c.log.level);
    read_file_path(r, l, "file", "log", base_dir, false, &c.log.file);
    double bytes = static_cast<double>(c.log.max_file_bytes);
    if (r.number(l["max_file_bytes"], "log.max_file_bytes", 4096, 1e12, &bytes)) {
      c.log.max_file_bytes = static_cast<std::size_t>(bytes);
    }
    r.integer(l["max_files"], "log.max_files", 1, 1000, &c.log.max_files);
  }
  if (const YAML::Node t = root["threads"];
      present(t) && r.expect_map(t, "threads", {"io", "workers"})) {
    r.integer(t["io"], "threads.io", 1, 64, &c.io_threads);
    r.integer(t["workers"], "threads.workers", 0, 256, &c.worker_threads);
  }
  if (const YAML::Node objs = root["objects"]; present(objs))
    read_objects(r, objs, base_dir, check_files, &c);
  if (const YAML::Node pairs = root["pairs"]; present(pairs))
    read_pairs(r, pairs, base_dir, check_files, &c);
  if (const YAML::Node perf = root["performers"]; present(perf)) read_performers(r, perf, &c);
  if (const YAML::Node a = root["auth"];
      present(a) &&
      r.expect_map(a, "auth",
                   {"admin_token_file", "rig_token_file", "subscriber_token_file", "allow_open"})) {
    read_file_path(r, a, "admin_token_file", "auth", base_dir, check_files,
                   &c.auth.admin_token_file);
    read_file_path(r, a, "rig_token_file", "auth", base_dir, check_files, &c.auth.rig_token_file);
    read_file_path(r, a, "subscriber_token_file", "auth", base_dir, check_files,
                   &c.auth.subscriber_token_file);
    r.boolean(a["allow_open"], "auth.allow_open", &c.auth.allow_open);
  }
  if (const YAML::Node t = root["tls"]; present(t)) read_tls(r, t, base_dir, check_files, &c.tls);
  if (const YAML::Node j = root["jobs"];
      present(j) && r.expect_map(j, "jobs", {"preprocess", "time_limit_s", "nice", "max_queued"})) {
    read_file_path(r, j, "preprocess", "jobs", base_dir, check_files, &c.jobs.preprocess);
    r.number(j["time_limit_s"], "jobs.time_limit_s", 1.0, 86400.0, &c.jobs.time_limit_s);
    r.integer(j["nice"], "jobs.nice", 0, 19, &c.jobs.nice);
    r.integer(j["max_queued"], "jobs.max_queued", 0, 1000, &c.jobs.max_queued);
  }
  if (const YAML::Node l = root["limits"]; present(l)) read_limits(r, l, &c.limits);
  if (const YAML::Node in = root["inputs"]; present(in) && r.expect_map(in, "inputs", {"vmc"})) {
    if (const YAML::Node v = in["vmc"]; present(v)) read_vmc_input(r, v, &c.vmc_input);
  }
  if (const YAML::Node out = root["outputs"];
      present(out) && r.expect_map(out, "outputs", {"vmc"})) {
    if (const YAML::Node v = out["vmc"]; present(v)) read_vmc_outputs(r, v, &c);
  }
  // Open rig/subscriber access only where nobody else can reach it, or when asked for.
  auto loopback = [](const Endpoint& e) {
    return !e.enabled || e.host == "127.0.0.1" || e.host == "::1" || e.host == "localhost";
  };
  if (!c.auth.allow_open) {
    const YAML::Node auth = at(root["auth"], root);
    if (c.auth.rig_token_file.empty() &&
        (!loopback(c.ingest_tcp) || !loopback(c.ingest_udp) || !loopback(c.http))) {
      r.error(
          auth.Mark(), "auth.rig_token_file",
          "is required when ingest listeners are not on loopback (or set auth.allow_open: true)");
    }
    if (c.auth.subscriber_token_file.empty() && (!loopback(c.subscribe_tcp) || !loopback(c.http))) {
      r.error(auth.Mark(), "auth.subscriber_token_file",
              "is required when subscriber listeners are not on loopback (or set auth.allow_open: "
              "true)");
    }
  }
  return c;
}

}  // namespace

Result<RoomConfig> parse_room_config(std::string_view text, const std::string& base_dir,
                                     const std::string& source_name, bool check_files) {
  Reader r(source_name);
  HOI_ASSIGN_OR_RETURN(const YAML::Node root, load_yaml(r, std::string(text)));
  RoomConfig c = parse(r, root, base_dir, check_files);
  HOI_RETURN_IF_ERROR(r.status());
  c.source_path = source_name;
  return c;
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
  std::string text =
      R"(# The embedded default room: two template chairs, built into @STORE@/demo on first start.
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
  for (std::size_t at = 0; (at = text.find("@STORE@", at)) != std::string::npos;
       at += store.size()) {
    text.replace(at, 7, store);
  }
  return text;
}

}  // namespace hoi::srv
