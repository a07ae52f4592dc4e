// `hoi-preprocess import`: any mesh format (Assimp) -> metres, +Y up, written as OBJ/PLY/OFF/STL.
#include <cstdio>
#include <memory>
#include <string>

#include "core/geometry/tri_mesh.h"
#include "preprocess/cli/command.h"
#include "preprocess/mesh_io.h"
#include "preprocess/object_regions.h"
#include "preprocess/pair_spec.h"
#include "preprocess/report.h"
#include "preprocess/scene_import.h"

namespace hoi::pre::cli {
namespace {

struct ImportArgs {
  std::string in, out, up = "file", kind, regions;
  double units = 0.0;
  bool center = false;
  double yaw_deg = 0.0;
};

int run_import(const ImportArgs& a) {
  ImportOptions io;
  io.metres_per_unit = a.units;
  if (a.up == "y") {
    io.up = UpAxis::kY;
  } else if (a.up == "z") {
    io.up = UpAxis::kZ;
  } else if (a.up != "file") {
    return fail(invalid_argument("--up must be file, y or z"));
  }
  if (a.out.empty() && a.regions.empty())
    return fail(invalid_argument("give --out, --regions or both"));
  ObjectKind kind = ObjectKind::kSeat;
  if (a.kind == "bike") {
    kind = ObjectKind::kBike;
  } else if (a.kind == "handheld") {
    kind = ObjectKind::kHandheld;
  } else if (a.kind != "seat" && !a.kind.empty()) {
    return fail(invalid_argument("--kind must be seat, bike or handheld"));
  }
  if (!a.regions.empty() && a.kind.empty()) return fail(invalid_argument("--regions needs --kind"));
  ImportSummary summary;
  auto mesh = import_scene(a.in, io, &summary);
  if (!mesh.ok()) return fail(mesh.status());
  if (a.center || a.yaw_deg != 0.0) {
    Placement placement;
    placement.mode = Placement::Mode::kExplicit;
    placement.center = a.center;
    placement.yaw_deg = a.yaw_deg;
    apply_placement(placement, &*mesh);
  }
  if (!a.regions.empty()) {
    auto regions = find_regions(refined_for_regions(*mesh), kind);
    if (!regions.ok()) return fail(regions.status());
    if (Status st = write_text(a.regions, regions_report_json(a.in, kind, *regions)); !st.ok())
      return fail(st);
  }
  if (a.out.empty()) return 0;
  if (Status st = write_tri_mesh(a.out, *mesh); !st.ok()) return fail(st);
  const auto box = geo::bounding_box(*mesh);
  std::printf(
      "%s: %d meshes, %zu vertices, %zu triangles, %g m per unit, extent %.3f x %.3f x %.3f m\n",
      a.out.c_str(), summary.meshes, mesh->num_vertices(), mesh->num_triangles(),
      summary.metres_per_unit, box.sizes().x(), box.sizes().y(), box.sizes().z());
  return 0;
}

}  // namespace

Command add_import_command(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  auto* imp = app.add_subcommand(
      "import", "Load a raw mesh of any format (Assimp) as metres, +Y up, and write it");
  imp->add_option("--in", a->in, "OBJ, PLY, STL, OFF, glTF/GLB, DAE or FBX")->required();
  imp->add_option("--out", a->out, "Output mesh (OBJ, PLY, OFF, STL)");
  imp->add_option("--units", a->units, "Metres per file unit (default: the file's own, else 1)");
  imp->add_option("--up", a->up, "file|y|z: the file's up axis (default: trust the file)");
  imp->add_flag("--center", a->center,
                "Centre the bounding box in x and z on the origin, its bottom on y = 0 (pair spec "
                "placement.center)");
  imp->add_option("--yaw-deg", a->yaw_deg,
                  "Then turn about +Y by this angle (pair spec placement.yaw_deg)");
  imp->add_option("--kind", a->kind,
                  "seat|bike|handheld: with --regions, which contact parts to find");
  imp->add_option(
      "--regions", a->regions,
      "Write the contact parts found on the placed mesh (seat top, backrest, rim) as JSON");
  return {imp, [a] { return run_import(*a); }};
}

}  // namespace hoi::pre::cli
