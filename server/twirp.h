#pragma once
/// \file
/// A Twirp service over the daemon's HTTP port: POST /twirp/<package.Service>/<Method> with
/// `Authorization: Bearer <token>`, bodies in protobuf's JSON mapping (application/json) or
/// binary (application/protobuf), the reply in the request's encoding, errors as Twirp's JSON
/// error object with the HTTP status of its code. The token is compared in constant time and
/// never logged. Each method is a route of its own in the HTTP router (run on the worker
/// pool: a method may read a whole map); any other POST under /twirp/ gets Twirp's bad_route,
/// after the token check and the Content-Type check (Twirp's order).
///
/// Thread safety: methods are added before add_routes(); calls may run on any thread.

#include <google/protobuf/message.h>

#include <functional>
#include <map>
#include <string>

#include "core/common/status.h"
#include "server/counters.h"
#include "server/http_router.h"
#include "server/rate_limited_warn.h"

namespace hoi::srv {

class TwirpService {
 public:
  /// `service`: "package.Service" (hoi.v1.Admin). `counters` counts calls and refused tokens,
  /// `warn` reports refused tokens; both must outlive this object.
  TwirpService(std::string service, std::string token, Counters* counters, RateLimitedWarn* warn);

  /// Adds `name`, answered by `fn` (its request parsed from the body; an error Status becomes
  /// the Twirp error).
  template <class Req, class Res>
  void method(const std::string& name, std::function<Result<Res>(const Req&)> fn) {
    methods_[name] = [fn = std::move(fn)](const Codec& codec) -> HttpResponse {
      Req req;
      if (Status s = codec.parse(&req); !s.ok()) return malformed(s);
      Result<Res> res = fn(req);
      return res.ok() ? codec.reply(*res) : error(res.status());
    };
  }

  /// Registers every method, and the bad_route prefix /twirp/, with `router` (one service per
  /// router).
  void add_routes(HttpRouter* router) const;

  /// One call, as the route runs it: `method` is the part of the path after the service.
  HttpResponse call(const std::string& method, const HttpRequest& req) const;

  /// The Twirp error response for a Status (its code's HTTP status and name).
  static HttpResponse error(const Status& status);

 private:
  /// The request's body and encoding, and the reply in the same encoding.
  struct Codec {
    const std::string& body;
    bool json;
    Status parse(google::protobuf::Message* m) const;
    HttpResponse reply(const google::protobuf::Message& m) const;
  };
  using Method = std::function<HttpResponse(const Codec&)>;
  static HttpResponse malformed(const Status& s);
  std::string prefix() const { return "/twirp/" + service_ + "/"; }

  std::string service_;
  std::string token_;
  Counters* counters_;
  RateLimitedWarn* warn_;
  std::map<std::string, Method> methods_;
};

}  // namespace hoi::srv
