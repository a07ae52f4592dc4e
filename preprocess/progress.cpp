#include "preprocess/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace hoi::pre {

ProgressFn sub_progress(const ProgressFn& parent, double begin, double end) {
  if (!parent) return {};
  return [parent, begin, end](double fraction, std::string_view message) {
    parent(begin + (end - begin) * std::clamp(fraction, 0.0, 1.0), message);
  };
}

std::string json_quote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('"');
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out.push_back(c);
        }
    }
  }
  out.push_back('"');
  return out;
}

std::string progress_json_line(std::string_view stage, double fraction, std::string_view message) {
  char number[32];
  // Non-finite fractions would not be JSON; callers never pass them, but a line must parse.
  std::snprintf(number, sizeof number, "%.4f", std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0);
  return "{\"stage\":" + json_quote(stage) + ",\"fraction\":" + number + ",\"message\":" + json_quote(message) + "}";
}

void ProgressPrinter::event(std::string_view stage, double fraction, std::string_view message) {
  using Clock = std::chrono::steady_clock;
  const auto now = Clock::now();
  const bool new_stage = stage != stage_;
  const bool due = new_stage || fraction >= last_fraction_ + 0.01 || (fraction >= 1.0 && last_fraction_ < 1.0) ||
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
    std::fprintf(stderr, "\r%-13s [%s] %3d%% %-60s", stage_.c_str(), bar.c_str(), static_cast<int>(fraction * 100 + 0.5),
                 msg.c_str());
    std::fflush(stderr);
  }
}

void ProgressPrinter::done(const std::string& message, const std::string& extra_fields) {
  finish_bar();
  if (mode_ != ProgressMode::kJson) return;
  std::string line = progress_json_line("done", 1.0, message);
  line.pop_back();
  std::printf("%s%s}\n", line.c_str(), extra_fields.c_str());
  std::fflush(stdout);
}

void ProgressPrinter::error(const std::string& message, const std::string& failed_stage, int exit_code) {
  finish_bar();
  if (mode_ != ProgressMode::kJson) return;
  std::printf("{\"stage\":\"error\",\"message\":%s,\"failed_stage\":%s,\"exit_code\":%d}\n", json_quote(message).c_str(),
              json_quote(failed_stage).c_str(), exit_code);
  std::fflush(stdout);
}

void ProgressPrinter::finish_bar() {
  if (mode_ == ProgressMode::kBar && !stage_.empty()) std::fputc('\n', stderr);
  stage_.clear();
}

}  // namespace hoi::pre
