// `hoi-preprocess import`: any mesh format (Assimp) -> metres, +Y up, written as OBJ/PLY/OFF/STL.
#include <cstdio>
#include <memory>
#include <string>

#include "core/geometry/tri_mesh.h"
#include "preprocess/cli/command.h"
#include "preprocess/mesh_io.h"
#include "preprocess/scene_import.h"

namespace hoi::pre::cli {
namespace {

struct ImportArgs {
  std::string in, out, up = "file";
  double units = 0.0;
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
  ImportSummary summary;
  auto mesh = import_scene(a.in, io, &summary);
  if (!mesh.ok()) return fail(mesh.status());
  if (Status st = write_tri_mesh(a.out, *mesh); !st.ok()) return fail(st);
  const auto box = geo::bounding_box(*mesh);
  std::printf("%s: %d meshes, %zu vertices, %zu triangles, %g m per unit, extent %.3f x %.3f x %.3f m\n",
              a.out.c_str(), summary.meshes, mesh->num_vertices(), mesh->num_triangles(), summary.metres_per_unit,
              box.sizes().x(), box.sizes().y(), box.sizes().z());
  return 0;
}

}  // namespace

Command add_import_command(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  auto* imp = app.add_subcommand("import", "Load a raw mesh of any format (Assimp) as metres, +Y up, and write it");
  imp->add_option("--in", a->in, "OBJ, PLY, STL, OFF, glTF/GLB, DAE or FBX")->required();
  imp->add_option("--out", a->out, "Output mesh (OBJ, PLY, OFF, STL)")->required();
  imp->add_option("--units", a->units, "Metres per file unit (default: the file's own, else 1)");
  imp->add_option("--up", a->up, "file|y|z: the file's up axis (default: trust the file)");
  return {imp, [a] { return run_import(*a); }};
}

}  // namespace hoi::pre::cli
