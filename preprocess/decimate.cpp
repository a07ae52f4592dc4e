#include "preprocess/decimate.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <chrono>

namespace hoi::pre {
namespace {
struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;
}  // namespace

Result<geo::TriMesh> decimate(const geo::TriMesh& mesh, int target_vertices,
                              DecimateSummary* summary, double max_error_m) {
  const auto t0 = std::chrono::steady_clock::now();
  if (target_vertices < 8) return invalid_argument("target_vertices must be at least 8");
  HOI_RETURN_IF_ERROR(geo::check_closed_oriented_manifold(mesh).with_context("decimate"));
  DecimateSummary local;
  local.vertices_before = static_cast<int>(mesh.num_vertices());
  if (static_cast<int>(mesh.num_vertices()) <= target_vertices) {
    local.vertices_after = local.vertices_before;
    if (summary != nullptr) *summary = local;
    return mesh;
  }
  const int euler = geo::euler_characteristic(mesh);
  OmMesh om;
  std::vector<OmMesh::VertexHandle> vh;
  vh.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions)
    vh.push_back(om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z())));
  for (const auto& t : mesh.triangles) {
    if (!om.add_face(vh[static_cast<std::size_t>(t[0])], vh[static_cast<std::size_t>(t[1])],
                     vh[static_cast<std::size_t>(t[2])])
             .is_valid()) {
      return invalid_argument("decimate: the surface is not manifold");
    }
  }
  om.request_face_normals();
  om.update_face_normals();
  OpenMesh::Decimater::DecimaterT<OmMesh> decimater(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;
  OpenMesh::Decimater::ModAspectRatioT<OmMesh>::Handle aspect;
  decimater.add(quadric);
  decimater.add(flipping);
  decimater.add(aspect);
  if (max_error_m > 0) {
    decimater.module(quadric).set_max_err(max_error_m * max_error_m, true);
  } else {
    decimater.module(quadric).unset_max_err();
  }
  decimater.module(flipping).set_max_normal_deviation(45.0);
  decimater.module(aspect).set_aspect_ratio(12.0);
  decimater.module(aspect).set_binary(true);
  if (!decimater.initialize())
    return internal_error("decimate: OpenMesh decimater did not initialise");
  decimater.decimate_to(static_cast<std::size_t>(target_vertices));
  om.garbage_collection();
  geo::TriMesh out;
  out.positions.reserve(om.n_vertices());
  for (const auto& v : om.vertices()) {
    const auto& p = om.point(v);
    out.positions.emplace_back(p[0], p[1], p[2]);
  }
  for (const auto& f : om.faces()) {
    std::array<std::int32_t, 3> t{};
    int k = 0;
    for (const auto& v : om.fv_range(f)) t[static_cast<std::size_t>(k++)] = v.idx();
    out.triangles.push_back(t);
  }
  HOI_RETURN_IF_ERROR(geo::check_closed_oriented_manifold(out).with_context("decimated surface"));
  if (geo::euler_characteristic(out) != euler)
    return internal_error("decimation changed the surface's topology");
  local.vertices_after = static_cast<int>(out.num_vertices());
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary != nullptr) *summary = local;
  return out;
}

}  // namespace hoi::pre
