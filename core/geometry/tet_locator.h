#pragma once
/// \file
/// Point location in a tetrahedral mesh: which tet contains p, and p's barycentric
/// coordinates in it. A walk from a hint tet is tried first (joints move little between
/// frames, so last frame's tet is almost always the answer or a neighbour); an AABB tree over
/// the tets answers when the walk does not.
///
/// Thread safety: immutable after construction; `locate` may run concurrently.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/geometry/aabb_tree.h"
#include "core/geometry/tet_mesh.h"

namespace hoi::geo {

struct TetLocation {
  /// Containing tet, or -1 when p is outside the mesh.
  std::int32_t tet = -1;
  /// Barycentric coordinates of p for the tet's four vertices (sum 1, each >= -tolerance).
  Eigen::Vector4d bary = Eigen::Vector4d::Zero();
};

class TetLocator {
 public:
  TetLocator() = default;
  /// Precomputes per-tet inverse edge matrices, face neighbours and the tree. Tets must be
  /// non-degenerate (|volume| > 0); orientation may be either.
  explicit TetLocator(const TetMesh& mesh);

  /// Locates `p`. `hint` (a tet index, or -1) seeds the walk; pass last frame's tet.
  TetLocation locate(const Vec3& p, std::int32_t hint = -1) const;

  /// Reference implementation for tests: checks every tet.
  TetLocation locate_brute_force(const Vec3& p) const;

  std::size_t num_tets() const { return origin_.size(); }
  const std::vector<std::array<std::int32_t, 4>>& neighbors() const { return neighbors_; }

  /// Barycentric coordinates of p in tet t (no containment test).
  Eigen::Vector4d barycentric(std::int32_t t, const Vec3& p) const {
    const auto i = static_cast<std::size_t>(t);
    const Eigen::Vector3d l = inverse_edges_[i] * (p - origin_[i]);
    return {1.0 - l.sum(), l[0], l[1], l[2]};
  }

 private:
  static constexpr double kInsideTolerance = 1e-10;
  static constexpr int kMaxWalkSteps = 48;

  std::int32_t walk(const Vec3& p, std::int32_t start, Eigen::Vector4d* bary) const;

  std::vector<Eigen::Matrix3d> inverse_edges_;  // inverse of [p1-p0, p2-p0, p3-p0] per tet
  std::vector<Eigen::Vector3d> origin_;         // p0 per tet
  std::vector<std::array<std::int32_t, 4>> neighbors_;
  AabbTree tree_;
};

}  // namespace hoi::geo
