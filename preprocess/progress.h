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

#include <chrono>
#include <cstdint>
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

/// One progress event as a single JSON line without the trailing newline:
/// {"stage":"clean_source","fraction":0.42,"message":"..."} (hoi.v1.PreprocessProgress of
/// proto/hoi/v1/admin.proto, printed by protobuf's JSON mapping; the fraction is clamped to
/// [0, 1] and rounded to 4 decimals, a non-finite one written as 0).
std::string progress_json_line(std::string_view stage, double fraction, std::string_view message);

/// The outcome a successful run's "done" line carries.
struct ProgressOutcome {
  std::string out;         ///< the map file written
  bool fold_free = false;  ///< no inverted tet
  std::uint32_t tets = 0;
  std::uint32_t inverted_tets = 0;  ///< after the fold-free stage
  double seconds = 0.0;             ///< the whole run, wall clock
};

/// How `hoi-preprocess pair` shows progress. kBar: one line per stage on stderr, redrawn in
/// place. kJson: one line per event on stdout (progress_json_line), ending with a "done" or an
/// "error" line; the daemon reads these from its child process.
enum class ProgressMode { kNone, kBar, kJson };

/// Prints the events of a PairProgressFn (pair_pipeline.h) in one ProgressMode. Events are
/// throttled to steps of 1% or one a second; a stage's first and last events always show, so
/// fractions stay monotone per stage and every stage is seen to finish. Not thread-safe: call
/// it from the thread that runs the pipeline.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(ProgressMode mode) : mode_(mode) {}

  /// One event of `stage`: `fraction` done (0..1), `message` what it is doing.
  void event(std::string_view stage, double fraction, std::string_view message);

  /// The last line on success: {"stage":"done","fraction":1,"message":...,"out":...,
  /// "fold_free":...,"tets":...,"inverted_tets":...,"seconds":...}. kJson only; in kBar mode
  /// it ends the bar's line.
  void done(const std::string& message, const ProgressOutcome& outcome);

  /// The last line on failure: {"stage":"error","message":...,"failed_stage":...,"exit_code":N}.
  /// kJson only; in kBar mode it ends the bar's line.
  void error(const std::string& message, const std::string& failed_stage, int exit_code);

  bool json() const { return mode_ == ProgressMode::kJson; }

 private:
  void finish_bar();

  ProgressMode mode_;
  std::string stage_;  ///< the stage of the last shown event; empty before the first
  double last_fraction_ = 0.0;
  std::chrono::steady_clock::time_point last_time_{};
};

}  // namespace hoi::pre
