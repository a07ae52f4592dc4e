#include "preprocess/marching_tets.h"

#include <unordered_map>
#include <utility>

namespace hoi::pre {
namespace {

// Six tets per cube around the diagonal 0–7 (corner bits: x = 1, y = 2, z = 4). Every tet
// has the diagonal as an edge and neighbouring cubes split shared faces the same way, so the
// tets fill space conformingly and the surface is closed.
constexpr int kCubeTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                                 {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};

}  // namespace

geo::TriMesh marching_tets(const GridFrame& grid, const std::vector<double>& phi) {
  geo::TriMesh surface;
  const Eigen::Vector3i& n = grid.cells;
  std::unordered_map<std::uint64_t, std::int32_t> edge_vertex;
  auto vertex_on = [&](std::size_t a, std::size_t b, const Vec3& pa, const Vec3& pb) {
    const std::uint64_t key = a < b ? (static_cast<std::uint64_t>(a) << 32) | b
                                    : (static_cast<std::uint64_t>(b) << 32) | a;
    auto [it, inserted] =
        edge_vertex.try_emplace(key, static_cast<std::int32_t>(surface.positions.size()));
    if (inserted) {
      const double t = phi[a] / (phi[a] - phi[b]);
      surface.positions.push_back(pa + t * (pb - pa));
    }
    return it->second;
  };
  // Normals point from the inside (negative) to the outside: each triangle is flipped, if
  // needed, against a point known to be inside its tet.
  auto emit = [&](std::int32_t a, std::int32_t b, std::int32_t c, const Vec3& inside_point) {
    const Vec3& pa = surface.positions[static_cast<std::size_t>(a)];
    const Vec3 nrm = (surface.positions[static_cast<std::size_t>(b)] - pa)
                         .cross(surface.positions[static_cast<std::size_t>(c)] - pa);
    if (nrm.dot(inside_point - pa) > 0) std::swap(b, c);
    surface.triangles.push_back({a, b, c});
  };
  for (int k = 0; k + 1 < n.z(); ++k) {
    for (int j = 0; j + 1 < n.y(); ++j) {
      for (int i = 0; i + 1 < n.x(); ++i) {
        std::size_t corner[8];
        bool any_in = false, any_out = false;
        for (int c = 0; c < 8; ++c) {
          corner[c] = grid.index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          (phi[corner[c]] < 0 ? any_in : any_out) = true;
        }
        if (!any_in || !any_out) continue;
        Vec3 pos[8];
        for (int c = 0; c < 8; ++c)
          pos[c] = grid.origin_m +
                   grid.voxel_m * Vec3(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        for (const auto& tet : kCubeTets) {
          int in[4], out[4], ni = 0, no = 0;
          for (int v : tet) (phi[corner[v]] < 0 ? in[ni++] : out[no++]) = v;
          if (ni == 0 || no == 0) continue;
          if (ni == 1 || no == 1) {
            const bool single_in = ni == 1;
            const int apex = single_in ? in[0] : out[0];
            const int* others = single_in ? out : in;
            std::int32_t v[3];
            for (int e = 0; e < 3; ++e)
              v[e] = vertex_on(corner[apex], corner[others[e]], pos[apex], pos[others[e]]);
            const Vec3 inside_point =
                single_in ? pos[apex] : (pos[others[0]] + pos[others[1]] + pos[others[2]]) / 3.0;
            emit(v[0], v[1], v[2], inside_point);
          } else {
            // Two in, two out: a quad across the four mixed edges.
            const std::int32_t a =
                vertex_on(corner[in[0]], corner[out[0]], pos[in[0]], pos[out[0]]);
            const std::int32_t b =
                vertex_on(corner[in[0]], corner[out[1]], pos[in[0]], pos[out[1]]);
            const std::int32_t c =
                vertex_on(corner[in[1]], corner[out[1]], pos[in[1]], pos[out[1]]);
            const std::int32_t d =
                vertex_on(corner[in[1]], corner[out[0]], pos[in[1]], pos[out[0]]);
            const Vec3 inside_point = 0.5 * (pos[in[0]] + pos[in[1]]);
            emit(a, b, c, inside_point);
            emit(a, c, d, inside_point);
          }
        }
      }
    }
  }
  return surface;
}

}  // namespace hoi::pre
