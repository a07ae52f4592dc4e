// The viewer's routes: WebRoutes on its own (path rules, content types, cache headers, ETags,
// the room JSON and the mesh endpoint), then the real hoi-serverd serving a web root over
// loopback, with traversal attempts sent as raw request lines (no client library normalizes
// them away) and the not-built 404.
#include "server/web_routes.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hoi/v1/web.pb.h"
#include "tests/server/daemon_harness.h"

namespace hoi::test {
namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;
using srv::WebRoutes;

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A web root like vite's output, plus things that must never be served.
struct WebRoot {
  fs::path dir, outside;
  explicit WebRoot(const std::string& name) {
    const fs::path base =
        fs::temp_directory_path() / ("hoi_web_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(base);
    dir = base / "web";
    outside = base / "secret.txt";
    write_file(dir / "index.html", "<!doctype html><title>hoi</title>");
    write_file(dir / "assets" / "index-abc123.js", "console.log('hoi');");
    write_file(dir / "assets" / "index-abc123.css", "body{}");
    write_file(dir / "assets" / "logo.svg", "<svg/>");
    write_file(dir / "data.bin", std::string("\0\1\2", 3));
    write_file(dir / ".hidden", "hidden");
    write_file(outside, "top secret");
    fs::create_symlink(outside, dir / "link.txt");
  }
  ~WebRoot() {
    std::error_code ec;
    fs::remove_all(dir.parent_path(), ec);
  }
  WebRoot(const WebRoot&) = delete;
  WebRoot& operator=(const WebRoot&) = delete;
};

srv::RoomConfig room_with_mesh(const std::string& mesh) {
  srv::RoomConfig c;
  c.room = "webtest";
  srv::ObjectConfig o;
  o.id = "local_chair";
  o.mesh = mesh;
  o.room_from_object.position = Vec3(1.0, 0.0, -0.5);
  o.room_from_object.yaw_deg = 90.0;
  c.objects.push_back(o);
  srv::ObjectConfig bare;
  bare.id = "no_mesh";
  c.objects.push_back(bare);
  srv::PairConfig p;
  p.id = "chairs";
  p.target_object = "local_chair";
  p.source_object = "a \"quoted\" chair\n";
  c.pairs.push_back(p);
  return c;
}

// GET /v1/room's body, parsed (protobuf's JSON mapping, as the viewer reads it).
hoi::v1::RoomView room_view(const std::string& json) {
  hoi::v1::RoomView view;
  const auto st = google::protobuf::util::JsonStringToMessage(json, &view);
  EXPECT_TRUE(st.ok()) << st.message() << "\n" << json;
  return view;
}

// A request through a route table holding `web`'s routes, as the daemon's HTTP session sends
// it (always a response: the optional keeps the tests' `->`).
std::optional<srv::HttpResponse> serve(const WebRoutes& web, const std::string& target, bool head,
                                       const std::string& if_none_match,
                                       http::verb verb = http::verb::get) {
  srv::HttpRouter router;
  web.add_routes(&router);
  srv::HttpRequest req(head ? http::verb::head : verb, target, 11);
  if (!if_none_match.empty()) req.set(http::field::if_none_match, if_none_match);
  return router.respond(req);
}

// "x y z yaw DEG" of an object's placement.
std::string placement(const hoi::v1::RoomObject& o) {
  std::ostringstream s;
  for (const double v : o.room_from_object().position()) s << v << ' ';
  s << "yaw " << o.room_from_object().yaw_deg();
  return s.str();
}

TEST(WebRoutes, SafePathRules) {
  for (const char* ok :
       {"/", "/index.html", "/assets/index-abc123.js", "/a/b/", "/x~y_z-1.2.txt"}) {
    EXPECT_TRUE(WebRoutes::safe_path(ok)) << ok;
  }
  for (const char* bad :
       {"", "index.html", "/..", "/../etc/passwd", "/assets/../../secret.txt", "/./index.html",
        "/.hidden", "//etc/passwd", "/assets//x.js", "/%2e%2e/secret.txt", "/..%2fsecret.txt",
        "/a\\..\\b", "/a b", "/a:b", "/\xc3\xa9", "http://host/index.html", "*"}) {
    EXPECT_FALSE(WebRoutes::safe_path(bad)) << bad;
  }
  EXPECT_FALSE(WebRoutes::safe_path(std::string_view("/a\0b", 4)));
  EXPECT_FALSE(WebRoutes::safe_path("/" + std::string(2000, 'a')));
}

TEST(WebRoutes, ContentTypes) {
  EXPECT_STREQ(WebRoutes::content_type_for("/index.html"), "text/html; charset=utf-8");
  EXPECT_STREQ(WebRoutes::content_type_for("/assets/x.js"), "text/javascript; charset=utf-8");
  EXPECT_STREQ(WebRoutes::content_type_for("/assets/x.CSS"), "text/css; charset=utf-8");
  EXPECT_STREQ(WebRoutes::content_type_for("/a.svg"), "image/svg+xml");
  EXPECT_STREQ(WebRoutes::content_type_for("/a.wasm"), "application/wasm");
  EXPECT_STREQ(WebRoutes::content_type_for("chair.obj"), "model/obj");
  EXPECT_STREQ(WebRoutes::content_type_for("/noext"), "application/octet-stream");
  EXPECT_STREQ(WebRoutes::content_type_for("/dir.d/noext"), "application/octet-stream");
}

TEST(WebRoutes, ServesFilesWithTypesCachingAndEtags) {
  WebRoot root("serve");
  srv::LiveConfig c(room_with_mesh(""));
  const WebRoutes web(&c, root.dir.string(), nullptr);
  EXPECT_TRUE(web.viewer_available());

  auto index = serve(web, "/", false, "");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->result(), http::status::ok);
  EXPECT_EQ(index->body(), "<!doctype html><title>hoi</title>");
  EXPECT_EQ((*index)[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ((*index)[http::field::cache_control], "no-cache");
  EXPECT_EQ((*index)["X-Content-Type-Options"], "nosniff");
  const std::string etag((*index)[http::field::etag]);
  ASSERT_GE(etag.size(), 3u);
  EXPECT_EQ(etag.front(), '"');

  auto same = serve(web, "/index.html?v=1", false, "");
  ASSERT_TRUE(same);
  EXPECT_EQ(same->body(), index->body());

  auto revalidated = serve(web, "/index.html", false, etag);
  ASSERT_TRUE(revalidated);
  EXPECT_EQ(revalidated->result(), http::status::not_modified);
  EXPECT_TRUE(revalidated->body().empty());

  auto js = serve(web, "/assets/index-abc123.js", false, "\"other\"");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->result(), http::status::ok);
  EXPECT_EQ((*js)[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ((*js)[http::field::cache_control], "public, max-age=31536000, immutable");

  auto head = serve(web, "/assets/index-abc123.css", true, "");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->result(), http::status::ok);
  EXPECT_TRUE(head->body().empty());
  EXPECT_EQ((*head)[http::field::content_length], "6");

  auto bin = serve(web, "/data.bin", false, "");
  ASSERT_TRUE(bin);
  EXPECT_EQ(bin->body(), std::string("\0\1\2", 3));
  EXPECT_EQ((*bin)[http::field::content_type], "application/octet-stream");
}

TEST(WebRoutes, RefusesTraversalHiddenFilesAndSymlinks) {
  WebRoot root("refuse");
  srv::LiveConfig c(room_with_mesh(""));
  const WebRoutes web(&c, root.dir.string(), nullptr);
  for (const char* bad :
       {"/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt",
        "/.hidden", "//secret.txt", "/assets\\..\\..\\secret.txt", "/./index.html",
        "http://localhost/index.html"}) {
    auto r = serve(web, bad, false, "");
    ASSERT_TRUE(r) << bad;
    EXPECT_EQ(r->result(), http::status::bad_request) << bad;
    EXPECT_EQ(r->body().find("top secret"), std::string::npos) << bad;
  }
  // A symlink inside the web root is not served (it could point anywhere), nor a directory.
  for (const char* missing : {"/link.txt", "/assets", "/assets/", "/nope.js"}) {
    auto r = serve(web, missing, false, "");
    ASSERT_TRUE(r) << missing;
    EXPECT_EQ(r->result(), http::status::not_found) << missing;
    EXPECT_EQ(r->body().find("top secret"), std::string::npos) << missing;
  }
  // API paths under /v1/ that are not ours are left to the caller.
  EXPECT_EQ(serve(web, "/v1/other", false, "")->result(), http::status::not_found);
  EXPECT_EQ(serve(web, "/assets/x.js", false, "", http::verb::post)->result(),
            http::status::method_not_allowed);
}

TEST(WebRoutes, NotBuiltSays404WithAHint) {
  srv::LiveConfig c(room_with_mesh(""));
  const WebRoutes web(&c, "/nonexistent/hoi/web", nullptr);
  EXPECT_FALSE(web.viewer_available());
  auto r = serve(web, "/", false, "");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->result(), http::status::not_found);
  EXPECT_NE(r->body().find("viewer is not built"), std::string::npos) << r->body();
  EXPECT_NE(r->body().find("http.web_root"), std::string::npos);
  EXPECT_NE(r->body().find("/nonexistent/hoi/web"), std::string::npos);
  // An empty web root (no executable path known) behaves the same.
  const WebRoutes none(&c, "", nullptr);
  EXPECT_EQ(serve(none, "/index.html", false, "")->result(), http::status::not_found);
}

TEST(WebRoutes, RoomJsonAndMeshEndpoint) {
  WebRoot root("mesh");
  const fs::path mesh = root.dir.parent_path() / "chair.obj";
  write_file(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  srv::LiveConfig c(room_with_mesh(mesh.string()));
  const WebRoutes web(&c, root.dir.string(), nullptr);

  auto room = serve(web, "/v1/room", false, "");
  ASSERT_TRUE(room);
  EXPECT_EQ(room->result(), http::status::ok);
  EXPECT_EQ((*room)[http::field::content_type], "application/json");
  const hoi::v1::RoomView j = room_view(room->body());
  EXPECT_EQ(j.room(), "webtest");
  EXPECT_TRUE(j.viewer());
  EXPECT_EQ(j.stream(), "/v1/stream");
  ASSERT_EQ(j.objects_size(), 2);
  EXPECT_EQ(j.objects(0).id(), "local_chair");
  EXPECT_EQ(j.objects(0).mesh_url(), "/v1/objects/local_chair/mesh");
  EXPECT_EQ(j.objects(0).mesh_format(), "obj");
  EXPECT_EQ(placement(j.objects(0)), "1 0 -0.5 yaw 90");
  EXPECT_EQ(j.objects(1).id(), "no_mesh");
  EXPECT_FALSE(j.objects(1).has_mesh_url());
  // The text is JSON-escaped on the way out and back.
  ASSERT_EQ(j.pairs_size(), 1);
  EXPECT_EQ(j.pairs(0).source_object(), "a \"quoted\" chair\n");
  EXPECT_EQ(j.pairs(0).target_object(), "local_chair");
  EXPECT_FALSE(j.pairs(0).loaded());
  // The names the viewer reads (clients/web/src/main.js), an absent mesh as no key.
  for (const char* key :
       {"\"objects\":[", "\"mesh_url\":\"/v1/objects/local_chair/mesh\"", "\"mesh_format\":\"obj\"",
        "\"room_from_object\":{\"position\":[1,0,-0.5],\"yaw_deg\":90}", "\"loaded\":false"}) {
    EXPECT_NE(room->body().find(key), std::string::npos) << key << " in " << room->body();
  }
  EXPECT_EQ(room->body().find("null"), std::string::npos) << room->body();

  auto m = serve(web, "/v1/objects/local_chair/mesh", false, "");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->result(), http::status::ok);
  EXPECT_EQ(m->body(), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ((*m)[http::field::content_type], "model/obj");

  const auto status_of = [&](const char* target) {
    return serve(web, target, false, "")->result();
  };
  EXPECT_EQ(status_of("/v1/objects/no_mesh/mesh"), http::status::not_found);
  EXPECT_NE(serve(web, "/v1/objects/no_mesh/mesh", false, "")->body().find("has no mesh"),
            std::string::npos);
  EXPECT_EQ(status_of("/v1/objects/unknown/mesh"), http::status::not_found);
  EXPECT_EQ(status_of("/v1/objects/../../etc/passwd/mesh"), http::status::not_found);
  EXPECT_EQ(status_of("/v1/objects/local_chair"), http::status::not_found);
  EXPECT_EQ(status_of("/v1/objects//mesh"), http::status::not_found);
  EXPECT_EQ(status_of("/v1/objects/mesh"), http::status::not_found);
}

// /v1/room and the mesh route describe the config in force: a published config (what
// ReloadConfig does) moves the object, takes the mesh of a new object and drops a gone one.
TEST(WebRoutes, FollowsThePublishedConfig) {
  WebRoot root("live");
  const fs::path mesh = root.dir.parent_path() / "live_chair.obj";
  write_file(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const fs::path other = root.dir.parent_path() / "live_other.obj";
  write_file(other, "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n");
  srv::LiveConfig live(room_with_mesh(mesh.string()));
  const WebRoutes web(&live, root.dir.string(), nullptr);
  EXPECT_EQ(placement(room_view(serve(web, "/v1/room", false, "")->body()).objects(0)),
            "1 0 -0.5 yaw 90");

  srv::RoomConfig moved = *live.get();
  moved.objects[0].room_from_object.position = Vec3(2.0, 0.0, 0.25);
  moved.objects[1].mesh = other.string();
  live.publish(moved);
  const hoi::v1::RoomView j = room_view(serve(web, "/v1/room", false, "")->body());
  ASSERT_EQ(j.objects_size(), 2);
  EXPECT_EQ(placement(j.objects(0)), "2 0 0.25 yaw 90");
  EXPECT_EQ(j.objects(1).mesh_url(), "/v1/objects/no_mesh/mesh");
  EXPECT_EQ(serve(web, "/v1/objects/no_mesh/mesh", false, "")->body(),
            "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n");

  moved.objects.erase(moved.objects.begin());
  live.publish(moved);
  const hoi::v1::RoomView gone = room_view(serve(web, "/v1/room", false, "")->body());
  ASSERT_EQ(gone.objects_size(), 1);
  EXPECT_EQ(gone.objects(0).id(), "no_mesh");
  EXPECT_EQ(serve(web, "/v1/objects/local_chair/mesh", false, "")->result(),
            http::status::not_found);
}

// A raw HTTP exchange (the harness's): `request` is sent as is; the whole response comes back.
std::string raw_http(const std::string& host_port, const std::string& request) {
  return http_exchange(host_port, request);
}

std::string get(const std::string& host_port, const std::string& target,
                const std::string& extra = "", const std::string& method = "GET") {
  return raw_http(host_port, method + " " + target +
                                 " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n" + extra + "\r\n");
}

std::string status_line(const std::string& response) {
  return response.substr(0, response.find("\r\n"));
}

TEST(DaemonWeb, ServesTheViewerMeshAndRoomAndRefusesTraversal) {
  WebRoot root("daemon");
  const TestAssets& a = test_assets();
  const std::string yaml =
      "room: webtest\nhttp:\n  web_root: " + root.dir.string() +
      "\nobjects:\n  - id: local_chair\n    mesh: " + a.local_chair +
      "\n    room_from_object: {position: [0.5, 0, 0], yaw_deg: 30}\npairs:\n  - id: chairs\n"
      "    map: " +
      a.map + "\n    target_object: local_chair\n";
  auto d = Daemon::start("web", yaml);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string ep = (*d)->endpoint("http");

  const std::string index = get(ep, "/");
  EXPECT_EQ(status_line(index), "HTTP/1.1 200 OK") << index;
  EXPECT_NE(index.find("Content-Type: text/html; charset=utf-8"), std::string::npos) << index;
  EXPECT_NE(index.find("<!doctype html><title>hoi</title>"), std::string::npos);

  const std::string js = get(ep, "/assets/index-abc123.js");
  EXPECT_EQ(status_line(js), "HTTP/1.1 200 OK");
  EXPECT_NE(js.find("Content-Type: text/javascript; charset=utf-8"), std::string::npos) << js;
  EXPECT_NE(js.find("Cache-Control: public, max-age=31536000, immutable"), std::string::npos) << js;
  const auto etag_at = js.find("ETag: ");
  ASSERT_NE(etag_at, std::string::npos);
  const std::string etag = js.substr(etag_at + 6, js.find("\r\n", etag_at) - etag_at - 6);
  EXPECT_EQ(status_line(get(ep, "/assets/index-abc123.js", "If-None-Match: " + etag + "\r\n")),
            "HTTP/1.1 304 Not Modified");
  const std::string head = get(ep, "/assets/index-abc123.js", "", "HEAD");
  EXPECT_EQ(status_line(head), "HTTP/1.1 200 OK");
  EXPECT_NE(head.find("Content-Length: 19"), std::string::npos) << head;
  EXPECT_EQ(head.find("console.log"), std::string::npos) << head;

  for (const char* bad : {"/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt",
                          "/%2e%2e%2fsecret.txt", "/.hidden", "//secret.txt", "/..\\secret.txt"}) {
    const std::string r = get(ep, bad);
    EXPECT_EQ(status_line(r), "HTTP/1.1 400 Bad Request") << bad << "\n" << r;
    EXPECT_EQ(r.find("top secret"), std::string::npos) << bad;
  }
  // The absolute path of a file on the machine, in absolute-form and as a path.
  for (const std::string& bad :
       {"http://x" + root.outside.string(), root.outside.string(), std::string("/link.txt")}) {
    const std::string r = get(ep, bad);
    EXPECT_NE(status_line(r).find(" 40"), std::string::npos) << bad << "\n" << r;
    EXPECT_EQ(r.find("top secret"), std::string::npos) << bad;
  }
  EXPECT_EQ(status_line(get(ep, "/missing.js")), "HTTP/1.1 404 Not Found");
  EXPECT_EQ(status_line(get(ep, "/index.html", "", "POST")), "HTTP/1.1 405 Method Not Allowed");

  const std::string room = get(ep, "/v1/room");
  EXPECT_EQ(status_line(room), "HTTP/1.1 200 OK");
  EXPECT_NE(room.find("Content-Type: application/json"), std::string::npos);
  const hoi::v1::RoomView view = room_view(room.substr(room.find("\r\n\r\n") + 4));
  ASSERT_EQ(view.objects_size(), 1) << room;
  EXPECT_EQ(placement(view.objects(0)), "0.5 0 0 yaw 30");
  ASSERT_EQ(view.pairs_size(), 1) << room;
  EXPECT_EQ(view.pairs(0).id(), "chairs");
  EXPECT_EQ(view.pairs(0).target_object(), "local_chair");
  EXPECT_TRUE(view.pairs(0).loaded());

  const std::string mesh = get(ep, "/v1/objects/local_chair/mesh");
  EXPECT_EQ(status_line(mesh), "HTTP/1.1 200 OK");
  EXPECT_NE(mesh.find("Content-Type: model/obj"), std::string::npos);
  std::ifstream in(a.local_chair, std::ios::binary);
  const std::string obj((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(obj.size(), 100u);
  EXPECT_EQ(mesh.substr(mesh.find("\r\n\r\n") + 4), obj);
  EXPECT_EQ(status_line(get(ep, "/v1/objects/nope/mesh")), "HTTP/1.1 404 Not Found");
  // The daemon's own endpoints are unchanged.
  EXPECT_EQ(status_line(get(ep, "/healthz")), "HTTP/1.1 200 OK");
  EXPECT_EQ(status_line(get(ep, "/v1/unknown")), "HTTP/1.1 404 Not Found");
  EXPECT_TRUE((*d)->alive());
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

TEST(DaemonWeb, NoViewerBuiltAnswersAClear404) {
  const TestAssets& a = test_assets();
  const fs::path empty = fs::temp_directory_path() / ("hoi_web_empty_" + std::to_string(getpid()));
  fs::create_directories(empty);
  auto d = Daemon::start("web_empty", "http:\n  web_root: " + empty.string() +
                                          "\npairs:\n  - id: chairs\n    map: " + a.map + "\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const std::string r = get((*d)->endpoint("http"), "/");
  EXPECT_EQ(status_line(r), "HTTP/1.1 404 Not Found");
  EXPECT_NE(r.find("viewer is not built"), std::string::npos) << r;
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
  fs::remove_all(empty);
}

// Without http.web_root the daemon serves web/ next to its executable, where the build's
// hoi-web target puts the viewer: the viewer when it is built there, the not-built 404
// naming that directory otherwise.
TEST(DaemonWeb, DefaultWebRootIsNextToTheExecutable) {
  const TestAssets& a = test_assets();
  auto d = Daemon::start("web_default", "pairs:\n  - id: chairs\n    map: " + a.map + "\n");
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  const fs::path web = fs::path(HOI_SERVERD_BIN).parent_path() / "web";
  const std::string r = get((*d)->endpoint("http"), "/");
  if (fs::exists(web / "index.html")) {
    EXPECT_EQ(status_line(r), "HTTP/1.1 200 OK") << r;
    std::ifstream in(web / "index.html", std::ios::binary);
    const std::string index((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(r.substr(r.find("\r\n\r\n") + 4), index);
  } else {
    EXPECT_EQ(status_line(r), "HTTP/1.1 404 Not Found") << r;
    EXPECT_NE(r.find(web.lexically_normal().string()), std::string::npos) << r;
  }
  EXPECT_EQ((*d)->stop(), 0) << (*d)->log();
}

TEST(DaemonWeb, WebRootThatIsNotADirectoryStopsTheStart) {
  auto d = Daemon::start("web_bad", "http:\n  web_root: /nonexistent/hoi/web\n");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("http.web_root"), std::string::npos) << d.status().message();
}

}  // namespace
}  // namespace hoi::test
