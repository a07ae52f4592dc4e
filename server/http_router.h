#pragma once
/// \file
/// The daemon's one table of HTTP routes (the HTTP port's every path: health, metrics, the
/// admin RPC's methods, the viewer and its API). A route is a path — exact, or a prefix
/// ending in '/' — the verbs it answers and whether its handler may block (then the session
/// runs it on the worker pool, off the I/O strand). Lookup: an exact path first, then the
/// longest matching prefix; a target that is not a path (absolute-form, '*') is a 400, a
/// path no route knows a 404, a known path asked with another
/// verb a 405 with `Allow`. A WebSocket upgrade is not a route: the session hands it to
/// the stream endpoint before it looks here.
///
/// Thread safety: routes are added before serving; after that the table is read-only and
/// resolve()/respond() may run on any thread.

#include <boost/beast/http.hpp>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace hoi::srv {

using HttpRequest = boost::beast::http::request<boost::beast::http::string_body>;
/// A response ready to write (keep-alive and the Server header are set by the session).
using HttpResponse = boost::beast::http::response<boost::beast::http::string_body>;

/// A complete response with `body` and `content_type` (Content-Length set).
HttpResponse make_response(boost::beast::http::status status, std::string body,
                           std::string_view content_type);

class HttpRouter {
 public:
  enum class Match { kExact, kPrefix };
  /// kWorker: the handler may block (read a map, run a solve) and runs on the worker pool.
  enum class Run { kInline, kWorker };
  using Handler = std::function<HttpResponse(const HttpRequest&)>;
  struct Route {
    std::vector<boost::beast::http::verb> verbs;
    Match match = Match::kExact;
    std::string path;
    Run run = Run::kInline;
    Handler handler;
  };

  /// Adds a route. A prefix path must end in '/'; the same (path, match) twice is a
  /// programming error (checked).
  void add(std::vector<boost::beast::http::verb> verbs, Match match, std::string path, Run run,
           Handler handler);
  /// GET and HEAD, inline: the common case.
  void get(Match match, std::string path, Handler handler);

  /// The route answering `req`, or the error response (404, 405) when there is none.
  std::variant<const Route*, HttpResponse> resolve(const HttpRequest& req) const;
  /// resolve() and the handler, on the calling thread (tests, fuzzing, inline routes).
  HttpResponse respond(const HttpRequest& req) const;
  const std::vector<Route>& routes() const { return routes_; }

  /// The path part of a request target (before any '?').
  static std::string_view path_of(std::string_view target);

 private:
  std::vector<Route> routes_;
};

}  // namespace hoi::srv
