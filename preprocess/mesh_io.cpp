#include "preprocess/mesh_io.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace hoi::pre {
namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// OBJ is read here rather than by OpenMesh: its reader refuses faces it cannot add to a
// manifold half-edge mesh (a soup's fans: three faces on an edge) and duplicates vertices
// around them, and it reads "nan" as 0. A raw object is a soup; every face is kept exactly as
// the file has it (polygons as fans), and malformed lines are errors with their line number.
Result<geo::TriMesh> read_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) return not_found("cannot open " + path);
  geo::TriMesh mesh;
  std::string line;
  long line_no = 0;
  auto where = [&] { return path + ":" + std::to_string(line_no) + ": "; };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.size() > 2 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      const char* p = line.c_str() + 2;
      Vec3 v;
      for (int k = 0; k < 3; ++k) {
        char* end = nullptr;
        v[k] = std::strtod(p, &end);
        if (end == p || !std::isfinite(v[k])) return invalid_argument(where() + "vertex needs three finite coordinates");
        p = end;
      }
      mesh.positions.push_back(v);
    } else if (line.size() > 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      std::istringstream ss(line.substr(2));
      std::string tok;
      std::vector<std::int32_t> face;
      while (ss >> tok) {
        char* end = nullptr;
        const long idx = std::strtol(tok.c_str(), &end, 10);
        if (end == tok.c_str() || (*end != '\0' && *end != '/')) return invalid_argument(where() + "bad face index '" + tok + "'");
        const long n = static_cast<long>(mesh.positions.size());
        const long v = idx > 0 ? idx - 1 : n + idx;  // negative: relative to the vertices so far
        if (idx == 0 || v < 0 || v >= n) return invalid_argument(where() + "face index " + tok + " out of range");
        face.push_back(static_cast<std::int32_t>(v));
      }
      if (face.size() < 3) return invalid_argument(where() + "a face needs three or more vertices");
      for (std::size_t k = 1; k + 1 < face.size(); ++k) mesh.triangles.push_back({face[0], face[k], face[k + 1]});
    }
  }
  return mesh;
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
    HOI_ASSIGN_OR_RETURN(geo::TriMesh obj, read_obj(path));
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
  std::fprintf(f, "# hoi mesh: %zu vertices, %zu triangles\n", mesh.positions.size(), mesh.triangles.size());
  for (const Vec3& p : mesh.positions) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
  for (const auto& t : mesh.triangles) std::fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) return Status(StatusCode::kUnavailable, "cannot write mesh file " + path);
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
  for (const Vec3& p : mesh.positions) handles.push_back(om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z())));
  for (const auto& t : mesh.triangles) {
    const auto fh = om.add_face(handles[static_cast<std::size_t>(t[0])], handles[static_cast<std::size_t>(t[1])],
                                handles[static_cast<std::size_t>(t[2])]);
    if (!fh.is_valid()) return invalid_argument("the mesh is not manifold; OpenMesh cannot store it");
  }
  OpenMesh::IO::Options opt;
  if (ext == ".ply" || ext == ".stl") opt += OpenMesh::IO::Options::Binary;
  if (!OpenMesh::IO::write_mesh(om, path, opt, 17)) {
    return Status(StatusCode::kUnavailable, "cannot write mesh file " + path);
  }
  return {};
}

}  // namespace hoi::pre
