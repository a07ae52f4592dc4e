#pragma once
/// \file
/// Fast generalized winding numbers (Barill, Dickson, Schmidt, Levin, Jacobson 2018, "Fast
/// Winding Numbers for Soups and Clouds"): a tree over the triangles; a node far from the query
/// point (distance > β × its radius) contributes its first-order (dipole) term, the sum of its
/// triangles' area-weighted normals placed at their area-weighted centroid; near nodes are
/// opened, and leaves use the exact solid angles. Error is controlled by β: the paper pairs
/// β = 2 with second-order terms; with the first-order term alone we use β = 3 (measured on
/// a 5K-triangle chair: max error 0.08 at β = 2, see the test for β = 3). Used to sign distances on
/// voxel grids for mesh cleanup, where the brute-force sum over all triangles per grid point is far
/// too slow.
///
/// Thread safety: immutable after construction; queries are const.

#include <vector>

#include "core/geometry/tri_mesh.h"

namespace hoi::geo {

class FastWindingNumber {
 public:
  explicit FastWindingNumber(const TriMesh& mesh, double beta = 3.0);

  /// Approximate winding number at p (1 inside a closed outward surface, 0 outside).
  double operator()(const Vec3& p) const;

 private:
  struct Node {
    Vec3 center = Vec3::Zero();      // area-weighted centroid
    Vec3 normal_sum = Vec3::Zero();  // Σ area · unit normal (= ½ Σ cross products)
    double radius = 0.0;             // max distance from center to the node's vertices
    std::int32_t left = -1, right = -1;
    std::int32_t first = 0, count = 0;
  };
  std::int32_t build(std::int32_t begin, std::int32_t end, int depth);

  const TriMesh& mesh_;
  double beta_;
  std::vector<Node> nodes_;
  std::vector<std::int32_t> order_;
  std::vector<Vec3> centroids_;
};

}  // namespace hoi::geo
