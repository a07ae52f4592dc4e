#include "server/http_router.h"

#include <algorithm>

#include "core/common/check.h"

namespace hoi::srv {

namespace http = boost::beast::http;

HttpResponse make_response(http::status status, std::string body, std::string_view content_type) {
  HttpResponse r(status, 11);
  r.set(http::field::content_type,
        boost::beast::string_view(content_type.data(), content_type.size()));
  r.body() = std::move(body);
  r.prepare_payload();
  return r;
}

void HttpRouter::add(std::vector<http::verb> verbs, Match match, std::string path, Run run,
                     Handler handler) {
  HOI_CHECK_MSG(!path.empty() && path.front() == '/', "a route's path starts with '/'");
  HOI_CHECK_MSG(match == Match::kExact || path.back() == '/', "a prefix route ends in '/'");
  for (const Route& r : routes_) {
    HOI_CHECK_MSG(!(r.match == match && r.path == path), "a route is added once");
  }
  routes_.push_back(Route{std::move(verbs), match, std::move(path), run, std::move(handler)});
}

void HttpRouter::get(Match match, std::string path, Handler handler) {
  add({http::verb::get, http::verb::head}, match, std::move(path), Run::kInline,
      std::move(handler));
}

std::string_view HttpRouter::path_of(std::string_view target) {
  return target.substr(0, std::min(target.find('?'), target.size()));
}

std::variant<const HttpRouter::Route*, HttpResponse> HttpRouter::resolve(
    const HttpRequest& req) const {
  const std::string_view path = path_of(std::string_view(req.target().data(), req.target().size()));
  if (path.empty() || path.front() != '/') {
    // Only origin-form targets: an absolute URI or '*' names nothing served here.
    return make_response(http::status::bad_request,
                         "bad request target (a path starting with '/')\n", "text/plain");
  }
  const Route* found = nullptr;
  for (const Route& r : routes_) {
    if (r.match == Match::kExact && r.path == path) {
      found = &r;
      break;
    }
    if (r.match == Match::kPrefix && path.substr(0, r.path.size()) == r.path &&
        (found == nullptr || r.path.size() > found->path.size())) {
      found = &r;
    }
  }
  if (found == nullptr) return make_response(http::status::not_found, "not found\n", "text/plain");
  if (std::find(found->verbs.begin(), found->verbs.end(), req.method()) == found->verbs.end()) {
    std::string allow;
    for (http::verb v : found->verbs) {
      if (!allow.empty()) allow += ", ";
      allow += std::string(http::to_string(v));
    }
    HttpResponse r = make_response(http::status::method_not_allowed,
                                   "method not allowed here; use " + allow + "\n", "text/plain");
    r.set(http::field::allow, allow);
    return r;
  }
  return found;
}

HttpResponse HttpRouter::respond(const HttpRequest& req) const {
  auto r = resolve(req);
  if (auto* error = std::get_if<HttpResponse>(&r)) return std::move(*error);
  return std::get<const Route*>(r)->handler(req);
}

}  // namespace hoi::srv
