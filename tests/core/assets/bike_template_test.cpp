#include "core/assets/bike_template.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "core/geometry/closest_point.h"
#include "core/geometry/self_intersection.h"
#include "core/geometry/winding_number.h"

namespace hoi::assets {
namespace {

using ::testing::HasSubstr;

// Random parameters inside the ranges real bikes have (a child's bike to a tall road bike).
BikeParams random_params(std::mt19937& rng) {
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  BikeParams p;
  p.wheel_radius_m = u(0.25, 0.36);
  p.crank_length_m = u(0.15, 0.175);
  p.bb_drop_m = u(0.0, std::min(0.08, p.wheel_radius_m - p.crank_length_m - 0.07));
  p.chainstay_m = p.wheel_radius_m + u(0.08, 0.12);
  p.front_centre_m = p.wheel_radius_m + u(0.26, 0.32);
  p.saddle_height_m = u(0.75, 1.0);
  p.saddle_setback_m = u(0.02, 0.12);
  p.reach_m = u(0.36, 0.52);
  p.handlebar_height_m = u(std::max(0.8, 2 * p.wheel_radius_m + 0.22), 1.05);
  p.handlebar_width_m = u(0.45, 0.7);
  return p;
}

void expect_valid_bike(const Bike& bike, const BikeParams& p, const std::string& what) {
  SCOPED_TRACE(what);
  const geo::TriMesh& mesh = bike.mesh;
  const Status closed = geo::check_closed_oriented_manifold(mesh);
  EXPECT_TRUE(closed.ok()) << closed.to_string();
  EXPECT_EQ(geo::euler_characteristic(mesh), 2);
  EXPECT_GT(geo::signed_volume(mesh), 0.0);
  EXPECT_TRUE(geo::find_self_intersections(mesh).empty());
  const Eigen::AlignedBox3d box = geo::bounding_box(mesh);
  // Both rims stand on the floor.
  EXPECT_NEAR(box.min().y(), 0.0, 1e-12);
  int on_floor = 0;
  for (const Vec3& v : mesh.positions) on_floor += std::abs(v.y()) < 1e-12 ? 1 : 0;
  EXPECT_GE(on_floor, 8);  // two feet of four corners at least
  // The wheels span the wheelbase and a wheel's height.
  EXPECT_NEAR(box.min().z(), -p.chainstay_m - p.wheel_radius_m, 0.01);
  EXPECT_NEAR(box.max().z(), p.front_centre_m + p.wheel_radius_m, 0.01);
  // The landmarks are where the parameters put them, and on the surface.
  const BikeLandmarks& l = bike.landmarks;
  EXPECT_NEAR(l.saddle_top.y(), p.saddle_height_m, 0.002);
  EXPECT_NEAR(l.saddle_top.z(), -p.saddle_setback_m, 0.01);
  EXPECT_NEAR(l.left_grip.y(), p.handlebar_height_m, 1e-9);
  EXPECT_NEAR(l.left_grip.z(), p.reach_m, 1e-9);
  EXPECT_NEAR(l.left_grip.x() - l.right_grip.x(), p.handlebar_width_m, 0.02);
  EXPECT_GT(l.left_grip.x(), 0.0);
  EXPECT_NEAR(l.crank_centre.y(), p.wheel_radius_m - p.bb_drop_m, 0.01);
  EXPECT_NEAR(l.crank_length_m, p.crank_length_m, 1e-9);
  // The cranks as built: opposite, the right one down and forward.
  const Vec3 axis_offset(0, l.pedal_top_m, 0);
  EXPECT_LT(
      (l.right_pedal - axis_offset - l.crank_centre + l.left_pedal - axis_offset - l.crank_centre)
          .tail<2>()
          .norm(),
      1e-9);
  EXPECT_NEAR(std::hypot((l.right_pedal - l.crank_centre).y() - l.pedal_top_m,
                         (l.right_pedal - l.crank_centre).z()),
              p.crank_length_m, 1e-9);
  EXPECT_LT(l.right_crank_angle_rad, -1.0);
  EXPECT_GT(l.right_crank_angle_rad, -std::numbers::pi / 2);
  const geo::TriangleTree tree(mesh);
  for (const Vec3& q : {l.saddle_top, l.left_pedal, l.right_pedal}) {
    EXPECT_LT(tree.closest(q).distance, 1e-9) << q.transpose();
  }
  for (const Vec3& q : {l.left_grip, l.right_grip}) {
    EXPECT_NEAR(tree.closest(q).distance, l.grip_radius_m, 0.01) << q.transpose();
    EXPECT_GT(geo::winding_number(mesh, q), 0.5);  // on the bar's axis, inside the grip
  }
  // The space between the wheels above the crank is free (no top tube).
  EXPECT_LT(std::abs(geo::winding_number(mesh, Vec3(0, 0.7, 0.2))), 0.5);
}

TEST(BikeTemplate, DefaultBikeIsAClosedGenus0SurfaceWithItsLandmarks) {
  const BikeParams p;
  for (int res = 0; res <= 1; ++res) {
    auto bike = make_bike(p, {.resolution = res});
    ASSERT_TRUE(bike.ok()) << bike.status().to_string();
    std::printf("resolution %d: %zu vertices, %zu triangles\n", res, bike->mesh.num_vertices(),
                bike->mesh.num_triangles());
    expect_valid_bike(*bike, p, "resolution " + std::to_string(res));
  }
}

TEST(BikeTemplate, ConnectivityIsTheSameForEveryParameterSet) {
  const auto ref = make_bike({}, {.resolution = 1});
  ASSERT_TRUE(ref.ok());
  std::mt19937 rng(3);
  int made = 0;
  for (int i = 0; i < 20; ++i) {
    const BikeParams p = random_params(rng);
    auto bike = make_bike(p, {.resolution = 1});
    ASSERT_TRUE(bike.ok()) << "set " << i << ": " << bike.status().to_string() << " wheel "
                           << p.wheel_radius_m << " drop " << p.bb_drop_m << " stay "
                           << p.chainstay_m << " front " << p.front_centre_m << " saddle "
                           << p.saddle_height_m << " setback " << p.saddle_setback_m << " reach "
                           << p.reach_m << " bar " << p.handlebar_height_m << " width "
                           << p.handlebar_width_m << " crank " << p.crank_length_m;
    EXPECT_EQ(bike->mesh.triangles, ref->mesh.triangles);
    EXPECT_EQ(bike->mesh.num_vertices(), ref->mesh.num_vertices());
    expect_valid_bike(*bike, p, "set " + std::to_string(i));
    ++made;
  }
  EXPECT_EQ(made, 20);
}

TEST(BikeTemplate, BadParametersAreRefusedWithAReason) {
  auto msg = [](const BikeParams& p) { return make_bike(p).status().to_string(); };
  BikeParams p;
  p.wheel_radius_m = std::nan("");
  EXPECT_THAT(msg(p), HasSubstr("finite"));
  p = {};
  p.crank_length_m = 0.3;  // the pedal would dig into the floor
  EXPECT_THAT(msg(p), HasSubstr("clear the floor"));
  p = {};
  p.saddle_height_m = 0.4;
  EXPECT_THAT(msg(p), HasSubstr("saddle"));
  p = {};
  p.chainstay_m = 0.3;
  EXPECT_THAT(msg(p), HasSubstr("rear wheel"));
  p = {};
  p.reach_m = 0.1;
  EXPECT_THAT(msg(p), HasSubstr("reach_m"));
  p = {};
  p.handlebar_height_m = 0.75;
  EXPECT_THAT(msg(p), HasSubstr("front wheel"));
  EXPECT_THAT(make_bike({}, {.resolution = 5}).status().to_string(), HasSubstr("resolution"));
}

}  // namespace
}  // namespace hoi::assets
