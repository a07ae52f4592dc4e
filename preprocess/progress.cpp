#include "preprocess/progress.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/common/utf8.h"
#include "hoi/v1/admin.pb.h"

namespace hoi::pre {

ProgressFn sub_progress(const ProgressFn& parent, double begin, double end) {
  if (!parent) return {};
  return [parent, begin, end](double fraction, std::string_view message) {
    parent(begin + (end - begin) * std::clamp(fraction, 0.0, 1.0), message);
  };
}

namespace {

/// One line of JSON, field names as in the .proto, only the fields set.
std::string json_line(const hoi::v1::PreprocessProgress& line) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string out;
  // Fails only on invalid UTF-8 in a string field, which utf8_sanitized rules out.
  (void)google::protobuf::util::MessageToJsonString(line, &out, options);
  return out;
}

/// `v` to `decimals` places (dividing, so the double is the one nearest the short decimal and
/// prints as it); non-finite as 0.
double rounded(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::isfinite(v) ? std::round(v * scale) / scale : 0.0;
}

}  // namespace

std::string progress_json_line(std::string_view stage, double fraction, std::string_view message) {
  hoi::v1::PreprocessProgress line;
  line.set_stage(utf8_sanitized(stage));
  line.set_fraction(rounded(std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0, 4));
  line.set_message(utf8_sanitized(message));
  return json_line(line);
}

void ProgressPrinter::event(std::string_view stage, double fraction, std::string_view message) {
  using Clock = std::chrono::steady_clock;
  const auto now = Clock::now();
  const bool new_stage = stage != stage_;
  const bool due = new_stage || fraction >= last_fraction_ + 0.01 ||
                   (fraction >= 1.0 && last_fraction_ < 1.0) ||
                   now - last_time_ >= std::chrono::seconds(1);
  if (!due) return;
  if (new_stage && mode_ == ProgressMode::kBar && !stage_.empty()) std::fputc('\n', stderr);
  stage_ = std::string(stage);
  last_fraction_ = fraction;
  last_time_ = now;
  if (mode_ == ProgressMode::kJson) {
    std::printf("%s\n", progress_json_line(stage, fraction, message).c_str());
    std::fflush(stdout);
  } else if (mode_ == ProgressMode::kBar) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth + 0.5);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::string msg(message.substr(0, 60));
    std::fprintf(stderr, "\r%-13s [%s] %3d%% %-60s", stage_.c_str(), bar.c_str(),
                 static_cast<int>(fraction * 100 + 0.5), msg.c_str());
    std::fflush(stderr);
  }
}

void ProgressPrinter::done(const std::string& message, const ProgressOutcome& outcome) {
  finish_bar();
  if (mode_ != ProgressMode::kJson) return;
  hoi::v1::PreprocessProgress line;
  line.set_stage("done");
  line.set_fraction(1.0);
  line.set_message(utf8_sanitized(message));
  line.set_out(utf8_sanitized(outcome.out));
  line.set_fold_free(outcome.fold_free);
  line.set_tets(outcome.tets);
  line.set_inverted_tets(outcome.inverted_tets);
  line.set_seconds(rounded(outcome.seconds, 3));
  std::printf("%s\n", json_line(line).c_str());
  std::fflush(stdout);
}

void ProgressPrinter::error(const std::string& message, const std::string& failed_stage,
                            int exit_code) {
  finish_bar();
  if (mode_ != ProgressMode::kJson) return;
  hoi::v1::PreprocessProgress line;
  line.set_stage("error");
  line.set_message(utf8_sanitized(message));
  line.set_failed_stage(utf8_sanitized(failed_stage));
  line.set_exit_code(exit_code);
  std::printf("%s\n", json_line(line).c_str());
  std::fflush(stdout);
}

void ProgressPrinter::finish_bar() {
  if (mode_ == ProgressMode::kBar && !stage_.empty()) std::fputc('\n', stderr);
  stage_.clear();
}

}  // namespace hoi::pre
