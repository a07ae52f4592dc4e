// `hoi-preprocess build-map`: two inner surfaces with one connectivity -> a .hoimap.
#include <cstdio>
#include <memory>
#include <string>

#include "core/map/map_file.h"
#include "preprocess/build_map.h"
#include "preprocess/cli/command.h"
#include "preprocess/mesh_io.h"

namespace hoi::pre::cli {
namespace {

struct BuildArgs {
  std::string source, target, out, report;
  bool floor = false;
  bool no_untangle = false;
  double radius = 0.0, max_tet_volume = 0.0, quality = 1.6, outer_edge = 0.0;
};

int run_build_map(const BuildArgs& a) {
  auto src = read_tri_mesh(a.source);
  if (!src.ok()) return fail(src.status());
  auto dst = read_tri_mesh(a.target);
  if (!dst.ok()) return fail(dst.status());
  BuildMapOptions opt;
  opt.space.floor_mode = a.floor;
  opt.space.outer_radius_m = a.radius;
  opt.space.max_tet_volume_m3 = a.max_tet_volume;
  opt.space.radius_edge_ratio = a.quality;
  opt.space.outer_edge_m = a.outer_edge;
  opt.untangle_enabled = !a.no_untangle;
  opt.source_name = a.source;
  opt.target_name = a.target;
  auto built = build_map(*src, *dst, opt);
  if (!built.ok()) return fail(built.status());
  const map::MapStats& s = built->stats;
  if (Status w = map::write_map_file(a.out, *built); !w.ok()) return fail(w);
  if (!a.report.empty()) {
    if (Status w = write_text(a.report, map::map_stats_json(s)); !w.ok()) return fail(w);
  }
  std::printf(
      "%s: %u vertices, %u tets (%u interior), R = %.3f m, inverted tets %u -> %u, "
      "min det J %.4g -> %.4g\n"
      "timings: tetgen %.3f s, solve %.3f s, untangle %.3f s, total %.3f s\n",
      a.out.c_str(), s.vertices, s.tets, s.interior_tets, built->build.outer_radius_m,
      s.inverted_tets_before, s.inverted_tets_after, s.min_jacobian_det_before, s.min_jacobian_det,
      s.timings.tetgen_s, s.timings.solve_s, s.timings.untangle_s, s.timings.total_s);
  return 0;
}

}  // namespace

Command add_build_map_command(CLI::App& app) {
  auto a = std::make_shared<BuildArgs>();
  auto* b = app.add_subcommand("build-map",
                               "Build a spatial map from two inner surfaces that "
                               "share one connectivity");
  b->add_option("--source", a->source, "I1: the source object's surface (OBJ/PLY/OFF/STL)")
      ->required();
  b->add_option("--target", a->target, "I2: the target object's surface, same connectivity")
      ->required();
  b->add_option("--out", a->out, "Output .hoimap file")->required();
  b->add_flag("--floor", a->floor, "Floor mode: half ball y >= 0 (chairs, sofas, bikes)");
  b->add_option("--radius", a->radius,
                "Outer radius R in metres (default: from the objects' size)");
  b->add_option("--max-tet-volume", a->max_tet_volume, "Maximum tet volume, m^3 (default: none)");
  b->add_option("--quality", a->quality, "TetGen radius-edge ratio bound (default 1.6)");
  b->add_option("--outer-edge", a->outer_edge, "Edge length on E in metres (default R/3)");
  b->add_flag("--no-untangle", a->no_untangle, "Skip the fold-free stage (for comparison)");
  b->add_option("--report", a->report, "Write the build report as JSON");
  return {b, [a] { return run_build_map(*a); }};
}

}  // namespace hoi::pre::cli
