#include "core/geometry/closest_point.h"

#include <random>

#include <gtest/gtest.h>

#include "core/assets/chair_template.h"

namespace hoi::geo {
namespace {

TEST(ClosestPoint, TriangleRegions) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_LT((closest_point_on_triangle(Vec3(0.2, 0.2, 1), a, b, c) - Vec3(0.2, 0.2, 0)).norm(), 1e-15);  // face
  EXPECT_LT((closest_point_on_triangle(Vec3(-1, -1, 0), a, b, c) - a).norm(), 1e-15);                    // vertex
  EXPECT_LT((closest_point_on_triangle(Vec3(0.5, -1, 0), a, b, c) - Vec3(0.5, 0, 0)).norm(), 1e-15);     // edge
  EXPECT_LT((closest_point_on_triangle(Vec3(1, 1, 0), a, b, c) - Vec3(0.5, 0.5, 0)).norm(), 1e-15);      // hypotenuse
}

TEST(ClosestPoint, TreeMatchesBruteForceOnAChair) {
  const TriMesh chair = assets::make_chair({}, {.armrests = true, .resolution = 2}).value();
  const TriangleTree tree(chair);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.8, 1.2);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    double best = 1e300;
    for (const auto& t : chair.triangles) {
      const Vec3 q = closest_point_on_triangle(p, chair.positions[static_cast<std::size_t>(t[0])],
                                               chair.positions[static_cast<std::size_t>(t[1])],
                                               chair.positions[static_cast<std::size_t>(t[2])]);
      best = std::min(best, (q - p).norm());
    }
    const ClosestPoint c = tree.closest(p);
    EXPECT_NEAR(c.distance, best, 1e-12);
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-12);
    EXPECT_GE(c.triangle, 0);
  }
  EXPECT_EQ(TriangleTree(TriMesh{}).closest(Vec3::Zero()).triangle, -1);
}

}  // namespace
}  // namespace hoi::geo
