#include "preprocess/decimate.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <algorithm>
#include <chrono>
#include <string>

#include "core/geometry/self_intersection.h"

namespace hoi::pre {
namespace {
struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// One OpenMesh decimation of `mesh` in which no vertex with locked[v] set is removed.
Result<geo::TriMesh> decimate_once(const geo::TriMesh& mesh, int target_vertices,
                                   double max_error_m, const std::vector<char>& locked) {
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
  om.request_vertex_status();
  for (std::size_t v = 0; v < locked.size(); ++v) {
    if (locked[v]) om.status(vh[v]).set_locked(true);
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
  return out;
}

// Locks every vertex of `mesh` within `scale` times the bounding sphere of each of the
// result's triangles in `crossing` (centred on its centroid): the collapses that made those
// coarse triangles cannot happen again. Returns how many vertices were newly locked.
int lock_around(const geo::TriMesh& mesh, const geo::TriMesh& result,
                const std::vector<std::int32_t>& crossing, double scale,
                std::vector<char>* locked) {
  int added = 0;
  for (std::int32_t f : crossing) {
    const auto& t = result.triangles[static_cast<std::size_t>(f)];
    const Vec3 c = (result.positions[static_cast<std::size_t>(t[0])] +
                    result.positions[static_cast<std::size_t>(t[1])] +
                    result.positions[static_cast<std::size_t>(t[2])]) /
                   3.0;
    double r = 0.0;
    for (std::int32_t v : t) r = std::max(r, (result.positions[static_cast<std::size_t>(v)] - c).norm());
    const double r2 = scale * scale * r * r;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      if (!(*locked)[v] && (mesh.positions[v] - c).squaredNorm() <= r2) {
        (*locked)[v] = 1;
        ++added;
      }
    }
  }
  return added;
}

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
  // Decimates `base` with the lock rounds; out, rounds, locked count in the summary.
  geo::TriMesh out;
  auto run = [&](const geo::TriMesh& base, int max_rounds) -> Status {
    std::vector<char> locked(base.positions.size(), 0);
    for (int round = 1;; ++round) {
      HOI_ASSIGN_OR_RETURN(out, decimate_once(base, target_vertices, max_error_m, locked));
      ++local.rounds;
      HOI_RETURN_IF_ERROR(
          geo::check_closed_oriented_manifold(out).with_context("decimated surface"));
      if (geo::euler_characteristic(out) != euler)
        return internal_error("decimation changed the surface's topology");
      const auto hits = geo::find_self_intersections(out, {.max_reported = 100000});
      local.crossing_pairs = static_cast<int>(hits.size());
      local.locked_vertices = static_cast<int>(std::count(locked.begin(), locked.end(), 1));
      if (hits.empty()) return {};
      std::vector<std::int32_t> crossing;
      crossing.reserve(2 * hits.size());
      for (const auto& [a, b] : hits) {
        crossing.push_back(a);
        crossing.push_back(b);
      }
      std::sort(crossing.begin(), crossing.end());
      crossing.erase(std::unique(crossing.begin(), crossing.end()), crossing.end());
      if (round == max_rounds) return {};
      // Where everything around the crossings is locked already, the triangles that still
      // cross grew from their unlocked neighbours: lock farther out.
      int added = 0;
      for (double scale = 1.0; added == 0 && scale <= 16.0; scale *= 2.0)
        added = lock_around(base, out, crossing, scale, &locked);
      if (added == 0) return {};
    }
  };
  // The plain decimation first: most surfaces come out free of crossings, and then the result
  // is exactly OpenMesh's. Otherwise the lock rounds run from an intermediate decimation to
  // a multiple of the target (one more pass over the input; rounds on a mesh that small cost
  // a fraction of it; its quadrics restart there, so the error bound holds per pass), the
  // coarsest that is free of crossings itself (locking an intermediate's vertices cannot
  // repair those), else from the input.
  HOI_RETURN_IF_ERROR(run(mesh, 1));
  if (local.crossing_pairs > 0) {
    const int first_crossings = local.crossing_pairs;
    bool tried = false;
    for (int factor : kIntermediateFactors) {
      const int intermediate_target = factor * target_vertices;
      if (static_cast<int>(mesh.num_vertices()) <= 2 * intermediate_target) break;
      HOI_ASSIGN_OR_RETURN(const geo::TriMesh intermediate,
                           decimate_once(mesh, intermediate_target, max_error_m, {}));
      ++local.rounds;
      if (!geo::find_self_intersections(intermediate, {.max_reported = 1}).empty()) continue;
      tried = true;
      HOI_RETURN_IF_ERROR(run(intermediate, kMaxDecimateRounds));
      if (local.crossing_pairs == 0) break;
    }
    if (!tried) HOI_RETURN_IF_ERROR(run(mesh, kMaxDecimateRounds));
    if (local.crossing_pairs > 0) {
      return internal_error("decimate: the decimated surface intersects itself (" +
                            std::to_string(local.crossing_pairs) + " triangle pairs; " +
                            std::to_string(first_crossings) + " before " +
                            std::to_string(local.rounds) + " rounds of locking around them)");
    }
  }
  local.vertices_after = static_cast<int>(out.num_vertices());
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary != nullptr) *summary = local;
  return out;
}

}  // namespace hoi::pre
