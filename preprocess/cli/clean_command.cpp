// `hoi-preprocess clean`: a raw mesh -> a closed genus-0 surface close to it (clean.h).
#include <cstdio>
#include <memory>
#include <string>

#include "preprocess/clean.h"
#include "preprocess/cli/command.h"
#include "preprocess/mesh_io.h"
#include "preprocess/report.h"
#include "preprocess/scene_import.h"

namespace hoi::pre::cli {
namespace {

struct CleanArgs {
  std::string in, out, report, up = "file";
  double units = 0.0;
  Genus0Options surface;
  int target_vertices = 3000;
};

int run_clean(const CleanArgs& a) {
  ImportOptions io;
  io.metres_per_unit = a.units;
  io.up = a.up == "z" ? UpAxis::kZ : a.up == "y" ? UpAxis::kY : UpAxis::kFromFile;
  if (a.up != "file" && a.up != "y" && a.up != "z")
    return fail(invalid_argument("--up must be file, y or z"));
  auto raw = import_scene(a.in, io);
  if (!raw.ok()) return fail(raw.status());
  CleanOptions clean_options;
  clean_options.surface = a.surface;
  clean_options.target_vertices = a.target_vertices;
  CleanSummary cs;
  auto out = clean_mesh(*raw, clean_options, &cs);
  if (!out.ok()) return fail(out.status());
  const Genus0Summary& s = cs.surface;
  const DecimateSummary& ds = cs.decimate;
  const ShrinkSummary& ss = cs.shrink;
  const SurfaceDeviation& dev = cs.deviation;
  if (Status st = write_tri_mesh(a.out, *out); !st.ok()) return fail(st);
  if (!a.report.empty()) {
    if (Status st = write_text(a.report, clean_report_json(*raw, *out, cs)); !st.ok())
      return fail(st);
  }
  std::printf(
      "%s: genus-0 surface, %zu vertices; voxel %.4f m, cut %.4f m2, filled %.4f m2, %d parts "
      "dropped; "
      "raw points within %.4f m (p95) of it, extent +%.3f/+%.3f/+%.3f m; shrunk in %d steps%s; "
      "grid %.2f s, "
      "growth %.2f s, extraction %.2f s, decimation %.2f s, shrink %.2f s\n",
      a.out.c_str(), out->num_vertices(), s.voxel_m, s.cut_area_m2, s.filled_area_m2,
      s.dropped_parts, dev.raw_to_surface.p95_m, dev.extent_growth_m.x(), dev.extent_growth_m.y(),
      dev.extent_growth_m.z(), ss.steps,
      ss.stopped_by_guard ? ", stopped by a flip/intersection guard" : "", s.grid_s, s.grow_s,
      s.extract_s, ds.seconds, ss.seconds);
  return 0;
}

}  // namespace

Command add_clean_command(CLI::App& app) {
  auto a = std::make_shared<CleanArgs>();
  auto* cl = app.add_subcommand(
      "clean",
      "Raw mesh -> closed genus-0 surface hugging it (topology control, decimate, shrink)");
  cl->add_option("--in", a->in, "Raw mesh, any format import reads")->required();
  cl->add_option("--out", a->out, "Output surface (OBJ, PLY, OFF, STL)")->required();
  cl->add_option("--resolution", a->surface.cells,
                 "Grid cells along the longest side (default: from --voxel)");
  cl->add_option("--voxel", a->surface.voxel_m,
                 "Largest voxel edge, metres (default 0.01; 48..320 cells along the longest side)");
  cl->add_option("--units", a->units, "Metres per file unit (default: the file's own, else 1)");
  cl->add_option("--up", a->up, "file|y|z");
  cl->add_option("--report", a->report, "Write a JSON report");
  cl->add_option("--target-vertices", a->target_vertices,
                 "Decimate to about this many vertices (default 3000)");
  return {cl, [a] { return run_clean(*a); }};
}

}  // namespace hoi::pre::cli
