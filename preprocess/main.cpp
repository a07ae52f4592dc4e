// hoi-preprocess: the offline stage. Licence: AGPL-3.0-or-later as a whole, since it links
// TetGen (see README "Licences").
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <algorithm>
#include <cctype>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "core/assets/chair_template.h"
#include "core/assets/glass_template.h"
#include "core/assets/grasp_motion.h"
#include "core/assets/sit_motion.h"
#include "core/map/map_file.h"
#include "core/map/spatial_map.h"
#include "preprocess/build_map.h"
#include "preprocess/mesh_io.h"
#include "preprocess/clean.h"
#include "preprocess/nonrigid_icp.h"
#include "preprocess/pair_pipeline.h"
#include "preprocess/pair_spec.h"
#include "preprocess/progress.h"
#include "preprocess/scene_import.h"

namespace {

using hoi::Status;

int fail(const Status& s) {
  std::fprintf(stderr, "hoi-preprocess: %s\n", s.to_string().c_str());
  return s.code() == hoi::StatusCode::kInvalidArgument || s.code() == hoi::StatusCode::kNotFound ? 2 : 1;
}

const char* region_name(hoi::map::Region r) {
  switch (r) {
    case hoi::map::Region::kExterior: return "exterior";
    case hoi::map::Region::kInterior: return "interior";
    case hoi::map::Region::kOutside: return "outside";
  }
  return "outside";
}

int write_template(const hoi::Result<hoi::geo::TriMesh>& mesh, const std::string& path) {
  if (!mesh.ok()) return fail(mesh.status());
  if (Status s = hoi::pre::write_tri_mesh(path, *mesh); !s.ok()) return fail(s);
  std::printf("%s: %zu vertices, %zu triangles\n", path.c_str(), mesh->num_vertices(), mesh->num_triangles());
  return 0;
}

Status write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) return {hoi::StatusCode::kUnavailable, "cannot write " + path};
  out << text;
  if (!out) return {hoi::StatusCode::kUnavailable, "cannot write " + path};
  return {};
}

struct BuildArgs {
  std::string source, target, out, report;
  bool floor = false;
  bool no_untangle = false;
  double radius = 0.0, max_tet_volume = 0.0, quality = 1.6, outer_edge = 0.0;
};

int run_build_map(const BuildArgs& a) {
  auto src = hoi::pre::read_tri_mesh(a.source);
  if (!src.ok()) return fail(src.status());
  auto dst = hoi::pre::read_tri_mesh(a.target);
  if (!dst.ok()) return fail(dst.status());
  hoi::pre::BuildMapOptions opt;
  opt.space.floor_mode = a.floor;
  opt.space.outer_radius_m = a.radius;
  opt.space.max_tet_volume_m3 = a.max_tet_volume;
  opt.space.radius_edge_ratio = a.quality;
  opt.space.outer_edge_m = a.outer_edge;
  opt.untangle_enabled = !a.no_untangle;
  opt.source_name = a.source;
  opt.target_name = a.target;
  auto built = hoi::pre::build_map(*src, *dst, opt);
  if (!built.ok()) return fail(built.status());
  const hoi::map::MapStats& s = built->stats;
  if (Status w = hoi::map::write_map_file(a.out, *built); !w.ok()) return fail(w);
  if (!a.report.empty()) {
    if (Status w = write_text(a.report, hoi::map::map_stats_json(s)); !w.ok()) return fail(w);
  }
  std::printf(
      "%s: %u vertices, %u tets (%u interior), R = %.3f m, inverted tets %u -> %u, "
      "min det J %.4g -> %.4g\n"
      "timings: tetgen %.3f s, solve %.3f s, untangle %.3f s, total %.3f s\n",
      a.out.c_str(), s.vertices, s.tets, s.interior_tets, built->build.outer_radius_m,
      s.inverted_tets_before, s.inverted_tets_after, s.min_jacobian_det_before,
      s.min_jacobian_det, s.timings.tetgen_s, s.timings.solve_s, s.timings.untangle_s,
      s.timings.total_s);
  return 0;
}

int run_query(const std::string& map_path, const std::string& points, const std::string& out_path) {
  auto data = hoi::map::read_map_file(map_path);
  if (!data.ok()) return fail(data.status());
  auto sm = hoi::map::SpatialMap::create(std::move(data).value());
  if (!sm.ok()) return fail(sm.status());
  std::ifstream in(points);
  if (!in) return fail(hoi::not_found("cannot open " + points));
  std::ostringstream out;
  std::string line;
  int line_no = 0;
  std::int32_t hint = -1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    double x = 0, y = 0, z = 0;
    char tail = 0;
    if (std::sscanf(line.c_str(), "%lf , %lf , %lf %c", &x, &y, &z, &tail) != 3 ||
        !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      return fail(hoi::invalid_argument(points + ":" + std::to_string(line_no) +
                                        ": expected three finite numbers 'x,y,z', got '" +
                                        line + "'"));
    }
    const auto m = (*sm)->map_point(hoi::Vec3(x, y, z), &hint);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.10g,%.10g,%.10g,%s\n", m.p_in_target.x(),
                  m.p_in_target.y(), m.p_in_target.z(), region_name(m.region));
    out << buf;
  }
  if (out_path.empty()) {
    std::cout << out.str();
  } else if (Status w = write_text(out_path, out.str()); !w.ok()) {
    return fail(w);
  }
  return 0;
}

// `pair`: how progress is shown. Bar: one line per stage on stderr, redrawn in place. JSON: one
// line per event on stdout ({"stage", "fraction", "message"}), ending with a "done" or "error"
// line; the daemon reads these from its child process.
enum class ProgressMode { kNone, kBar, kJson };

class ProgressPrinter {
 public:
  explicit ProgressPrinter(ProgressMode mode) : mode_(mode) {}

  void event(std::string_view stage, double fraction, std::string_view message) {
    using Clock = std::chrono::steady_clock;
    const auto now = Clock::now();
    const bool new_stage = stage != stage_;
    // Throttled to steps of 1% or one line a second; a stage's first and last events always
    // show, so fractions stay monotone per stage and every stage is seen to finish.
    const bool due = new_stage || fraction >= last_fraction_ + 0.01 || (fraction >= 1.0 && last_fraction_ < 1.0) ||
                     now - last_time_ >= std::chrono::seconds(1);
    if (!due) return;
    if (new_stage && mode_ == ProgressMode::kBar && !stage_.empty()) std::fputc('\n', stderr);
    stage_ = std::string(stage);
    last_fraction_ = fraction;
    last_time_ = now;
    if (mode_ == ProgressMode::kJson) {
      std::printf("%s\n", hoi::pre::progress_json_line(stage, fraction, message).c_str());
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

  /// The last line: {"stage":"done",...} with the outcome's fields appended.
  void done(const std::string& message, const std::string& extra_fields) {
    finish_bar();
    if (mode_ != ProgressMode::kJson) return;
    std::string line = hoi::pre::progress_json_line("done", 1.0, message);
    line.pop_back();
    std::printf("%s%s}\n", line.c_str(), extra_fields.c_str());
    std::fflush(stdout);
  }

  void error(const std::string& message, const std::string& failed_stage, int exit_code) {
    finish_bar();
    if (mode_ != ProgressMode::kJson) return;
    std::printf("{\"stage\":\"error\",\"message\":%s,\"failed_stage\":%s,\"exit_code\":%d}\n",
                hoi::pre::json_quote(message).c_str(), hoi::pre::json_quote(failed_stage).c_str(), exit_code);
    std::fflush(stdout);
  }

  bool json() const { return mode_ == ProgressMode::kJson; }

 private:
  void finish_bar() {
    if (mode_ == ProgressMode::kBar && !stage_.empty()) std::fputc('\n', stderr);
    stage_.clear();
  }

  ProgressMode mode_;
  std::string stage_;
  double last_fraction_ = 0.0;
  std::chrono::steady_clock::time_point last_time_{};
};

struct PairArgs {
  std::string spec, out, report, progress, keep_intermediate;
  bool allow_folds = false;
};

// Exit codes: 0 a fold-free map was written; 2 bad spec or input (before any work, or a mesh
// that cannot be read); 3 the map still has inverted tets after the fold-free stage (not
// written unless --allow-folds); 1 any other failure.
int run_pair(const PairArgs& a) {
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
  auto spec = hoi::pre::load_pair_spec(a.spec);
  if (!spec.ok()) return refuse(spec.status(), "spec");
  // Outputs must be writable before 30 s of work are spent on them.
  for (const std::string* path : {&a.out, &a.report}) {
    if (path->empty()) continue;
    const std::filesystem::path p = std::filesystem::absolute(*path);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) return refuse(hoi::invalid_argument(*path + " is a directory"), "spec");
    if (!std::filesystem::is_directory(p.parent_path(), ec)) {
      return refuse(hoi::not_found("the directory of " + *path + " does not exist"), "spec");
    }
  }
  hoi::pre::PairRunOptions options;
  options.keep_intermediate_dir = a.keep_intermediate;
  options.stop_if_unfixable = !a.allow_folds;
  if (mode != ProgressMode::kNone) {
    options.progress = [&printer](std::string_view stage, double f, std::string_view m) { printer.event(stage, f, m); };
  }
  hoi::pre::PairSummary summary;
  auto built = hoi::pre::run_pair(*spec, options, &summary);
  Status status = built.ok() ? Status{} : built.status();
  int code = 0;
  if (built.ok() && !summary.fold_free() && !a.allow_folds) {
    status = hoi::failed_precondition(
        "the map still has " + std::to_string(summary.map_stats.inverted_tets_after) +
        " inverted tets after the fold-free stage (of " + std::to_string(summary.map_stats.tets) + ")" +
        (summary.unfixable_tets > 0 && !summary.fold_free_stage.slack_used
             ? ", " + std::to_string(summary.unfixable_tets) +
                   " of them with all four vertices on the fixed surfaces I and E, which no untangling can move "
                   "while I2 is held exactly (map.surface_slack: false); not written. Turn surface slack on, add "
                   "landmarks, or pass --allow-folds to write it anyway"
             : "; not written. The correspondence is not good enough for a fold-free map in the time budget: add "
               "landmarks, raise map.untangle_time_limit_s, or pass --allow-folds to write it anyway"));
    summary.failed_stage = "build_map";
    code = 3;
  }
  if (status.ok()) {
    if (Status w = hoi::map::write_map_file(a.out, *built); !w.ok()) {
      status = w;
      summary.failed_stage = "write";
    }
  }
  if (!a.report.empty()) {
    if (Status w = write_text(a.report, hoi::pre::pair_report_json(*spec, summary, status)); !w.ok()) {
      if (status.ok()) status = w;
    }
  }
  if (!status.ok()) {
    if (code == 0) code = status.code() == hoi::StatusCode::kInvalidArgument || status.code() == hoi::StatusCode::kNotFound ? 2 : 1;
    std::fprintf(stderr, "hoi-preprocess: %s\n", status.to_string().c_str());
    printer.error(status.message(), summary.failed_stage, code);
    return code;
  }
  const hoi::map::MapStats& m = summary.map_stats;
  const hoi::pre::NicpSummary& c = summary.correspond;
  const hoi::pre::PairTimings& t = summary.timings;
  std::fprintf(info,
               "%s: %u tets, inverted %u -> %u; clean offsets (mean/max) source %.4f/%.4f m, target %.4f/%.4f m; "
               "residuals O1''->O2' %.4f/%.4f m, O2'->O1'' %.4f/%.4f m; %d flipped triangles; "
               "I2 gave way at %d of %d vertices (mean %.4f, max %.4f m)\n"
               "timings: import %.2f s, clean source %.2f s, clean target %.2f s, correspond %.2f s, build-map %.2f s, "
               "total %.2f s\n",
               a.out.c_str(), m.tets, m.inverted_tets_before, m.inverted_tets_after, summary.source.clean.shrink.mean_offset_m,
               summary.source.clean.shrink.max_offset_m, summary.target.clean.shrink.mean_offset_m,
               summary.target.clean.shrink.max_offset_m, c.mean_residual_m, c.max_residual_m, c.mean_back_residual_m,
               c.max_back_residual_m, c.flipped_triangles, summary.fold_free_stage.slack_vertices,
               static_cast<int>(m.inner_vertices), summary.fold_free_stage.slack_mean_m, summary.fold_free_stage.slack_max_m, t.import_s, t.clean_source_s, t.clean_target_s, t.correspond_s,
               t.build_map_s, t.total_s);
  char extra[256];
  std::snprintf(extra, sizeof extra, ",\"out\":%s,\"fold_free\":%s,\"tets\":%u,\"inverted_tets\":%u,\"seconds\":%.3f",
                hoi::pre::json_quote(a.out).c_str(), summary.fold_free() ? "true" : "false", m.tets, m.inverted_tets_after,
                t.total_s);
  printer.done("wrote " + a.out, extra);
  return 0;
}

int run_inspect(const std::string& map_path) {
  auto data = hoi::map::read_map_file(map_path);
  if (!data.ok()) return fail(data.status());
  std::cout << hoi::map::map_summary_json(*data) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hoi-preprocess: object meshes -> .hoimap spatial maps (Kim et al. 2016)"};
  app.require_subcommand(1);

  BuildArgs build;
  auto* b = app.add_subcommand("build-map", "Build a spatial map from two inner surfaces that "
                                            "share one connectivity");
  b->add_option("--source", build.source, "I1: the source object's surface (OBJ/PLY/OFF/STL)")->required();
  b->add_option("--target", build.target, "I2: the target object's surface, same connectivity")->required();
  b->add_option("--out", build.out, "Output .hoimap file")->required();
  b->add_flag("--floor", build.floor, "Floor mode: half ball y >= 0 (chairs, sofas, bikes)");
  b->add_option("--radius", build.radius, "Outer radius R in metres (default: from the objects' size)");
  b->add_option("--max-tet-volume", build.max_tet_volume, "Maximum tet volume, m^3 (default: none)");
  b->add_option("--quality", build.quality, "TetGen radius-edge ratio bound (default 1.6)");
  b->add_option("--outer-edge", build.outer_edge, "Edge length on E in metres (default R/3)");
  b->add_flag("--no-untangle", build.no_untangle, "Skip the fold-free stage (for comparison)");
  b->add_option("--report", build.report, "Write the build report as JSON");

  std::string q_map, q_points, q_out;
  auto* q = app.add_subcommand("query", "Map points (CSV x,y,z per line) through a map");
  q->add_option("--map", q_map, ".hoimap file")->required();
  q->add_option("--points", q_points, "CSV input, one x,y,z per line (# comments allowed)")->required();
  q->add_option("--out", q_out, "CSV output x,y,z,region (default: stdout)");

  std::string i_map;
  auto* ins = app.add_subcommand("inspect", "Print a map's header and stats as JSON");
  ins->add_option("--map", i_map, ".hoimap file")->required();

  auto* tmpl = app.add_subcommand("template", "Write a procedural test object");
  tmpl->require_subcommand(1);
  hoi::assets::ChairParams chair;
  hoi::assets::ChairTemplate chair_tmpl;
  std::string chair_out;
  auto* tc = tmpl->add_subcommand("chair", "Parametric chair (same triangulation for all parameters)");
  tc->add_option("--out", chair_out, "Output mesh file")->required();
  tc->add_option("--seat-height", chair.seat_height_m, "metres");
  tc->add_option("--seat-width", chair.seat_width_m, "metres");
  tc->add_option("--seat-depth", chair.seat_depth_m, "metres");
  tc->add_option("--seat-thickness", chair.seat_thickness_m, "metres");
  tc->add_option("--back-height", chair.back_height_m, "metres above the seat");
  tc->add_option("--back-angle", chair.back_angle_rad, "radians, backward tilt");
  tc->add_option("--leg-thickness", chair.leg_thickness_m, "metres");
  tc->add_option("--armrest-height", chair.armrest_height_m, "metres above the seat");
  tc->add_flag("--armrests", chair_tmpl.armrests, "Cantilevered armrests (another template)");
  tc->add_option("--resolution", chair_tmpl.resolution, "Subdivision level 1..8 (default 2)");
  hoi::assets::GlassParams glass;
  hoi::assets::GlassTemplate glass_tmpl;
  std::string glass_out;
  auto* tg = tmpl->add_subcommand("glass", "Parametric glass (solid of revolution with a cavity)");
  tg->add_option("--out", glass_out, "Output mesh file")->required();
  tg->add_option("--height", glass.height_m, "metres");
  tg->add_option("--bottom-radius", glass.bottom_radius_m, "metres");
  tg->add_option("--top-radius", glass.top_radius_m, "metres");
  tg->add_option("--wall", glass.wall_thickness_m, "metres");
  tg->add_option("--base", glass.base_thickness_m, "metres");
  tg->add_option("--segments", glass_tmpl.segments, "around the axis");

  hoi::assets::SitDownParams sit;
  std::string sit_out;
  double sit_scale = 0.01;
  auto ts = tmpl->add_subcommand("sit-motion", "Scripted SMPL-22 sit-down motion (BVH)");
  ts->add_option("--out", sit_out, "Output BVH file")->required();
  ts->add_option("--seat-height", sit.seat_height_m, "metres (default 0.45)");
  ts->add_option("--body-height", sit.body_height_m, "metres (default 1.75)");
  ts->add_option("--units", sit_scale, "metres per BVH unit (default 0.01: centimetres)");
  hoi::assets::GlassParams grasp_glass;
  hoi::assets::GraspParams grasp;
  std::string grasp_out;
  double grasp_scale = 0.01;
  auto* tgm = tmpl->add_subcommand("grasp-motion", "Scripted MANO-16 hand grasping a template glass and sliding on it (BVH)");
  tgm->add_option("--out", grasp_out, "Output BVH file")->required();
  tgm->add_option("--height", grasp_glass.height_m, "the glass's height, metres (as template glass)");
  tgm->add_option("--bottom-radius", grasp_glass.bottom_radius_m, "metres");
  tgm->add_option("--top-radius", grasp_glass.top_radius_m, "metres");
  tgm->add_option("--wall", grasp_glass.wall_thickness_m, "metres");
  tgm->add_option("--base", grasp_glass.base_thickness_m, "metres");
  tgm->add_option("--grasp-height", grasp.grasp_height_m, "centre of the slide along the glass, metres");
  tgm->add_option("--slide", grasp.slide_m, "slide amplitude, metres");
  tgm->add_option("--frames", grasp.frames, "number of frames (30 fps)");
  tgm->add_option("--units", grasp_scale, "metres per BVH unit (default 0.01: centimetres)");
  std::string imp_in, imp_out, imp_up = "file";
  double imp_units = 0.0;
  auto* imp = app.add_subcommand("import", "Load a raw mesh of any format (Assimp) as metres, +Y up, and write it");
  imp->add_option("--in", imp_in, "OBJ, PLY, STL, OFF, glTF/GLB, DAE or FBX")->required();
  imp->add_option("--out", imp_out, "Output mesh (OBJ, PLY, OFF, STL)")->required();
  imp->add_option("--units", imp_units, "Metres per file unit (default: the file's own, else 1)");
  imp->add_option("--up", imp_up, "file|y|z: the file's up axis (default: trust the file)");
  std::string clean_in, clean_out, clean_report, clean_up = "file";
  double clean_units = 0.0;
  hoi::pre::OffsetOptions clean_opt;
  auto* cl = app.add_subcommand("clean", "Raw mesh -> closed genus-0 surface close to it (offset, decimate, shrink)");
  cl->add_option("--in", clean_in, "Raw mesh, any format import reads")->required();
  cl->add_option("--out", clean_out, "Output surface (OBJ, PLY, OFF, STL)")->required();
  cl->add_option("--resolution", clean_opt.resolution, "Grid cells along the longest side (default 64)");
  cl->add_option("--units", clean_units, "Metres per file unit (default: the file's own, else 1)");
  cl->add_option("--up", clean_up, "file|y|z");
  cl->add_option("--report", clean_report, "Write a JSON report");
  int clean_target = 3000;
  cl->add_option("--target-vertices", clean_target, "Decimate to about this many vertices (default 3000)");
  std::string co_source, co_target, co_out, co_landmarks, co_report;
  auto* co = app.add_subcommand("correspond", "Deform O1' onto O2' (non-rigid ICP): writes O1'' with O1's connectivity");
  co->add_option("--source", co_source, "O1': the cleaned source surface")->required();
  co->add_option("--target", co_target, "O2': the cleaned target surface")->required();
  std::string co_out_source, co_alignment = "bbox";
  co->add_option("--out,--out-target", co_out, "I2 = O1'' (use as build-map's --target, with O1' as --source)")->required();
  co->add_option("--out-source", co_out_source, "Also write I1 (= O1', the source as read) here");
  co->add_option("--landmarks", co_landmarks,
                 "Landmarks: YAML (the pair spec's list of {name, source, target}) or CSV lines name,sx,sy,sz,tx,ty,tz "
                 "(metres, object frames)");
  co->add_option("--alignment", co_alignment, "bbox|revolution (see the pair spec's correspond.alignment)");
  bool co_no_nonrigid = false;
  co->add_flag("--no-nonrigid", co_no_nonrigid, "Keep the aligned source (correspond.nonrigid: false)");
  co->add_option("--report", co_report, "Write a JSON report");
  bool co_floor = false;
  co->add_flag("--floor", co_floor, "Keep the floor: O1'' stays on and above y = 0 (floor-mode pairs)");
  bool co_no_rigid = false;
  co->add_flag("--no-rigid-icp", co_no_rigid, "Skip the rigid ICP after the bounding-box alignment (for comparison)");
  PairArgs pair;
  auto* pa = app.add_subcommand("pair", "Raw meshes + pair spec -> .hoimap: clean x2, correspond, build-map");
  pa->add_option("--spec", pair.spec, "Pair spec (YAML; see README \"Pair spec\" and config/pairs/)")->required();
  pa->add_option("--out", pair.out, "Output .hoimap file (written only if the whole pipeline succeeds)")->required();
  pa->add_option("--report", pair.report, "Write a JSON report (also on failure)");
  pa->add_option("--progress", pair.progress, "json|bar|none (default: bar on a terminal, else none)");
  pa->add_option("--keep-intermediate", pair.keep_intermediate, "Write every stage's meshes (OBJ) into this directory");
  pa->add_flag("--allow-folds", pair.allow_folds, "Write the map even if inverted tets remain (exit 0)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (b->parsed()) return run_build_map(build);
  if (pa->parsed()) return run_pair(pair);
  if (co->parsed()) {
    auto src = hoi::pre::read_tri_mesh(co_source);
    if (!src.ok()) return fail(src.status());
    auto dst = hoi::pre::read_tri_mesh(co_target);
    if (!dst.ok()) return fail(dst.status());
    std::vector<hoi::pre::Landmark> marks;
    std::string lower = co_landmarks;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const bool yaml_marks = lower.ends_with(".yaml") || lower.ends_with(".yml");
    if (yaml_marks) {
      std::ifstream in(co_landmarks, std::ios::binary);
      if (!in) return fail(hoi::not_found("cannot open " + co_landmarks));
      std::ostringstream text;
      text << in.rdbuf();
      auto parsed = hoi::pre::parse_landmarks(text.str(), co_landmarks);
      if (!parsed.ok()) return fail(parsed.status());
      marks = std::move(parsed).value();
    } else if (!co_landmarks.empty()) {
      std::ifstream in(co_landmarks);
      if (!in) return fail(hoi::not_found("cannot open " + co_landmarks));
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        if (line.empty() || line[0] == '#') continue;
        char name[128] = {0};
        hoi::pre::Landmark l;
        if (std::sscanf(line.c_str(), "%127[^,],%lf,%lf,%lf,%lf,%lf,%lf", name, &l.source.x(), &l.source.y(), &l.source.z(),
                        &l.target.x(), &l.target.y(), &l.target.z()) != 7 || !l.source.allFinite() || !l.target.allFinite()) {
          return fail(hoi::invalid_argument(co_landmarks + ":" + std::to_string(n) + ": expected name,sx,sy,sz,tx,ty,tz"));
        }
        l.name = name;
        marks.push_back(l);
      }
    }
    hoi::pre::NicpSummary ns;
    hoi::pre::NicpOptions nicp;
    nicp.floor = co_floor;
    nicp.rigid_icp = !co_no_rigid;
    nicp.nonrigid = !co_no_nonrigid;
    if (co_alignment == "revolution") {
      nicp.alignment = hoi::pre::NicpOptions::Alignment::kRevolution;
    } else if (co_alignment != "bbox") {
      return fail(hoi::invalid_argument("--alignment must be bbox or revolution, got '" + co_alignment + "'"));
    }
    auto out = hoi::pre::nonrigid_icp(*src, *dst, marks, nicp, &ns);
    if (!out.ok()) return fail(out.status());
    if (Status st = hoi::pre::write_tri_mesh(co_out, *out); !st.ok()) return fail(st);
    if (!co_out_source.empty()) {
      if (Status st = hoi::pre::write_tri_mesh(co_out_source, *src); !st.ok()) return fail(st);
    }
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "{\n  \"mean_residual_m\": %.6g,\n  \"max_residual_m\": %.6g,\n  \"mean_back_residual_m\": %.6g,\n"
                  "  \"max_back_residual_m\": %.6g,\n  \"flipped_triangles\": %d,\n  \"landmarks\": %zu,\n"
                  "  \"solves\": %d,\n  \"stopped_by_flip\": %s,\n  \"frozen_vertices\": %d,\n  \"shortened_steps\": %d,\n"
                  "  \"rigid_icp\": {\"ran\": %s, \"angle_deg\": %.6g, \"translation_m\": %.6g, \"final_rms_m\": %.6g},\n"
                  "  \"seconds\": %.4f\n}\n",
                  ns.mean_residual_m, ns.max_residual_m, ns.mean_back_residual_m, ns.max_back_residual_m, ns.flipped_triangles,
                  marks.size(), ns.solves, ns.stopped_by_flip ? "true" : "false", ns.frozen_vertices, ns.shortened_steps,
                  ns.rigid_ran ? "true" : "false", ns.rigid.angle_deg, ns.rigid.translation_m, ns.rigid.final_rms_m, ns.seconds);
    if (!co_report.empty()) {
      if (Status st = write_text(co_report, buf); !st.ok()) return fail(st);
    }
    std::printf("%s: O1'' residual to O2' mean %.4f m (max %.4f), back %.4f m (max %.4f), %d flipped triangles, %.2f s\n",
                co_out.c_str(), ns.mean_residual_m, ns.max_residual_m, ns.mean_back_residual_m, ns.max_back_residual_m,
                ns.flipped_triangles, ns.seconds);
    return 0;
  }
  if (cl->parsed()) {
    hoi::pre::ImportOptions io;
    io.metres_per_unit = clean_units;
    io.up = clean_up == "z" ? hoi::pre::UpAxis::kZ : clean_up == "y" ? hoi::pre::UpAxis::kY : hoi::pre::UpAxis::kFromFile;
    if (clean_up != "file" && clean_up != "y" && clean_up != "z") return fail(hoi::invalid_argument("--up must be file, y or z"));
    auto raw = hoi::pre::import_scene(clean_in, io);
    if (!raw.ok()) return fail(raw.status());
    hoi::pre::CleanOptions clean_options;
    clean_options.offset = clean_opt;
    clean_options.target_vertices = clean_target;
    hoi::pre::CleanSummary cs;
    auto out = hoi::pre::clean_mesh(*raw, clean_options, &cs);
    if (!out.ok()) return fail(out.status());
    const hoi::pre::OffsetSummary& s = cs.offset;
    const hoi::pre::DecimateSummary& ds = cs.decimate;
    const hoi::pre::ShrinkSummary& ss = cs.shrink;
    if (Status st = hoi::pre::write_tri_mesh(clean_out, *out); !st.ok()) return fail(st);
    char buf[768];
    std::snprintf(buf, sizeof buf,
                  "{\n  \"raw_vertices\": %zu,\n  \"raw_triangles\": %zu,\n  \"vertices\": %zu,\n  \"triangles\": %zu,\n"
                  "  \"voxel_m\": %.6g,\n  \"offset_m\": %.6g,\n  \"attempts\": %d,\n  \"dropped_components\": %d,\n"
                  "  \"euler_characteristic\": %d,\n  \"vertices_before_decimation\": %d,\n"
                  "  \"shrink\": {\"steps\": %d, \"stopped_by_guard\": %s, \"initial_mean_offset_m\": %.6g,"
                  " \"mean_offset_m\": %.6g, \"max_offset_m\": %.6g},\n"
                  "  \"timings\": {\"grid_s\": %.4f, \"extract_s\": %.4f, \"decimate_s\": %.4f, \"shrink_s\": %.4f}\n}\n",
                  raw->num_vertices(), raw->num_triangles(), out->num_vertices(), out->num_triangles(), s.voxel_m, s.offset_m,
                  s.attempts, s.dropped_components, s.euler_characteristic, ds.vertices_before, ss.steps,
                  ss.stopped_by_guard ? "true" : "false", ss.initial_mean_offset_m, ss.mean_offset_m, ss.max_offset_m,
                  s.grid_s, s.extract_s, ds.seconds, ss.seconds);
    if (!clean_report.empty()) {
      if (Status st = write_text(clean_report, buf); !st.ok()) return fail(st);
    }
    std::printf("%s: genus-0 surface, %zu vertices; offset %.4f m after %d attempts (%d stray components dropped), "
                "shrunk in %d steps to a mean offset %.4f m (max %.4f m)%s; grid %.2f s, extraction %.2f s, decimation "
                "%.2f s, shrink %.2f s\n",
                clean_out.c_str(), out->num_vertices(), s.offset_m, s.attempts, s.dropped_components, ss.steps,
                ss.mean_offset_m, ss.max_offset_m, ss.stopped_by_guard ? ", stopped by a flip/intersection guard" : "",
                s.grid_s, s.extract_s, ds.seconds, ss.seconds);
    return 0;
  }
  if (imp->parsed()) {
    hoi::pre::ImportOptions io;
    io.metres_per_unit = imp_units;
    if (imp_up == "y") {
      io.up = hoi::pre::UpAxis::kY;
    } else if (imp_up == "z") {
      io.up = hoi::pre::UpAxis::kZ;
    } else if (imp_up != "file") {
      return fail(hoi::invalid_argument("--up must be file, y or z"));
    }
    hoi::pre::ImportSummary summary;
    auto mesh = hoi::pre::import_scene(imp_in, io, &summary);
    if (!mesh.ok()) return fail(mesh.status());
    if (Status st = hoi::pre::write_tri_mesh(imp_out, *mesh); !st.ok()) return fail(st);
    const auto box = hoi::geo::bounding_box(*mesh);
    std::printf("%s: %d meshes, %zu vertices, %zu triangles, %g m per unit, extent %.3f x %.3f x %.3f m\n",
                imp_out.c_str(), summary.meshes, mesh->num_vertices(), mesh->num_triangles(), summary.metres_per_unit,
                box.sizes().x(), box.sizes().y(), box.sizes().z());
    return 0;
  }
  if (q->parsed()) return run_query(q_map, q_points, q_out);
  if (ins->parsed()) return run_inspect(i_map);
  if (tc->parsed()) return write_template(hoi::assets::make_chair(chair, chair_tmpl), chair_out);
  if (ts->parsed()) {
    const hoi::body::Motion m = hoi::assets::make_sit_down_motion(sit);
    if (Status st = hoi::body::write_bvh(sit_out, m, sit_scale); !st.ok()) return fail(st);
    std::printf("%s: %zu frames, seated from frame %d\n", sit_out.c_str(), m.frames.size(), sit.stand_frames + sit.descend_frames);
    return 0;
  }
  if (tg->parsed()) return write_template(hoi::assets::make_glass(glass, glass_tmpl), glass_out);
  if (tgm->parsed()) {
    auto g = hoi::assets::make_glass(grasp_glass);
    if (!g.ok()) return fail(g.status());
    if (grasp.frames < 3) return fail(hoi::invalid_argument("--frames must be at least 3"));
    const hoi::assets::GraspMotion m = hoi::assets::make_grasp_motion(*g, grasp);
    if (Status st = hoi::body::write_bvh(grasp_out, m.motion, grasp_scale); !st.ok()) return fail(st);
    int touching = 0;
    for (const std::uint8_t t : m.touching) touching += std::popcount(static_cast<unsigned>(t));
    std::printf("%s: %zu frames, %d fingertip contacts\n", grasp_out.c_str(), m.motion.frames.size(), touching);
    return 0;
  }
  return 0;
}
