#include "core/common/status.h"

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>

namespace hoi {
namespace {

constexpr StatusCode kAllCodes[] = {
    StatusCode::kOk,
    StatusCode::kInvalidArgument,
    StatusCode::kNotFound,
    StatusCode::kAlreadyExists,
    StatusCode::kFailedPrecondition,
    StatusCode::kOutOfRange,
    StatusCode::kDataLoss,
    StatusCode::kUnimplemented,
    StatusCode::kInternal,
    StatusCode::kResourceExhausted,
    StatusCode::kDeadlineExceeded,
    StatusCode::kCancelled,
    StatusCode::kUnavailable,
    StatusCode::kPermissionDenied,
    StatusCode::kUnauthenticated,
};

TEST(Status, DefaultIsOk) {
  const Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kOk);
  EXPECT_TRUE(s.message().empty());
  EXPECT_EQ(s.to_string(), "ok");
  EXPECT_TRUE(Status::ok_status().ok());
}

TEST(Status, CodeAndMessageAreKept) {
  const Status s(StatusCode::kNotFound, "no such pair");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "no such pair");
  EXPECT_EQ(s.to_string(), "not_found: no such pair");
}

TEST(Status, FactoriesSetTheirCodes) {
  EXPECT_EQ(invalid_argument("m").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(not_found("m").code(), StatusCode::kNotFound);
  EXPECT_EQ(failed_precondition("m").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(data_loss("m").code(), StatusCode::kDataLoss);
  EXPECT_EQ(internal_error("m").code(), StatusCode::kInternal);
  EXPECT_EQ(out_of_range("m").code(), StatusCode::kOutOfRange);
  EXPECT_EQ(data_loss("checksum").message(), "checksum");
  EXPECT_EQ(invalid_argument("bad").to_string(), "invalid_argument: bad");
}

TEST(Status, CodeNamesAreTwirpNames) {
  EXPECT_EQ(status_code_name(StatusCode::kOk), "ok");
  EXPECT_EQ(status_code_name(StatusCode::kInvalidArgument), "invalid_argument");
  EXPECT_EQ(status_code_name(StatusCode::kNotFound), "not_found");
  EXPECT_EQ(status_code_name(StatusCode::kAlreadyExists), "already_exists");
  EXPECT_EQ(status_code_name(StatusCode::kFailedPrecondition), "failed_precondition");
  EXPECT_EQ(status_code_name(StatusCode::kOutOfRange), "out_of_range");
  EXPECT_EQ(status_code_name(StatusCode::kDataLoss), "data_loss");
  EXPECT_EQ(status_code_name(StatusCode::kUnimplemented), "unimplemented");
  EXPECT_EQ(status_code_name(StatusCode::kInternal), "internal");
  EXPECT_EQ(status_code_name(StatusCode::kResourceExhausted), "resource_exhausted");
  EXPECT_EQ(status_code_name(StatusCode::kDeadlineExceeded), "deadline_exceeded");
  EXPECT_EQ(status_code_name(StatusCode::kCancelled), "canceled");  // Twirp's spelling
  EXPECT_EQ(status_code_name(StatusCode::kUnavailable), "unavailable");
  EXPECT_EQ(status_code_name(StatusCode::kPermissionDenied), "permission_denied");
  EXPECT_EQ(status_code_name(StatusCode::kUnauthenticated), "unauthenticated");
}

TEST(Status, CodeNamesAreDistinctLowerSnakeCase) {
  std::set<std::string> names;
  for (StatusCode c : kAllCodes) {
    const std::string name(status_code_name(c));
    EXPECT_FALSE(name.empty());
    EXPECT_NE(name, "unknown");
    for (char ch : name) EXPECT_TRUE((ch >= 'a' && ch <= 'z') || ch == '_') << name;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), std::size(kAllCodes));
  EXPECT_EQ(status_code_name(static_cast<StatusCode>(200)), "unknown");
}

TEST(Status, ToStringUsesCodeName) {
  for (StatusCode c : kAllCodes) {
    if (c == StatusCode::kOk) continue;
    const Status s(c, "msg");
    EXPECT_EQ(s.to_string(), std::string(status_code_name(c)) + ": msg");
  }
}

TEST(Status, WithContextPrefixesMessageAndKeepsCode) {
  const Status inner = data_loss("checksum mismatch");
  const Status once = inner.with_context("map.hoimap");
  EXPECT_EQ(once.code(), StatusCode::kDataLoss);
  EXPECT_EQ(once.message(), "map.hoimap: checksum mismatch");
  const Status twice = once.with_context("loading pair chair");
  EXPECT_EQ(twice.message(), "loading pair chair: map.hoimap: checksum mismatch");
  EXPECT_EQ(twice.to_string(), "data_loss: loading pair chair: map.hoimap: checksum mismatch");
  // The original is unchanged.
  EXPECT_EQ(inner.message(), "checksum mismatch");
}

TEST(Status, WithContextOnOkStaysOk) {
  const Status s = Status().with_context("anything");
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(s.message().empty());
  EXPECT_EQ(s.to_string(), "ok");
}

TEST(Result, HoldsValue) {
  Result<int> r(42);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.status().ok());
  EXPECT_EQ(r.value(), 42);
  EXPECT_EQ(*r, 42);
  *r = 7;
  EXPECT_EQ(r.value(), 7);
  const Result<std::string> s(std::string("abc"));
  EXPECT_EQ(s->size(), 3u);
}

TEST(Result, HoldsError) {
  const Result<int> r(not_found("gone"));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(r.status().message(), "gone");
}

TEST(Result, MovesMoveOnlyValues) {
  Result<std::unique_ptr<int>> r(std::make_unique<int>(5));
  ASSERT_TRUE(r.ok());
  std::unique_ptr<int> p = std::move(r).value();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(*p, 5);
}

TEST(ResultDeathTest, ValueOfErrorAborts) {
  const Result<int> r(internal_error("x"));
  EXPECT_DEATH((void)r.value(), "value\\(\\) of an error Result");
}

TEST(ResultDeathTest, ConstructingFromOkStatusAborts) {
  EXPECT_DEATH(
      {
        const Result<int> r{Status()};
        (void)r;
      },
      "Result constructed from an OK Status");
}

// --- HOI_RETURN_IF_ERROR / HOI_ASSIGN_OR_RETURN -------------------------------------------

int g_evaluations = 0;

Status counted(Status s) {
  ++g_evaluations;
  return s;
}

Result<int> parse_positive(int v) {
  ++g_evaluations;
  if (v <= 0) return invalid_argument("value " + std::to_string(v) + " is not positive");
  return v;
}

Status two_steps(Status first, Status second, bool* reached_end) {
  HOI_RETURN_IF_ERROR(counted(std::move(first)));
  HOI_RETURN_IF_ERROR(counted(std::move(second)));
  *reached_end = true;
  return {};
}

Result<int> sum_of_positives(int a, int b, bool* reached_end) {
  HOI_ASSIGN_OR_RETURN(const int x, parse_positive(a));
  HOI_ASSIGN_OR_RETURN(const int y, parse_positive(b));
  *reached_end = true;
  return x + y;
}

Status assign_in_status_function(int a, int* out) {
  HOI_ASSIGN_OR_RETURN(*out, parse_positive(a));
  return {};
}

Result<std::unique_ptr<int>> make_box(int v) {
  if (v < 0) return out_of_range("negative");
  return std::make_unique<int>(v);
}

Result<int> unbox(int v) {
  HOI_ASSIGN_OR_RETURN(std::unique_ptr<int> box, make_box(v));
  return *box + 1;
}

TEST(StatusMacros, ReturnIfErrorPassesOk) {
  g_evaluations = 0;
  bool reached = false;
  EXPECT_TRUE(two_steps({}, {}, &reached).ok());
  EXPECT_TRUE(reached);
  EXPECT_EQ(g_evaluations, 2);  // each expression evaluated exactly once
}

TEST(StatusMacros, ReturnIfErrorReturnsFirstError) {
  g_evaluations = 0;
  bool reached = false;
  const Status s = two_steps(not_found("first"), internal_error("second"), &reached);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "first");
  EXPECT_FALSE(reached);
  EXPECT_EQ(g_evaluations, 1);  // stopped before the second step

  g_evaluations = 0;
  const Status t = two_steps({}, internal_error("second"), &reached);
  EXPECT_EQ(t.code(), StatusCode::kInternal);
  EXPECT_EQ(t.message(), "second");
  EXPECT_FALSE(reached);
  EXPECT_EQ(g_evaluations, 2);
}

TEST(StatusMacros, AssignOrReturnBindsValues) {
  g_evaluations = 0;
  bool reached = false;
  const Result<int> r = sum_of_positives(3, 4, &reached);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, 7);
  EXPECT_TRUE(reached);
  EXPECT_EQ(g_evaluations, 2);
}

TEST(StatusMacros, AssignOrReturnPropagatesError) {
  g_evaluations = 0;
  bool reached = false;
  const Result<int> r = sum_of_positives(3, -1, &reached);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message(), "value -1 is not positive");
  EXPECT_FALSE(reached);
  EXPECT_EQ(g_evaluations, 2);

  g_evaluations = 0;
  const Result<int> first = sum_of_positives(0, 5, &reached);
  ASSERT_FALSE(first.ok());
  EXPECT_EQ(first.status().message(), "value 0 is not positive");
  EXPECT_EQ(g_evaluations, 1);
}

TEST(StatusMacros, AssignOrReturnInStatusFunction) {
  int out = 0;
  EXPECT_TRUE(assign_in_status_function(9, &out).ok());
  EXPECT_EQ(out, 9);
  out = 0;
  const Status s = assign_in_status_function(-2, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(out, 0);
}

TEST(StatusMacros, AssignOrReturnMovesMoveOnlyValues) {
  const Result<int> r = unbox(41);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, 42);
  const Result<int> e = unbox(-1);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace hoi
