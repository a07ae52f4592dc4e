#include "preprocess/mesh_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/geometry/obj_text.h"

namespace hoi::pre {
namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

Result<geo::TriMesh> read_tri_mesh(const std::string& path) {
  if (!std::filesystem::exists(path)) return not_found("mesh file " + path + " does not exist");
  const std::string ext = extension_of(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off") {
    return invalid_argument("mesh file " + path + ": unsupported format '" + ext +
                            "' (use OBJ, PLY, STL or OFF)");
  }
  if (ext == ".obj") {
    // Read as a soup, every face kept (geo::parse_obj; OpenMesh's reader refuses a soup's fans).
    std::ifstream in(path, std::ios::binary);
    if (!in) return not_found("cannot open " + path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    HOI_ASSIGN_OR_RETURN(geo::TriMesh obj, geo::parse_obj(text, path));
    if (obj.triangles.empty()) return invalid_argument("mesh file " + path + " has no triangles");
    HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(obj).with_context(path));
    return obj;
  }
  OmMesh om;
  // OpenMesh reports problems on its own log streams; we judge the result instead (and say
  // what was wrong in the Status), so its streams are silenced.
  omlog().disable();
  omout().disable();
  omerr().disable();
  OpenMesh::IO::Options opt;
  if (!OpenMesh::IO::read_mesh(om, path, opt)) {
    return invalid_argument("mesh file " + path + " could not be parsed as " + ext);
  }
  geo::TriMesh mesh;
  mesh.positions.reserve(om.n_vertices());
  for (const auto& vh : om.vertices()) {
    const auto& p = om.point(vh);
    mesh.positions.emplace_back(p[0], p[1], p[2]);
  }
  mesh.triangles.reserve(om.n_faces());
  for (const auto& fh : om.faces()) {
    std::array<std::int32_t, 3> t{};
    int k = 0;
    for (const auto& vh : om.fv_range(fh)) {
      if (k < 3) t[static_cast<std::size_t>(k)] = vh.idx();
      ++k;
    }
    if (k != 3) return internal_error("OpenMesh returned a non-triangle face");
    mesh.triangles.push_back(t);
  }
  if (mesh.triangles.empty()) return invalid_argument("mesh file " + path + " has no triangles");
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(mesh).with_context(path));
  return mesh;
}

// OpenMesh's OBJ writer converts to float; I1/I2 files exchanged between tools should keep
// every bit, so OBJ is written here with round-trip precision (%.17g).
Status write_obj_exact(const std::string& path, const geo::TriMesh& mesh) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status(StatusCode::kUnavailable, "cannot write mesh file " + path);
  std::fprintf(f, "# hoi mesh: %zu vertices, %zu triangles\n", mesh.positions.size(),
               mesh.triangles.size());
  for (const Vec3& p : mesh.positions)
    std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
  for (const auto& t : mesh.triangles)
    std::fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok)
    return Status(StatusCode::kUnavailable, "cannot write mesh file " + path);
  return {};
}

Status write_tri_mesh(const std::string& path, const geo::TriMesh& mesh) {
  const std::string ext = extension_of(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off") {
    return invalid_argument("cannot write '" + ext + "' (use OBJ, PLY, STL or OFF)");
  }
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(mesh));
  if (ext == ".obj") return write_obj_exact(path, mesh);
  OmMesh om;
  std::vector<OmMesh::VertexHandle> handles;
  handles.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions)
    handles.push_back(om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z())));
  for (const auto& t : mesh.triangles) {
    const auto fh = om.add_face(handles[static_cast<std::size_t>(t[0])],
                                handles[static_cast<std::size_t>(t[1])],
                                handles[static_cast<std::size_t>(t[2])]);
    if (!fh.is_valid())
      return invalid_argument("the mesh is not manifold; OpenMesh cannot store it");
  }
  OpenMesh::IO::Options opt;
  if (ext == ".ply" || ext == ".stl") opt += OpenMesh::IO::Options::Binary;
  if (!OpenMesh::IO::write_mesh(om, path, opt, 17)) {
    return Status(StatusCode::kUnavailable, "cannot write mesh file " + path);
  }
  return {};
}

}  // namespace hoi::pre
