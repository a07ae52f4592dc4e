// `hoi-preprocess pair`: raw meshes + a pair spec -> .hoimap (pair_pipeline.h), with progress
// as a bar or JSON lines and a JSON report.
//
// Exit codes: 0 a fold-free map was written; 2 bad spec or input (before any work, or a mesh
// that cannot be read); 3 the map still has inverted tets after the fold-free stage (not
// written unless --allow-folds); 4 the map is fold-free but a contact part (seat top, rim) of I1
// or I2 is farther from the raw object than the spec's max_contact_p95_m (not written unless
// --allow-unfaithful); 1 any other failure.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "core/map/map_file.h"
#include "preprocess/cli/command.h"
#include "preprocess/pair_pipeline.h"
#include "preprocess/pair_spec.h"
#include "preprocess/progress.h"
#include "preprocess/report.h"

namespace hoi::pre::cli {
namespace {

struct PairArgs {
  std::string spec, out, report, progress, keep_intermediate;
  bool allow_folds = false;
  bool allow_unfaithful = false;
};

/// The message for a map that kept inverted tets, with what the user can do about it.
std::string folds_message(const PairSummary& summary) {
  if (summary.map_stats.inverted_tets_after == 0) {
    return "the map's I2 intersects itself (" + std::to_string(summary.final_self_intersections) +
           " pairs of triangles cross; no tet is inverted); not written. Add landmarks, or pass "
           "--allow-folds to "
           "write it anyway";
  }
  return "the map still has " + std::to_string(summary.map_stats.inverted_tets_after) +
         " inverted tets after the fold-free stage (of " + std::to_string(summary.map_stats.tets) +
         ")" +
         (summary.unfixable_tets > 0 && !summary.fold_free_stage.slack_used
              ? ", " + std::to_string(summary.unfixable_tets) +
                    " of them with all four vertices on the fixed surfaces I and E, which no "
                    "untangling can move "
                    "while I2 is held exactly (map.surface_slack: false); not written. Turn "
                    "surface slack on, add "
                    "landmarks, or pass --allow-folds to write it anyway"
              : "; not written. The correspondence is not good enough for a fold-free map in the "
                "time budget: add "
                "landmarks, raise map.untangle_time_limit_s, or pass --allow-folds to write it "
                "anyway");
}

int run_pair_command(const PairArgs& a) {
  ProgressMode mode = isatty(fileno(stderr)) ? ProgressMode::kBar : ProgressMode::kNone;
  if (a.progress == "json") {
    mode = ProgressMode::kJson;
  } else if (a.progress == "bar") {
    mode = ProgressMode::kBar;
  } else if (a.progress == "none") {
    mode = ProgressMode::kNone;
  } else if (!a.progress.empty()) {
    std::fprintf(stderr, "hoi-preprocess: --progress must be json, bar or none\n");
    return 2;
  }
  ProgressPrinter printer(mode);
  FILE* const info = printer.json() ? stderr : stdout;  // stdout carries only JSON lines then
  auto refuse = [&](const Status& st, const std::string& stage) {
    const int code = fail(st);
    printer.error(st.message(), stage, code);
    return code;
  };
  auto spec = load_pair_spec(a.spec);
  if (!spec.ok()) return refuse(spec.status(), "spec");
  // Outputs must be writable before 30 s of work are spent on them.
  for (const std::string* path : {&a.out, &a.report}) {
    if (path->empty()) continue;
    const std::filesystem::path p = std::filesystem::absolute(*path);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec))
      return refuse(invalid_argument(*path + " is a directory"), "spec");
    if (!std::filesystem::is_directory(p.parent_path(), ec)) {
      return refuse(not_found("the directory of " + *path + " does not exist"), "spec");
    }
  }
  PairRunOptions options;
  options.keep_intermediate_dir = a.keep_intermediate;
  options.stop_if_unfixable = !a.allow_folds;
  if (mode != ProgressMode::kNone) {
    options.progress = [&printer](std::string_view stage, double f, std::string_view m) {
      printer.event(stage, f, m);
    };
  }
  PairSummary summary;
  auto built = run_pair(*spec, options, &summary);
  Status status = built.ok() ? Status{} : built.status();
  int code = 0;
  if (built.ok() && !summary.fold_free() && !a.allow_folds) {
    status = failed_precondition(folds_message(summary));
    summary.failed_stage = "build_map";
    code = 3;
  } else if (built.ok() && !summary.faithful && !a.allow_unfaithful) {
    status = failed_precondition(
        "the map does not follow the raw objects where people touch them: " + summary.unfaithful +
        "; not written (the avatar would sink into or float above the object there). "
        "Check the cleanup's report, add landmarks, or pass --allow-unfaithful to write it anyway");
    summary.failed_stage = "fidelity";
    code = 4;
  }
  if (status.ok()) {
    if (Status w = map::write_map_file(a.out, *built); !w.ok()) {
      status = w;
      summary.failed_stage = "write";
    }
  }
  if (!a.report.empty()) {
    if (Status w = write_text(a.report, pair_report_json(*spec, summary, status)); !w.ok()) {
      if (status.ok()) status = w;
    }
  }
  if (!status.ok()) {
    if (code == 0) code = exit_code_of(status);
    std::fprintf(stderr, "hoi-preprocess: %s\n", status.to_string().c_str());
    printer.error(status.message(), summary.failed_stage, code);
    return code;
  }
  const map::MapStats& m = summary.map_stats;
  const CorrespondSummary& c = summary.correspond;
  const PairTimings& t = summary.timings;
  std::fprintf(info,
               "%s: %u tets, inverted %u -> %u; clean offsets (mean/max) source %.4f/%.4f m, "
               "target %.4f/%.4f m; "
               "residuals O1''->O2' %.4f/%.4f m, O2'->O1'' %.4f/%.4f m; %d flipped triangles; "
               "I2 gave way at %d of %d vertices (mean %.4f, max %.4f m)\n"
               "timings: import %.2f s, clean source %.2f s, clean target %.2f s, correspond %.2f "
               "s, build-map %.2f s, "
               "total %.2f s\n",
               a.out.c_str(), m.tets, m.inverted_tets_before, m.inverted_tets_after,
               summary.source.clean.shrink.mean_offset_m, summary.source.clean.shrink.max_offset_m,
               summary.target.clean.shrink.mean_offset_m, summary.target.clean.shrink.max_offset_m,
               c.mean_residual_m, c.max_residual_m, c.mean_back_residual_m, c.max_back_residual_m,
               c.flipped_triangles, summary.fold_free_stage.slack_vertices,
               static_cast<int>(m.inner_vertices), summary.fold_free_stage.slack_mean_m,
               summary.fold_free_stage.slack_max_m, t.import_s, t.clean_source_s, t.clean_target_s,
               t.correspond_s, t.build_map_s, t.total_s);
  ProgressOutcome outcome;
  outcome.out = a.out;
  outcome.fold_free = summary.fold_free();
  outcome.tets = m.tets;
  outcome.inverted_tets = m.inverted_tets_after;
  outcome.seconds = t.total_s;
  printer.done("wrote " + a.out, outcome);
  return 0;
}

}  // namespace

Command add_pair_command(CLI::App& app) {
  auto a = std::make_shared<PairArgs>();
  auto* pa = app.add_subcommand(
      "pair", "Raw meshes + pair spec -> .hoimap: clean x2, correspond, build-map");
  pa->add_option("--spec", a->spec, "Pair spec (YAML; see README \"Pair spec\" and config/pairs/)")
      ->required();
  pa->add_option("--out", a->out,
                 "Output .hoimap file (written only if the whole pipeline succeeds)")
      ->required();
  pa->add_option("--report", a->report, "Write a JSON report (also on failure)");
  pa->add_option("--progress", a->progress,
                 "json|bar|none (default: bar on a terminal, else none)");
  pa->add_option("--keep-intermediate", a->keep_intermediate,
                 "Write every stage's meshes (OBJ) into this directory");
  pa->add_flag("--allow-folds", a->allow_folds,
               "Write the map even if inverted tets remain (exit 0)");
  pa->add_flag("--allow-unfaithful", a->allow_unfaithful,
               "Write the map even if a contact part misses the raw object by more than "
               "max_contact_p95_m (exit 0)");
  return {pa, [a] { return run_pair_command(*a); }};
}

}  // namespace hoi::pre::cli
