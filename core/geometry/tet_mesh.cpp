#include "core/geometry/tet_mesh.h"

#include <algorithm>
#include <unordered_map>

#include "core/common/check.h"

namespace hoi::geo {

double signed_tet_volume(const TetMesh& mesh, std::size_t tet) {
  const Tet& t = mesh.tets[tet];
  return signed_tet_volume(mesh.positions[static_cast<std::size_t>(t[0])],
                           mesh.positions[static_cast<std::size_t>(t[1])],
                           mesh.positions[static_cast<std::size_t>(t[2])],
                           mesh.positions[static_cast<std::size_t>(t[3])]);
}

std::uint64_t sorted_face_key(std::int32_t a, std::int32_t b, std::int32_t c) {
  std::array<std::int32_t, 3> v = {a, b, c};
  std::sort(v.begin(), v.end());
  HOI_CHECK(v[0] >= 0 && v[2] < (1 << 21));
  return (static_cast<std::uint64_t>(v[0]) << 42) | (static_cast<std::uint64_t>(v[1]) << 21) |
         static_cast<std::uint64_t>(v[2]);
}

std::vector<std::array<std::int32_t, 4>> tet_face_neighbors(const std::vector<Tet>& tets) {
  std::vector<std::array<std::int32_t, 4>> nbrs;
  HOI_CHECK_MSG(try_tet_face_neighbors(tets, &nbrs), "a face is shared by more than two tets");
  return nbrs;
}

bool try_tet_face_neighbors(const std::vector<Tet>& tets,
                            std::vector<std::array<std::int32_t, 4>>* neighbors) {
  std::vector<std::array<std::int32_t, 4>>& nbrs = *neighbors;
  nbrs.assign(tets.size(), {-1, -1, -1, -1});
  // face key -> (tet, local face) of its first owner.
  std::unordered_map<std::uint64_t, std::pair<std::int32_t, std::int8_t>> open;
  open.reserve(tets.size() * 2);
  for (std::size_t t = 0; t < tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const auto& lf = kTetFaces[static_cast<std::size_t>(f)];
      const std::uint64_t key = sorted_face_key(tets[t][static_cast<std::size_t>(lf[0])],
                                                tets[t][static_cast<std::size_t>(lf[1])],
                                                tets[t][static_cast<std::size_t>(lf[2])]);
      auto [it, inserted] =
          open.try_emplace(key, static_cast<std::int32_t>(t), static_cast<std::int8_t>(f));
      if (!inserted) {
        const auto [other, of] = it->second;
        if (other < 0) return false;
        nbrs[t][static_cast<std::size_t>(f)] = other;
        nbrs[static_cast<std::size_t>(other)][static_cast<std::size_t>(of)] =
            static_cast<std::int32_t>(t);
        it->second.first = -1;  // closed: a third owner fails
      }
    }
  }
  return true;
}

std::vector<BoundaryFace> boundary_faces(const std::vector<std::array<std::int32_t, 4>>& nbrs) {
  std::vector<BoundaryFace> out;
  for (std::size_t t = 0; t < nbrs.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      if (nbrs[t][static_cast<std::size_t>(f)] < 0) {
        out.push_back({static_cast<std::int32_t>(t), static_cast<std::int8_t>(f)});
      }
    }
  }
  return out;
}

}  // namespace hoi::geo
