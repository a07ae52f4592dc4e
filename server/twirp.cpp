#include "server/twirp.h"

#include <google/protobuf/util/json_util.h>

#include "core/common/check.h"
#include "hoi/v1/admin.pb.h"
#include "server/json_reply.h"
#include "server/tokens.h"

namespace hoi::srv {

namespace http = boost::beast::http;

namespace {

unsigned http_status(StatusCode code) {
  switch (code) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kOutOfRange:
      return 400;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kAlreadyExists:
      return 409;
    case StatusCode::kFailedPrecondition:
      return 412;
    case StatusCode::kResourceExhausted:
      return 429;
    case StatusCode::kUnavailable:
      return 503;
    case StatusCode::kDeadlineExceeded:
    case StatusCode::kCancelled:
      return 408;
    case StatusCode::kUnimplemented:
      return 501;
    case StatusCode::kUnauthenticated:
      return 401;
    case StatusCode::kPermissionDenied:
      return 403;
    default:
      return 500;
  }
}

// Twirp's JSON error object, through protobuf's JSON mapping like every other reply.
HttpResponse error_reply(unsigned status, const std::string& code, const std::string& msg) {
  hoi::v1::TwirpError error;
  error.set_code(code);
  error.set_msg(utf8_or_replaced(msg));  // may quote a client's bytes (a method name, a path)
  auto json = to_json(error);
  HOI_CHECK_MSG(json.ok(), "a UTF-8 TwirpError always prints");
  HttpResponse r =
      make_response(static_cast<http::status>(status), std::move(*json), "application/json");
  if (status == 401) r.set(http::field::www_authenticate, "Bearer");
  return r;
}

bool token_matches(std::string_view header, const std::string& token) {
  static constexpr std::string_view kBearer = "Bearer ";
  if (token.empty() || header.size() != kBearer.size() + token.size()) return false;
  if (header.substr(0, kBearer.size()) != kBearer) return false;
  return token_equal(header.substr(kBearer.size()), token);
}

}  // namespace

TwirpService::TwirpService(std::string service, std::string token, Counters* counters,
                           RateLimitedWarn* warn)
    : service_(std::move(service)), token_(std::move(token)), counters_(counters), warn_(warn) {}

HttpResponse TwirpService::error(const Status& status) {
  return error_reply(http_status(status.code()), std::string(status_code_name(status.code())),
                     status.message());
}

HttpResponse TwirpService::malformed(const Status& s) {
  return error_reply(400, "malformed", s.message());
}

Status TwirpService::Codec::parse(google::protobuf::Message* m) const {
  if (json) {
    google::protobuf::util::JsonParseOptions opt;
    const auto st = google::protobuf::util::JsonStringToMessage(body.empty() ? "{}" : body, m, opt);
    if (!st.ok()) {
      return invalid_argument("the request body is not a valid " + m->GetTypeName() + ": " +
                              std::string(st.message()));
    }
    return Status();
  }
  if (!m->ParseFromString(body))
    return invalid_argument("the request body is not a valid " + m->GetTypeName());
  return Status();
}

HttpResponse TwirpService::Codec::reply(const google::protobuf::Message& m) const {
  if (json) {
    auto text = to_json(m);
    if (!text.ok()) return error(text.status());
    return make_response(http::status::ok, std::move(*text), "application/json");
  }
  std::string bytes;
  m.SerializeToString(&bytes);
  return make_response(http::status::ok, std::move(bytes), "application/protobuf");
}

HttpResponse TwirpService::call(const std::string& method, const HttpRequest& req) const {
  counters_->admin_requests.fetch_add(1, std::memory_order_relaxed);
  const auto auth = req[http::field::authorization];
  if (!token_matches(std::string_view(auth.data(), auth.size()), token_)) {
    counters_->auth_failures.fetch_add(1, std::memory_order_relaxed);
    warn_->warn("admin_auth", "admin RPC call without a valid bearer token");
    return error_reply(401, "unauthenticated",
                       "a valid 'Authorization: Bearer <admin token>' header is required");
  }
  const std::string_view path =
      HttpRouter::path_of(std::string_view(req.target().data(), req.target().size()));
  if (path.substr(0, prefix().size()) != prefix()) {
    return error_reply(404, "bad_route", "no such route: " + std::string(path));
  }
  const auto type = req[http::field::content_type];
  const std::string_view content_type(type.data(), type.size());
  const bool json = content_type.substr(0, 16) == "application/json";
  const bool binary = content_type.substr(0, 20) == "application/protobuf";
  if (!json && !binary) {
    return error_reply(400, "malformed",
                       "Content-Type must be application/json or application/protobuf");
  }
  const auto it = methods_.find(method);
  if (it == methods_.end()) return error_reply(404, "bad_route", "no such method: " + method);
  return it->second(Codec{req.body(), json});
}

void TwirpService::add_routes(HttpRouter* router) const {
  for (const auto& [name, fn] : methods_) {
    router->add({http::verb::post}, HttpRouter::Match::kExact, prefix() + name,
                HttpRouter::Run::kWorker,
                [this, name = name](const HttpRequest& req) { return call(name, req); });
  }
  // Any other POST under /twirp/: Twirp's bad_route, after the token (a method name under
  // the service's prefix, any other service's path as it is).
  router->add({http::verb::post}, HttpRouter::Match::kPrefix, "/twirp/", HttpRouter::Run::kInline,
              [this](const HttpRequest& req) {
                const std::string_view path =
                    HttpRouter::path_of(std::string_view(req.target().data(), req.target().size()));
                const std::string p = prefix();
                return call(path.substr(0, p.size()) == p ? std::string(path.substr(p.size())) : "",
                            req);
              });
}

}  // namespace hoi::srv
