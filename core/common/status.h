#pragma once
/// \file
/// Status and Result<T>: how hoi reports expected failures (bad input, missing files, corrupt
/// data) without exceptions. Bugs are not Status: they trip HOI_CHECK (check.h).
///
/// Thread safety: plain values; copy freely.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "core/common/check.h"

namespace hoi {

/// Codes follow the gRPC/Twirp vocabulary so the daemon can forward them unchanged.
enum class StatusCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,  ///< the caller's input is malformed or out of range
  kNotFound,         ///< a named file, pair or object does not exist
  kAlreadyExists,
  kFailedPrecondition,  ///< input is well-formed but cannot be processed (e.g. self-intersecting)
  kOutOfRange,
  kDataLoss,  ///< a file is truncated, corrupt or fails its checksum
  kUnimplemented,
  kInternal,  ///< a third-party tool failed in a way we did not expect
  kResourceExhausted,
  kDeadlineExceeded,
  kCancelled,
  kUnavailable,
  kPermissionDenied,
  kUnauthenticated,
};

/// Stable lower-case name of a code ("invalid_argument"), as Twirp spells them.
std::string_view status_code_name(StatusCode code);

/// An error code plus a message a user can act on. Default-constructed = OK.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok_status() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  /// Returns a copy whose message is "context: message" (keeps the code).
  Status with_context(std::string_view context) const;

  /// "invalid_argument: message", or "ok".
  std::string to_string() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

Status invalid_argument(std::string message);
Status not_found(std::string message);
Status failed_precondition(std::string message);
Status data_loss(std::string message);
Status internal_error(std::string message);
Status out_of_range(std::string message);

/// Either a value or a non-OK Status.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}        // NOLINT(google-explicit-constructor)
  Result(Status status) : data_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    HOI_CHECK_MSG(!std::get<Status>(data_).ok(), "Result constructed from an OK Status");
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(data_);
  }

  T& value() & {
    HOI_CHECK_MSG(ok(), "value() of an error Result");
    return std::get<T>(data_);
  }
  const T& value() const& {
    HOI_CHECK_MSG(ok(), "value() of an error Result");
    return std::get<T>(data_);
  }
  T&& value() && {
    HOI_CHECK_MSG(ok(), "value() of an error Result");
    return std::get<T>(std::move(data_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace hoi

/// Returns early from a function returning Status or Result<T> when `expr` is not OK.
#define HOI_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::hoi::Status hoi_status_ = (expr);        \
    if (!hoi_status_.ok()) return hoi_status_; \
  } while (false)

#define HOI_CONCAT_INNER_(a, b) a##b
#define HOI_CONCAT_(a, b) HOI_CONCAT_INNER_(a, b)

/// `HOI_ASSIGN_OR_RETURN(auto x, make_x());` — binds the value or returns the error.
#define HOI_ASSIGN_OR_RETURN(lhs, expr)                 \
  auto HOI_CONCAT_(hoi_result_, __LINE__) = (expr);     \
  if (!HOI_CONCAT_(hoi_result_, __LINE__).ok())         \
    return HOI_CONCAT_(hoi_result_, __LINE__).status(); \
  lhs = std::move(HOI_CONCAT_(hoi_result_, __LINE__)).value()
