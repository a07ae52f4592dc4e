#include "core/geometry/closest_point.h"

#include <gtest/gtest.h>

#include <random>

#include "core/assets/chair_template.h"

namespace hoi::geo {
namespace {

TEST(ClosestPoint, TriangleRegions) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_LT((closest_point_on_triangle(Vec3(0.2, 0.2, 1), a, b, c) - Vec3(0.2, 0.2, 0)).norm(),
            1e-15);                                                                    // face
  EXPECT_LT((closest_point_on_triangle(Vec3(-1, -1, 0), a, b, c) - a).norm(), 1e-15);  // vertex
  EXPECT_LT((closest_point_on_triangle(Vec3(0.5, -1, 0), a, b, c) - Vec3(0.5, 0, 0)).norm(),
            1e-15);  // edge
  EXPECT_LT((closest_point_on_triangle(Vec3(1, 1, 0), a, b, c) - Vec3(0.5, 0.5, 0)).norm(),
            1e-15);  // hypotenuse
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

TEST(ClosestPoint, FacingMatchesBruteForceAmongTrianglesFacingTheWay) {
  const TriMesh chair = assets::make_chair({}, {.armrests = true, .resolution = 2}).value();
  const TriangleTree tree(chair);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.8, 1.2);
  std::normal_distribution<double> g;
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
    const double min_cos = i % 2 == 0 ? 0.5 : 0.95;
    double best = 1e300;
    for (const auto& t : chair.triangles) {
      const Vec3& a = chair.positions[static_cast<std::size_t>(t[0])];
      const Vec3& b = chair.positions[static_cast<std::size_t>(t[1])];
      const Vec3& c = chair.positions[static_cast<std::size_t>(t[2])];
      if ((b - a).cross(c - a).normalized().dot(n) < min_cos) continue;
      best = std::min(best, (closest_point_on_triangle(p, a, b, c) - p).norm());
    }
    const ClosestPoint c = tree.closest_facing(p, n, min_cos);
    if (best == 1e300) {
      EXPECT_EQ(c.triangle, -1);
      continue;
    }
    ASSERT_GE(c.triangle, 0);
    EXPECT_NEAR(c.distance, best, 1e-12);
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-12);
    const auto& t = chair.triangles[static_cast<std::size_t>(c.triangle)];
    const Vec3 fn = (chair.positions[static_cast<std::size_t>(t[1])] -
                     chair.positions[static_cast<std::size_t>(t[0])])
                        .cross(chair.positions[static_cast<std::size_t>(t[2])] -
                               chair.positions[static_cast<std::size_t>(t[0])])
                        .normalized();
    EXPECT_GE(fn.dot(n), min_cos - 1e-12);
    // Never nearer than the unrestricted closest point.
    EXPECT_GE(c.distance, tree.closest(p).distance - 1e-15);
  }
  // Nothing faces a direction when every triangle is excluded.
  EXPECT_EQ(tree.closest_facing(Vec3::Zero(), Vec3::UnitY(), 1.5).triangle, -1);
}

}  // namespace
}  // namespace hoi::geo
