#include "preprocess/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

}  // namespace hoi::pre
