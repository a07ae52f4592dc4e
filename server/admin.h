#pragma once
/// \file
/// The admin RPC (proto/hoi/v1/admin.proto), Twirp-style over the HTTP port:
/// POST /twirp/hoi.v1.Admin/<Method> with `Authorization: Bearer <admin token>`, bodies in
/// protobuf's JSON mapping (application/json) or binary (application/protobuf), errors as
/// Twirp's JSON error object. The token is compared in constant time and never logged.
///
/// Thread safety: handle() may run on any thread (the HTTP session posts it to the worker
/// pool: registering a pair reads and validates a whole map).

#include <string>

#include "server/context.h"
#include "server/registry.h"

namespace hoi::srv {

struct HttpReply {
  unsigned status = 200;
  std::string content_type = "application/json";
  std::string body;
};

class AdminService {
 public:
  AdminService(ServerContext* ctx, Registry* registry, std::string admin_token)
      : ctx_(ctx), registry_(registry), token_(std::move(admin_token)) {}

  /// `path` is the request target (/twirp/hoi.v1.Admin/Method), `authorization` the header.
  HttpReply handle(const std::string& path, const std::string& content_type, const std::string& authorization,
                   const std::string& body);

  /// Loads the registry's pairs into the room at start; logs and skips entries that fail
  /// (corrupt or missing map), so the daemon serves the others.
  int restore();

 private:
  ServerContext* ctx_;
  Registry* registry_;
  std::string token_;
};

/// The Twirp error body and HTTP status for a Status.
HttpReply twirp_error(const Status& status);

/// Reads the admin token from `file`, or (empty `file`) from STORE/admin.token, creating it
/// (32 random bytes as hex, mode 0600) on first start. Returns the token; `*created_path` is
/// set when a new one was made.
Result<std::string> load_admin_token(const std::string& file, const std::string& store, std::string* created_path);

}  // namespace hoi::srv
