#include "core/map/map_data.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/sha256.h"

namespace hoi::map {
namespace {

Status check_finite(const std::vector<Vec3>& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].allFinite()) {
      return data_loss(std::string(what) + " vertex " + std::to_string(i) + " is not finite");
    }
  }
  return {};
}

}  // namespace

Status validate_map_data(const MapData& d) {
  const std::size_t ni = d.inner_source_positions.size();
  const std::size_t nv = d.source_positions.size();
  const std::size_t nt = d.tets.size();
  if (d.inner_target_positions.size() != ni) {
    return data_loss("I1 has " + std::to_string(ni) + " vertices but I2 has " +
                     std::to_string(d.inner_target_positions.size()));
  }
  if (d.target_positions.size() != nv) {
    return data_loss("M1 has " + std::to_string(nv) + " vertices but M2 has " +
                     std::to_string(d.target_positions.size()));
  }
  if (nv == 0 || nt == 0) return data_loss("the map has no vertices or no tets");
  if (nv >= (1u << 21)) return data_loss("the map has more than 2^21 vertices");
  if (ni > nv) return data_loss("the inner surface has more vertices than the tet mesh");
  HOI_RETURN_IF_ERROR(check_finite(d.inner_source_positions, "I1"));
  HOI_RETURN_IF_ERROR(check_finite(d.inner_target_positions, "I2"));
  HOI_RETURN_IF_ERROR(check_finite(d.source_positions, "M1"));
  HOI_RETURN_IF_ERROR(check_finite(d.target_positions, "M2"));
  for (std::size_t i = 0; i < ni; ++i) {
    if (d.inner_source_positions[i] != d.source_positions[i] ||
        d.inner_target_positions[i] != d.target_positions[i]) {
      return data_loss("inner-surface vertex " + std::to_string(i) +
                       " differs from tet-mesh vertex " + std::to_string(i));
    }
  }
  for (std::size_t f = 0; f < d.inner_triangles.size(); ++f) {
    for (std::int32_t v : d.inner_triangles[f]) {
      if (v < 0 || static_cast<std::size_t>(v) >= ni) {
        return data_loss("inner triangle " + std::to_string(f) + " has vertex index " +
                         std::to_string(v) + " outside 0.." + std::to_string(ni));
      }
    }
  }
  if (d.tet_regions.size() != nt) {
    return data_loss(std::to_string(nt) + " tets but " + std::to_string(d.tet_regions.size()) +
                     " region entries");
  }
  if (d.vertex_flags.size() != nv) {
    return data_loss(std::to_string(nv) + " vertices but " + std::to_string(d.vertex_flags.size()) +
                     " vertex flags");
  }
  for (std::size_t t = 0; t < nt; ++t) {
    const geo::Tet& tet = d.tets[t];
    for (int k = 0; k < 4; ++k) {
      const std::int32_t v = tet[static_cast<std::size_t>(k)];
      if (v < 0 || static_cast<std::size_t>(v) >= nv) {
        return data_loss("tet " + std::to_string(t) + " has vertex index " + std::to_string(v) +
                         " outside 0.." + std::to_string(nv));
      }
      for (int j = 0; j < k; ++j) {
        if (tet[static_cast<std::size_t>(j)] == v) {
          return data_loss("tet " + std::to_string(t) + " repeats vertex " + std::to_string(v));
        }
      }
    }
    if (d.tet_regions[t] != Region::kInteractionSpace && d.tet_regions[t] != Region::kInterior) {
      return data_loss("tet " + std::to_string(t) + " has an unknown region");
    }
    // The determinant exactly as TetLocator computes it, relative to the longest edge: a
    // tet flatter than 1e-12 (volume over cubed edge) is corrupt data, not geometry.
    const Vec3& p0 = d.source_positions[static_cast<std::size_t>(tet[0])];
    Eigen::Matrix3d edges;
    double longest = 0.0;
    for (int k = 0; k < 3; ++k) {
      edges.col(k) =
          d.source_positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(k) + 1])] - p0;
      longest = std::max(longest, edges.col(k).norm());
    }
    const double det = edges.determinant();
    if (!(det > 1e-12 * longest * longest * longest) || !edges.inverse().allFinite()) {
      return data_loss("tet " + std::to_string(t) +
                       " is degenerate or not positively oriented in M1");
    }
  }
  std::vector<std::array<std::int32_t, 4>> nbrs;
  if (!geo::try_tet_face_neighbors(d.tets, &nbrs)) {
    return data_loss("a face is shared by more than two tets: the tet mesh is broken");
  }
  const MapBuildInfo& b = d.build;
  if (!(std::isfinite(b.outer_radius_m) && b.outer_radius_m > 0.0) || !b.center.allFinite()) {
    return data_loss("the outer ball's centre or radius is invalid");
  }
  for (const auto& [field, what] : {std::pair{&d.source_field, "the source's distance field"},
                                    std::pair{&d.target_field, "the target's distance field"}}) {
    if (Status s = geo::validate_distance_grid(*field, what); !s.ok())
      return data_loss(s.message());
  }
  return {};
}

std::string mesh_sha256(const geo::TriMesh& mesh) {
  Sha256 h;
  const std::uint64_t nv = mesh.positions.size();
  const std::uint64_t nf = mesh.triangles.size();
  h.update(&nv, sizeof nv);
  h.update(&nf, sizeof nf);
  for (const Vec3& p : mesh.positions) h.update(p.data(), 3 * sizeof(double));
  for (const auto& t : mesh.triangles) h.update(t.data(), 3 * sizeof(std::int32_t));
  return to_hex(h.finish());
}

}  // namespace hoi::map
