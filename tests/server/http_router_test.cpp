// The HTTP route table (server/http_router.h): exact before prefix, the longest prefix wins,
// queries are not part of the path, 404 for an unknown path, 405 with Allow for a known one
// asked with another verb; and the Twirp service's routes (server/twirp.h): the token before
// anything, bad_route for an unknown method, the reply in the request's encoding.
#include "server/http_router.h"

#include <gtest/gtest.h>

#include "hoi/v1/admin.pb.h"
#include "server/twirp.h"

namespace hoi::test {
namespace {

namespace http = boost::beast::http;
using srv::HttpRequest;
using srv::HttpResponse;
using srv::HttpRouter;

HttpRequest request(http::verb verb, const std::string& target) {
  return HttpRequest(verb, target, 11);
}

HttpRouter::Handler says(const std::string& what) {
  return [what](const HttpRequest&) {
    return srv::make_response(http::status::ok, what, "text/plain");
  };
}

TEST(HttpRouter, ExactBeforePrefixLongestPrefixWins) {
  HttpRouter r;
  r.get(HttpRouter::Match::kPrefix, "/", says("root"));
  r.get(HttpRouter::Match::kPrefix, "/v1/", says("v1"));
  r.get(HttpRouter::Match::kPrefix, "/v1/objects/", says("objects"));
  r.get(HttpRouter::Match::kExact, "/v1/room", says("room"));
  EXPECT_EQ(r.respond(request(http::verb::get, "/")).body(), "root");
  EXPECT_EQ(r.respond(request(http::verb::get, "/index.html?x=1")).body(), "root");
  EXPECT_EQ(r.respond(request(http::verb::get, "/v1/room")).body(), "room");
  EXPECT_EQ(r.respond(request(http::verb::get, "/v1/room?pretty")).body(), "room");
  EXPECT_EQ(r.respond(request(http::verb::get, "/v1/roomy")).body(), "v1");
  EXPECT_EQ(r.respond(request(http::verb::get, "/v1/objects/a/mesh")).body(), "objects");
  EXPECT_EQ(r.respond(request(http::verb::head, "/v1/objects/")).body(), "objects");
  EXPECT_EQ(r.respond(request(http::verb::get, "/v1")).body(), "root");
}

TEST(HttpRouter, UnknownPathIs404WrongVerbIs405WithAllow) {
  HttpRouter r;
  r.get(HttpRouter::Match::kExact, "/healthz", says("ok"));
  r.add({http::verb::post}, HttpRouter::Match::kPrefix, "/twirp/", HttpRouter::Run::kWorker,
        says("rpc"));
  EXPECT_EQ(r.respond(request(http::verb::get, "/nothing")).result(), http::status::not_found);
  EXPECT_EQ(r.respond(request(http::verb::get, "")).result(), http::status::bad_request);
  EXPECT_EQ(r.respond(request(http::verb::get, "http://host/healthz")).result(),
            http::status::bad_request);
  EXPECT_EQ(r.respond(request(http::verb::get, "*")).result(), http::status::bad_request);
  const HttpResponse post = r.respond(request(http::verb::post, "/healthz"));
  EXPECT_EQ(post.result(), http::status::method_not_allowed);
  EXPECT_EQ(post[http::field::allow], "GET, HEAD");
  const HttpResponse get = r.respond(request(http::verb::get, "/twirp/x"));
  EXPECT_EQ(get.result(), http::status::method_not_allowed);
  EXPECT_EQ(get[http::field::allow], "POST");
  auto resolved = r.resolve(request(http::verb::post, "/twirp/x"));
  ASSERT_TRUE(std::holds_alternative<const HttpRouter::Route*>(resolved));
  EXPECT_EQ(std::get<const HttpRouter::Route*>(resolved)->run, HttpRouter::Run::kWorker);
}

TEST(HttpRouter, AddingARouteTwiceOrAMalformedOneIsRefused) {
  HttpRouter r;
  r.get(HttpRouter::Match::kExact, "/a", says("a"));
  EXPECT_DEATH(r.get(HttpRouter::Match::kExact, "/a", says("again")), "once");
  EXPECT_DEATH(r.get(HttpRouter::Match::kPrefix, "/no-slash", says("x")), "ends in");
  EXPECT_DEATH(r.get(HttpRouter::Match::kExact, "relative", says("x")), "starts with");
}

struct Twirp : ::testing::Test {
  srv::Counters counters;
  srv::RateLimitedWarn warn;
  srv::TwirpService service{"hoi.v1.Admin", "0123456789abcdef0123", &counters, &warn};
  HttpRouter router;
  void SetUp() override {
    service.method<hoi::v1::GetPairRequest, hoi::v1::Pair>(
        "GetPair", [](const hoi::v1::GetPairRequest& req) -> Result<hoi::v1::Pair> {
          if (req.pair_id() == "missing") return not_found("no pair 'missing'");
          hoi::v1::Pair p;
          p.set_pair_id(req.pair_id());
          return p;
        });
    service.add_routes(&router);
  }
  HttpResponse call(const std::string& target, const std::string& type, const std::string& body,
                    const std::string& token = "0123456789abcdef0123") {
    HttpRequest req = request(http::verb::post, target);
    req.set(http::field::content_type, type);
    if (!token.empty()) req.set(http::field::authorization, "Bearer " + token);
    req.body() = body;
    return router.respond(req);
  }
};

TEST_F(Twirp, JsonAndBinaryRepliesInTheRequestsEncoding) {
  const HttpResponse json =
      call("/twirp/hoi.v1.Admin/GetPair", "application/json", R"({"pair_id":"p"})");
  EXPECT_EQ(json.result(), http::status::ok);
  EXPECT_EQ(json[http::field::content_type], "application/json");
  EXPECT_NE(json.body().find("\"pair_id\":\"p\""), std::string::npos) << json.body();
  hoi::v1::GetPairRequest req;
  req.set_pair_id("q");
  const HttpResponse bin =
      call("/twirp/hoi.v1.Admin/GetPair", "application/protobuf", req.SerializeAsString());
  EXPECT_EQ(bin[http::field::content_type], "application/protobuf");
  hoi::v1::Pair p;
  ASSERT_TRUE(p.ParseFromString(bin.body()));
  EXPECT_EQ(p.pair_id(), "q");
  EXPECT_EQ(counters.admin_requests.load(), 2u);
}

TEST_F(Twirp, ErrorsAreTwirpObjectsWithTheirHttpStatus) {
  const HttpResponse missing =
      call("/twirp/hoi.v1.Admin/GetPair", "application/json", R"({"pair_id":"missing"})");
  EXPECT_EQ(missing.result(), http::status::not_found);
  EXPECT_EQ(missing.body().rfind("{\"code\":\"not_found\"", 0), 0u) << missing.body();
  const HttpResponse bad = call("/twirp/hoi.v1.Admin/GetPair", "application/json", "{not json");
  EXPECT_EQ(bad.result(), http::status::bad_request);
  EXPECT_EQ(bad.body().rfind("{\"code\":\"malformed\"", 0), 0u) << bad.body();
  const HttpResponse type = call("/twirp/hoi.v1.Admin/GetPair", "text/plain", "{}");
  EXPECT_EQ(type.result(), http::status::bad_request);
  const HttpResponse route = call("/twirp/hoi.v1.Admin/NoSuchMethod", "application/json", "{}");
  EXPECT_EQ(route.result(), http::status::not_found);
  EXPECT_EQ(route.body().rfind("{\"code\":\"bad_route\"", 0), 0u) << route.body();
  // Twirp's order: the Content-Type before the method.
  const HttpResponse both = call("/twirp/hoi.v1.Admin/NoSuchMethod", "text/plain", "{}");
  EXPECT_EQ(both.result(), http::status::bad_request);
  // Another service, or the service without a method: bad_route too, as Twirp JSON.
  for (const char* path : {"/twirp/other.Service/X", "/twirp/hoi.v1.Admin", "/twirp/"}) {
    const HttpResponse r = call(path, "application/json", "{}");
    EXPECT_EQ(r.result(), http::status::not_found) << path;
    EXPECT_EQ(r.body().rfind("{\"code\":\"bad_route\"", 0), 0u) << path << " " << r.body();
  }
  EXPECT_EQ(counters.admin_requests.load(), 8u);
}

TEST_F(Twirp, TheTokenComesFirst) {
  for (const std::string& token : {std::string(), std::string("wrong-token-wrong-token"),
                                   std::string("0123456789abcdef012")}) {
    for (const char* path : {"/twirp/hoi.v1.Admin/GetPair", "/twirp/hoi.v1.Admin/NoSuchMethod",
                             "/twirp/other.Service/X"}) {
      const HttpResponse r = call(path, "application/json", "{}", token);
      EXPECT_EQ(r.result(), http::status::unauthorized) << path << " " << token;
      EXPECT_EQ(r[http::field::www_authenticate], "Bearer");
    }
  }
  EXPECT_EQ(counters.auth_failures.load(), 9u);
}

}  // namespace
}  // namespace hoi::test
