// The signed distance grid's interpolation (core/geometry/distance_grid.h) on fields with known
// answers: a plane (exact everywhere, trilinear reproduces linear fields), outside the grid,
// validation.
#include "core/geometry/distance_grid.h"

#include <gtest/gtest.h>

namespace hoi::geo {
namespace {

// The field of the plane y = 0.3 (negative below), sampled on a 5 cm grid.
DistanceGrid plane_grid() {
  DistanceGrid g;
  g.origin = Vec3(-0.5, 0.0, -0.5);
  g.cell_m = 0.05;
  g.points = Eigen::Vector3i(21, 21, 21);
  g.values.resize(21 * 21 * 21);
  for (int k = 0; k < 21; ++k) {
    for (int j = 0; j < 21; ++j) {
      for (int i = 0; i < 21; ++i)
        g.values[static_cast<std::size_t>(i) +
                 21u * (static_cast<std::size_t>(j) + 21u * static_cast<std::size_t>(k))] =
            static_cast<float>(j * 0.05 - 0.3);
    }
  }
  return g;
}

TEST(DistanceGrid, ReproducesALinearFieldAndItsGradientBetweenPoints) {
  const DistanceGrid g = plane_grid();
  for (const Vec3& p : {Vec3(0.013, 0.311, -0.2), Vec3(-0.37, 0.02, 0.41), Vec3(0.2, 0.77, 0.0)}) {
    Vec3 grad;
    EXPECT_NEAR(g.value(p, &grad), p.y() - 0.3, 1e-6) << p.transpose();
    EXPECT_NEAR((grad - Vec3::UnitY()).norm(), 0.0, 1e-5);
  }
}

TEST(DistanceGrid, OutsideTheGridTheDistanceGrowsAwayFromIt) {
  const DistanceGrid g = plane_grid();
  Vec3 grad;
  const double v = g.value(Vec3(2.0, 0.5, 0.0), &grad);  // 1.5 m beyond x = 0.5
  EXPECT_NEAR(v, 0.2 + 1.5, 1e-6);
  EXPECT_NEAR((grad - Vec3::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_GT(g.value(Vec3(0, -5, 0)), 0.0);  // positive far from the object, whatever the side
}

TEST(DistanceGrid, EmptyIsInfinitelyFar) {
  const DistanceGrid g;
  Vec3 grad;
  EXPECT_TRUE(std::isinf(g.value(Vec3::Zero(), &grad)));
  EXPECT_EQ(grad, Vec3::Zero());
  EXPECT_TRUE(validate_distance_grid(g, "empty").ok());
}

TEST(DistanceGrid, ValidationNamesTheProblem) {
  DistanceGrid g = plane_grid();
  EXPECT_TRUE(validate_distance_grid(g, "f").ok());
  g.values.pop_back();
  EXPECT_NE(validate_distance_grid(g, "f").message().find("values for"), std::string::npos);
  g = plane_grid();
  g.values[7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(validate_distance_grid(g, "f").message().find("not finite"), std::string::npos);
  g = plane_grid();
  g.cell_m = 0;
  EXPECT_FALSE(validate_distance_grid(g, "f").ok());
  g = plane_grid();
  g.points.x() = 1;
  EXPECT_FALSE(validate_distance_grid(g, "f").ok());
}

}  // namespace
}  // namespace hoi::geo
