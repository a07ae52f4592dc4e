#pragma once
/// \file
/// Progress reporting of the offline stages: the callback every stage's options can carry, and
/// the one-line JSON format `hoi-preprocess pair --progress=json` prints (which the daemon reads
/// from its child process to follow a registration job).
///
/// A stage calls its callback with a fraction in [0, 1] of its own work, non-decreasing, and a
/// short human-readable message, at the granularity of its outer loop (a shrink step, an NICP
/// solve, a slab of the distance grid), never per vertex. The callback runs on the thread that
/// called the stage.

#include <functional>
#include <string>
#include <string_view>

namespace hoi::pre {

/// `fraction` of the stage's work done (0..1, non-decreasing), `message` what it is doing.
using ProgressFn = std::function<void(double fraction, std::string_view message)>;

/// Calls `fn` if set. Keeps call sites short where the callback is optional.
inline void report_progress(const ProgressFn& fn, double fraction, std::string_view message) {
  if (fn) fn(fraction, message);
}

/// A ProgressFn that maps a sub-step's [0, 1] onto [begin, end] of the parent's fraction.
ProgressFn sub_progress(const ProgressFn& parent, double begin, double end);

/// `text` as a JSON string literal (quotes included; control characters, quotes and
/// backslashes escaped; bytes >= 0x80 passed through, so UTF-8 stays UTF-8).
std::string json_quote(std::string_view text);

/// One progress event as a single JSON line without the trailing newline:
/// {"stage":"clean_source","fraction":0.42,"message":"..."}.
std::string progress_json_line(std::string_view stage, double fraction, std::string_view message);

}  // namespace hoi::pre
