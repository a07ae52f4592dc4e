#include "preprocess/mesh_io.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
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

// Triangles the file declares (polygons count as n-2), where the format makes that cheap to
// know; -1 when unknown. Used to detect faces OpenMesh refused.
long declared_triangles(const std::string& path, const std::string& ext) {
  std::ifstream in(path);
  if (!in) return -1;
  std::string line;
  if (ext == ".obj") {
    long n = 0;
    while (std::getline(in, line)) {
      if (line.size() > 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
        std::istringstream ss(line.substr(2));
        std::string tok;
        long k = 0;
        while (ss >> tok) ++k;
        n += std::max(0L, k - 2);
      }
    }
    return n;
  }
  return -1;
}

}  // namespace

Result<geo::TriMesh> read_tri_mesh(const std::string& path) {
  if (!std::filesystem::exists(path)) return not_found("mesh file " + path + " does not exist");
  const std::string ext = extension_of(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off") {
    return invalid_argument("mesh file " + path + ": unsupported format '" + ext +
                            "' (use OBJ, PLY, STL or OFF)");
  }
  OmMesh om;
  // OpenMesh reports problems on its own log streams; we judge the result instead.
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
  const long declared = declared_triangles(path, ext);
  if (declared >= 0 && declared != static_cast<long>(mesh.triangles.size())) {
    return invalid_argument("mesh file " + path + " declares " + std::to_string(declared) +
                            " triangles but only " + std::to_string(mesh.triangles.size()) +
                            " could be added (non-manifold or degenerate faces)");
  }
  return mesh;
}

Status write_tri_mesh(const std::string& path, const geo::TriMesh& mesh) {
  const std::string ext = extension_of(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off") {
    return invalid_argument("cannot write '" + ext + "' (use OBJ, PLY, STL or OFF)");
  }
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(mesh));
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
