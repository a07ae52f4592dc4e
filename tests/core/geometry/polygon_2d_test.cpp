#include "core/geometry/polygon_2d.h"

#include <gtest/gtest.h>

#include <random>

namespace hoi::geo {
namespace {

TEST(Polygon2d, HullOfASquareWithInnerPoints) {
  std::vector<Eigen::Vector2d> pts = {{0, 0},     {1, 0},     {1, 1}, {0, 1},
                                      {0.5, 0.5}, {0.2, 0.7}, {1, 0}};
  std::vector<Eigen::Vector2d> hull;
  hull.reserve(pts.size() + 1);
  convex_hull_2d(&pts, &hull);
  ASSERT_EQ(hull.size(), 4u);
  // Counter-clockwise.
  double area2 = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(area2, 2.0, 1e-12);
  EXPECT_NEAR(signed_distance_to_convex(hull, {0.5, 0.5}), -0.5, 1e-12);
  EXPECT_NEAR(signed_distance_to_convex(hull, {2.0, 0.5}), 1.0, 1e-12);
  Eigen::Vector2d c;
  EXPECT_NEAR(signed_distance_to_convex(hull, {2.0, 2.0}, &c), std::sqrt(2.0), 1e-12);
  EXPECT_LT((c - Eigen::Vector2d(1, 1)).norm(), 1e-12);
}

TEST(Polygon2d, DegenerateHulls) {
  std::vector<Eigen::Vector2d> pts = {{1, 1}}, hull;
  convex_hull_2d(&pts, &hull);
  EXPECT_EQ(hull.size(), 1u);
  EXPECT_NEAR(signed_distance_to_convex(hull, {1, 2}), 1.0, 1e-12);
  pts = {{0, 0}, {2, 0}, {1, 0}};
  convex_hull_2d(&pts, &hull);
  EXPECT_NEAR(signed_distance_to_convex(hull, {1, 1}), 1.0,
              1e-12);  // a segment: distance, never inside
  hull.clear();
  EXPECT_TRUE(std::isinf(signed_distance_to_convex(hull, {0, 0})));
}

TEST(Polygon2d, RandomPointsInsideTheirHull) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Eigen::Vector2d> pts, hull;
    for (int i = 0; i < 30; ++i) pts.emplace_back(n(rng), n(rng));
    const std::vector<Eigen::Vector2d> copy = pts;
    hull.reserve(pts.size() + 1);
    convex_hull_2d(&pts, &hull);
    for (const auto& p : copy) EXPECT_LE(signed_distance_to_convex(hull, p), 1e-12);
  }
}

}  // namespace
}  // namespace hoi::geo
