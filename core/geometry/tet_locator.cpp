#include "core/geometry/tet_locator.h"

namespace hoi::geo {

TetLocator::TetLocator(const TetMesh& mesh) {
  const std::size_t n = mesh.tets.size();
  inverse_edges_.resize(n);
  origin_.resize(n);
  std::vector<Eigen::AlignedBox3d> boxes(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Tet& tet = mesh.tets[t];
    const Vec3& p0 = mesh.positions[static_cast<std::size_t>(tet[0])];
    Eigen::Matrix3d edges;
    for (int k = 0; k < 3; ++k) {
      edges.col(k) =
          mesh.positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(k) + 1])] - p0;
    }
    HOI_CHECK_MSG(edges.determinant() != 0.0, "degenerate tet in TetLocator");
    inverse_edges_[t] = edges.inverse();
    origin_[t] = p0;
    for (std::int32_t v : tet) boxes[t].extend(mesh.positions[static_cast<std::size_t>(v)]);
  }
  neighbors_ = tet_face_neighbors(mesh.tets);
  tree_ = AabbTree(boxes);
}

// Visibility walk: step across the face opposite the most negative barycentric coordinate.
// In a convex Delaunay-like mesh this reaches p; in general it may stall or leave the mesh, so
// it is bounded and the tree takes over.
std::int32_t TetLocator::walk(const Vec3& p, std::int32_t start, Eigen::Vector4d* bary) const {
  std::int32_t t = start;
  std::int32_t previous = -1;
  for (int step = 0; step < kMaxWalkSteps; ++step) {
    const Eigen::Vector4d b = barycentric(t, p);
    int worst = 0;
    const double min_b = b.minCoeff(&worst);
    if (min_b >= -kInsideTolerance) {
      *bary = b;
      return t;
    }
    std::int32_t next = neighbors_[static_cast<std::size_t>(t)][static_cast<std::size_t>(worst)];
    if (next == previous) {
      // Do not bounce straight back; try the second most negative coordinate instead.
      double second = 0.0;
      int alt = -1;
      for (int k = 0; k < 4; ++k) {
        if (k != worst && b[k] < second) {
          second = b[k];
          alt = k;
        }
      }
      if (alt < 0) return -1;
      next = neighbors_[static_cast<std::size_t>(t)][static_cast<std::size_t>(alt)];
    }
    if (next < 0) return -1;
    previous = t;
    t = next;
  }
  return -1;
}

TetLocation TetLocator::locate(const Vec3& p, std::int32_t hint) const {
  TetLocation out;
  if (origin_.empty()) return out;
  if (hint >= 0 && static_cast<std::size_t>(hint) < origin_.size()) {
    const std::int32_t t = walk(p, hint, &out.bary);
    if (t >= 0) {
      out.tet = t;
      return out;
    }
  }
  tree_.visit_containing(p, [&](std::int32_t t) {
    const Eigen::Vector4d b = barycentric(t, p);
    if (b.minCoeff() >= -kInsideTolerance) {
      out.tet = t;
      out.bary = b;
      return true;
    }
    return false;
  });
  return out;
}

TetLocation TetLocator::locate_brute_force(const Vec3& p) const {
  TetLocation out;
  for (std::size_t t = 0; t < origin_.size(); ++t) {
    const Eigen::Vector4d b = barycentric(static_cast<std::int32_t>(t), p);
    if (b.minCoeff() >= -kInsideTolerance) {
      out.tet = static_cast<std::int32_t>(t);
      out.bary = b;
      return out;
    }
  }
  return out;
}

}  // namespace hoi::geo
