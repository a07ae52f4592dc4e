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
  OffsetOptions offset;
  int target_vertices = 3000;
};

int run_clean(const CleanArgs& a) {
  ImportOptions io;
  io.metres_per_unit = a.units;
  io.up = a.up == "z" ? UpAxis::kZ : a.up == "y" ? UpAxis::kY : UpAxis::kFromFile;
  if (a.up != "file" && a.up != "y" && a.up != "z") return fail(invalid_argument("--up must be file, y or z"));
  auto raw = import_scene(a.in, io);
  if (!raw.ok()) return fail(raw.status());
  CleanOptions clean_options;
  clean_options.offset = a.offset;
  clean_options.target_vertices = a.target_vertices;
  CleanSummary cs;
  auto out = clean_mesh(*raw, clean_options, &cs);
  if (!out.ok()) return fail(out.status());
  const OffsetSummary& s = cs.offset;
  const DecimateSummary& ds = cs.decimate;
  const ShrinkSummary& ss = cs.shrink;
  if (Status st = write_tri_mesh(a.out, *out); !st.ok()) return fail(st);
  if (!a.report.empty()) {
    if (Status st = write_text(a.report, clean_report_json(*raw, *out, cs)); !st.ok()) return fail(st);
  }
  std::printf("%s: genus-0 surface, %zu vertices; offset %.4f m after %d attempts (%d stray components dropped), "
              "shrunk in %d steps to a mean offset %.4f m (max %.4f m)%s; grid %.2f s, extraction %.2f s, decimation "
              "%.2f s, shrink %.2f s\n",
              a.out.c_str(), out->num_vertices(), s.offset_m, s.attempts, s.dropped_components, ss.steps,
              ss.mean_offset_m, ss.max_offset_m, ss.stopped_by_guard ? ", stopped by a flip/intersection guard" : "",
              s.grid_s, s.extract_s, ds.seconds, ss.seconds);
  return 0;
}

}  // namespace

Command add_clean_command(CLI::App& app) {
  auto a = std::make_shared<CleanArgs>();
  auto* cl = app.add_subcommand("clean", "Raw mesh -> closed genus-0 surface close to it (offset, decimate, shrink)");
  cl->add_option("--in", a->in, "Raw mesh, any format import reads")->required();
  cl->add_option("--out", a->out, "Output surface (OBJ, PLY, OFF, STL)")->required();
  cl->add_option("--resolution", a->offset.resolution, "Grid cells along the longest side (default 64)");
  cl->add_option("--units", a->units, "Metres per file unit (default: the file's own, else 1)");
  cl->add_option("--up", a->up, "file|y|z");
  cl->add_option("--report", a->report, "Write a JSON report");
  cl->add_option("--target-vertices", a->target_vertices, "Decimate to about this many vertices (default 3000)");
  return {cl, [a] { return run_clean(*a); }};
}

}  // namespace hoi::pre::cli
