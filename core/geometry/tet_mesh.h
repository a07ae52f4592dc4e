#pragma once
/// \file
/// Tetrahedral meshes as flat arrays, signed volumes and face adjacency.

#include <array>
#include <cstdint>
#include <vector>

#include "core/common/conventions.h"

namespace hoi::geo {

/// Tet vertex indices; positive orientation means signed_volume(p0, p1, p2, p3) > 0.
using Tet = std::array<std::int32_t, 4>;

struct TetMesh {
  /// #V vertex positions, metres.
  std::vector<Vec3> positions;
  /// #T tets, four indices into `positions` each.
  std::vector<Tet> tets;
};

/// Local face k of a tet is the face opposite local vertex k; its vertices, in an order whose
/// right-hand normal points out of a positively oriented tet.
inline constexpr std::array<std::array<int, 3>, 4> kTetFaces = {
    {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};

/// Signed volume (b-a)·((c-a)×(d-a))/6, m^3: positive when (a, b, c) turns counter-clockwise
/// seen from d's side reversed, i.e. for the canonical tet (0, e1, e2, e3).
inline double signed_tet_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

double signed_tet_volume(const TetMesh& mesh, std::size_t tet);

/// Neighbour of each tet across each local face (kTetFaces order); -1 on the boundary.
/// Fails a HOI_CHECK if a face is shared by more than two tets (a broken mesh).
std::vector<std::array<std::int32_t, 4>> tet_face_neighbors(const std::vector<Tet>& tets);

/// The same for untrusted input (a file): false, instead of a failed check, when some face
/// is shared by more than two tets.
bool try_tet_face_neighbors(const std::vector<Tet>& tets,
                            std::vector<std::array<std::int32_t, 4>>* neighbors);

/// A boundary face: the tet that owns it and the local face index.
struct BoundaryFace {
  std::int32_t tet;
  std::int8_t local_face;
};

/// Faces with a single incident tet, given the neighbours from tet_face_neighbors.
std::vector<BoundaryFace> boundary_faces(const std::vector<std::array<std::int32_t, 4>>& nbrs);

/// Key of an unordered triangle (sorted indices packed in 63 bits; needs #V < 2^21).
std::uint64_t sorted_face_key(std::int32_t a, std::int32_t b, std::int32_t c);

}  // namespace hoi::geo
