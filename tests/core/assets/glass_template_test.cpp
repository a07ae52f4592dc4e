#include "core/assets/glass_template.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/geometry/self_intersection.h"
#include "core/geometry/winding_number.h"
#include "tests/core/known_bug.h"

namespace hoi::assets {
namespace {

using ::testing::HasSubstr;

// Random valid glasses; `flaring` keeps the rim at least as wide as the base.
GlassParams random_params(std::mt19937& rng, bool flaring) {
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  GlassParams p;
  p.height_m = u(0.08, 0.2);
  p.bottom_radius_m = u(0.02, 0.05);
  p.top_radius_m = flaring ? u(p.bottom_radius_m, p.bottom_radius_m + 0.03) : u(0.02, 0.07);
  p.wall_thickness_m = u(0.002, 0.009);
  p.base_thickness_m = u(0.005, 0.035);
  return p;
}

// Outer and inner wall radius at height y (the true surface of revolution).
double outer_radius(const GlassParams& p, double y) {
  return p.bottom_radius_m + (p.top_radius_m - p.bottom_radius_m) * y / p.height_m;
}
double inner_radius(const GlassParams& p, double y) {
  const double s = (p.height_m - y) / (p.height_m - p.base_thickness_m);
  const double rti = p.top_radius_m - p.wall_thickness_m;
  const double rbi = p.bottom_radius_m - p.wall_thickness_m;
  return rti + (rbi - rti) * s;
}

void expect_valid_glass(const geo::TriMesh& mesh, const GlassParams& p, bool check_intersections) {
  const Status closed = geo::check_closed_oriented_manifold(mesh);
  EXPECT_TRUE(closed.ok()) << closed.to_string();
  EXPECT_EQ(geo::euler_characteristic(mesh), 2);  // genus 0
  EXPECT_GT(geo::signed_volume(mesh), 0.0);
  if (check_intersections) {
    EXPECT_TRUE(geo::find_self_intersections(mesh).empty());
  }
  const Eigen::AlignedBox3d box = geo::bounding_box(mesh);
  EXPECT_EQ(box.min().y(), 0.0);
  EXPECT_NEAR(box.max().y(), p.height_m, 1e-15);
  const double r = std::max(p.bottom_radius_m, p.top_radius_m);
  EXPECT_NEAR(box.max().x(), r, 1e-15);
  double max_radius = 0.0;
  for (const Vec3& v : mesh.positions) max_radius = std::max(max_radius, std::hypot(v.x(), v.z()));
  EXPECT_NEAR(max_radius, r, 1e-12);
  // The cavity is open to the top: outside the solid.
  EXPECT_NEAR(geo::winding_number(mesh, Vec3(0, p.height_m / 2, 0)), 0.0, 1e-9);
  EXPECT_NEAR(geo::winding_number(mesh, Vec3(0, p.height_m * 0.999, 0)), 0.0, 1e-6);
  // The base and the middle of the wall are inside.
  EXPECT_NEAR(geo::winding_number(mesh, Vec3(0, p.base_thickness_m / 2, 0)), 1.0, 1e-9);
  const double y = p.height_m / 2;
  const double mid_wall = 0.5 * (outer_radius(p, y) + inner_radius(p, y));
  const double phi = std::numbers::pi / 48;  // between two of the 24 segments
  EXPECT_NEAR(
      geo::winding_number(mesh, Vec3(mid_wall * std::cos(phi), y, mid_wall * std::sin(phi))), 1.0,
      1e-9);
  // Far away and under the table.
  EXPECT_NEAR(geo::winding_number(mesh, Vec3(0, -0.01, 0)), 0.0, 1e-9);
  EXPECT_NEAR(geo::winding_number(mesh, Vec3(1, 1, 1)), 0.0, 1e-9);
}

TEST(Glass, DefaultIsValid) {
  const GlassParams p;
  ASSERT_TRUE(p.validate().ok());
  const Result<geo::TriMesh> glass = make_glass(p);
  ASSERT_TRUE(glass.ok()) << glass.status().to_string();
  expect_valid_glass(*glass, p, true);
  // Vertex count from the template: two poles plus one ring per profile point.
  const GlassTemplate t;
  const std::size_t rings = 2 * static_cast<std::size_t>(t.base_divisions) +
                            2 * static_cast<std::size_t>(t.wall_divisions);
  EXPECT_EQ(glass->num_vertices(), 2 + rings * static_cast<std::size_t>(t.segments));
}

TEST(Glass, TemplatesOfDifferentSizes) {
  const GlassParams p;
  for (const GlassTemplate& t :
       {GlassTemplate{6, 1, 1}, GlassTemplate{12, 4, 2}, GlassTemplate{48, 16, 5}}) {
    const Result<geo::TriMesh> glass = make_glass(p, t);
    ASSERT_TRUE(glass.ok()) << glass.status().to_string();
    EXPECT_TRUE(geo::check_closed_oriented_manifold(*glass).ok());
    EXPECT_EQ(geo::euler_characteristic(*glass), 2);
    EXPECT_GT(geo::signed_volume(*glass), 0.0);
    EXPECT_TRUE(geo::find_self_intersections(*glass).empty());
  }
}

TEST(Glass, VolumeApproachesTheSolidOfRevolution) {
  GlassParams p;
  p.top_radius_m = p.bottom_radius_m;  // a straight cylinder cup
  const Result<geo::TriMesh> glass = make_glass(p, {256, 4, 4});
  ASSERT_TRUE(glass.ok());
  const double ro = p.bottom_radius_m, ri = ro - p.wall_thickness_m;
  const double exact =
      std::numbers::pi * (ro * ro * p.height_m - ri * ri * (p.height_m - p.base_thickness_m));
  EXPECT_NEAR(geo::signed_volume(*glass), exact, 1e-3 * exact);
}

TEST(Glass, RandomFlaringParamsAreValidAndShareConnectivity) {
  std::mt19937 rng(2718);
  const Result<geo::TriMesh> reference = make_glass(GlassParams{});
  ASSERT_TRUE(reference.ok());
  for (int trial = 0; trial < 20; ++trial) {
    const GlassParams p = random_params(rng, true);
    ASSERT_TRUE(p.validate().ok()) << p.validate().to_string();
    const Result<geo::TriMesh> glass = make_glass(p);
    ASSERT_TRUE(glass.ok()) << glass.status().to_string();
    SCOPED_TRACE("trial " + std::to_string(trial));
    expect_valid_glass(*glass, p, true);
    EXPECT_TRUE(geo::same_connectivity(*reference, *glass));
  }
}

// Any valid glass, including ones narrowing towards the rim: topology and connectivity hold.
TEST(Glass, RandomValidParamsShareConnectivity) {
  std::mt19937 rng(1618);
  const Result<geo::TriMesh> reference = make_glass(GlassParams{});
  int tested = 0;
  for (int trial = 0; trial < 200 && tested < 20; ++trial) {
    const GlassParams p = random_params(rng, false);
    if (!p.validate().ok()) continue;
    ++tested;
    const Result<geo::TriMesh> glass = make_glass(p);
    ASSERT_TRUE(glass.ok());
    EXPECT_TRUE(geo::check_closed_oriented_manifold(*glass).ok());
    EXPECT_EQ(geo::euler_characteristic(*glass), 2);
    EXPECT_GT(geo::signed_volume(*glass), 0.0);
    EXPECT_TRUE(geo::same_connectivity(*reference, *glass));
  }
  EXPECT_EQ(tested, 20);
}

TEST(Glass, NarrowingGlassWithThickBaseDoesNotSelfIntersect) {
  GlassParams p;
  p.height_m = 0.14;
  p.bottom_radius_m = 0.05;
  p.top_radius_m = 0.02;
  p.wall_thickness_m = 0.005;
  p.base_thickness_m = 0.05;
  if (!p.validate().ok()) return;  // refusing these parameters is a correct fix too
  const Result<geo::TriMesh> glass = make_glass(p);
  ASSERT_TRUE(glass.ok());
  EXPECT_TRUE(geo::find_self_intersections(*glass).empty());
  // The wall at the cavity's bottom corner must have positive thickness.
  EXPECT_GT(outer_radius(p, p.base_thickness_m), inner_radius(p, p.base_thickness_m));
}

TEST(Glass, ValidateRejectsBadParams) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double GlassParams::*const lengths[] = {
      &GlassParams::height_m, &GlassParams::bottom_radius_m, &GlassParams::top_radius_m,
      &GlassParams::wall_thickness_m, &GlassParams::base_thickness_m};
  for (auto field : lengths) {
    for (double bad : {-0.01, 0.0, nan, std::numeric_limits<double>::infinity()}) {
      GlassParams p;
      p.*field = bad;
      const Status s = p.validate();
      EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
      EXPECT_FALSE(s.message().empty());
      const Result<geo::TriMesh> r = make_glass(p);
      EXPECT_FALSE(r.ok());
    }
  }
  GlassParams p;
  p.wall_thickness_m = p.bottom_radius_m / 2;  // wall as thick as half the smaller radius
  EXPECT_THAT(p.validate().message(), HasSubstr("wall_thickness_m"));
  p = GlassParams{};
  p.top_radius_m = 0.011;
  p.wall_thickness_m = 0.006;
  EXPECT_THAT(p.validate().message(), HasSubstr("wall_thickness_m"));
  p = GlassParams{};
  p.base_thickness_m = p.height_m / 2;
  EXPECT_THAT(p.validate().message(), HasSubstr("base_thickness_m"));
}

TEST(Glass, RejectsBadTemplate) {
  for (const GlassTemplate& t :
       {GlassTemplate{5, 8, 3}, GlassTemplate{24, 0, 3}, GlassTemplate{24, 8, 0}}) {
    const Result<geo::TriMesh> r = make_glass(GlassParams{}, t);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), HasSubstr("segments"));
  }
}

}  // namespace
}  // namespace hoi::assets
