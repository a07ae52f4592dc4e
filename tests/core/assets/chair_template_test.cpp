#include "core/assets/chair_template.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/geometry/self_intersection.h"
#include "core/geometry/winding_number.h"
#include "tests/core/known_bug.h"

namespace hoi::assets {
namespace {

using ::testing::HasSubstr;

// Random parameters inside the ranges a real chair has; all valid, with or without armrests.
ChairParams random_params(std::mt19937& rng) {
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  ChairParams p;
  p.seat_height_m = u(0.35, 0.6);
  p.seat_width_m = u(0.35, 0.6);
  p.seat_depth_m = u(0.35, 0.6);
  p.seat_thickness_m = u(0.02, 0.08);
  p.back_height_m = u(0.3, 0.6);
  p.back_angle_rad = u(0.0, 0.5);
  p.leg_thickness_m = u(0.02, 0.06);
  p.armrest_height_m = u(0.1, 0.2);
  p.armrest_thickness_m = u(0.02, 0.05);
  return p;
}

// Every property a chair surface must have before it reaches TetGen.
void expect_valid_chair(const geo::TriMesh& mesh, const ChairParams& p, const std::string& what) {
  SCOPED_TRACE(what);
  const Status closed = geo::check_closed_oriented_manifold(mesh);
  EXPECT_TRUE(closed.ok()) << closed.to_string();
  EXPECT_EQ(geo::euler_characteristic(mesh), 2);
  EXPECT_GT(geo::signed_volume(mesh), 0.0);
  EXPECT_TRUE(geo::find_self_intersections(mesh).empty());
  const Eigen::AlignedBox3d box = geo::bounding_box(mesh);
  // Leg bottoms exactly on the floor.
  EXPECT_EQ(box.min().y(), 0.0);
  EXPECT_NEAR(box.min().x(), -p.seat_width_m / 2, 1e-12);
  EXPECT_NEAR(box.max().x(), p.seat_width_m / 2, 1e-12);
  // The seat's front edge is the front-most point; the back tilts backwards, behind the seat.
  EXPECT_NEAR(box.max().z(), p.seat_depth_m / 2, 1e-12);
  EXPECT_LE(box.min().z(), -p.seat_depth_m / 2 + 1e-12);
  EXPECT_NEAR(box.min().z(), -p.seat_depth_m / 2 - p.back_height_m * std::sin(p.back_angle_rad),
              1e-12);
  // Top of the back: the rear top corner rotated about the seat's rear top edge, or the front
  // top corner, whichever is higher.
  const double top = p.seat_height_m + p.back_height_m * std::cos(p.back_angle_rad) +
                     p.leg_thickness_m * std::sin(p.back_angle_rad);
  EXPECT_NEAR(box.max().y(), top, 1e-12);
  // The seat is inside, the space under it is not.
  EXPECT_NEAR(geo::winding_number(mesh, Vec3(0, p.seat_height_m - p.seat_thickness_m / 2, 0)), 1.0,
              1e-9);
  EXPECT_NEAR(geo::winding_number(mesh, Vec3(0, (p.seat_height_m - p.seat_thickness_m) / 2, 0)),
              0.0, 1e-9);
  // Every vertex is on or above the floor.
  for (const Vec3& v : mesh.positions) ASSERT_GE(v.y(), 0.0);
}

TEST(Chair, DefaultParamsAreValid) {
  const ChairParams p;
  EXPECT_TRUE(p.validate(false).ok());
  EXPECT_TRUE(p.validate(true).ok());
  for (int resolution : {1, 2, 3}) {
    for (bool armrests : {false, true}) {
      const Result<geo::TriMesh> chair = make_chair(p, {armrests, resolution});
      ASSERT_TRUE(chair.ok()) << chair.status().to_string();
      expect_valid_chair(
          *chair, p,
          "resolution " + std::to_string(resolution) + " armrests " + std::to_string(armrests));
    }
  }
}

TEST(Chair, ResolutionSetsTheSize) {
  const ChairParams p;
  for (bool armrests : {false, true}) {
    const Result<geo::TriMesh> r1 = make_chair(p, {armrests, 1});
    ASSERT_TRUE(r1.ok());
    for (int resolution = 1; resolution <= 4; ++resolution) {
      const Result<geo::TriMesh> chair = make_chair(p, {armrests, resolution});
      ASSERT_TRUE(chair.ok());
      // χ = 2 for a triangulated closed surface: F = 2V - 4.
      EXPECT_EQ(chair->num_triangles(), 2 * chair->num_vertices() - 4);
      // Every boundary quad is split r x r, so F grows exactly with r^2.
      EXPECT_EQ(chair->num_triangles(),
                r1->num_triangles() * static_cast<std::size_t>(resolution * resolution));
    }
  }
  // Note: chair_template.h says resolution 1 gives ~600 vertices (2 ~2.2K, 3 ~5K); the
  // template actually gives 218 (866, 1946) without armrests.
}

TEST(Chair, ArmrestsAreAttachedOnlyToTheBack) {
  ChairParams p;
  p.back_angle_rad = 0.0;
  const Result<geo::TriMesh> chair = make_chair(p, {true, 2});
  ASSERT_TRUE(chair.ok());
  const double w = p.seat_width_m / 2, t = p.leg_thickness_m, h = p.seat_height_m;
  const double arm_y = h + p.armrest_height_m + p.armrest_thickness_m / 2;
  // Inside each armrest near its front end, and clear space under it.
  for (double x : {-w + t / 2, w - t / 2}) {
    EXPECT_NEAR(geo::winding_number(*chair, Vec3(x, arm_y, p.seat_depth_m / 2 - 0.01)), 1.0, 1e-9);
    EXPECT_NEAR(geo::winding_number(*chair, Vec3(x, h + p.armrest_height_m / 2, 0.0)), 0.0, 1e-9);
  }
  // Without armrests that space is empty.
  const Result<geo::TriMesh> plain = make_chair(p, {false, 2});
  EXPECT_NEAR(geo::winding_number(*plain, Vec3(w - t / 2, arm_y, p.seat_depth_m / 2 - 0.01)), 0.0,
              1e-9);
}

TEST(Chair, RandomValidParamsShareConnectivity) {
  std::mt19937 rng(31415);
  for (bool armrests : {false, true}) {
    for (int resolution : {1, 2}) {
      const ChairTemplate tmpl{armrests, resolution};
      const Result<geo::TriMesh> reference = make_chair(ChairParams{}, tmpl);
      ASSERT_TRUE(reference.ok());
      for (int trial = 0; trial < 8; ++trial) {
        const ChairParams p = random_params(rng);
        ASSERT_TRUE(p.validate(armrests).ok()) << p.validate(armrests).to_string();
        const Result<geo::TriMesh> chair = make_chair(p, tmpl);
        ASSERT_TRUE(chair.ok()) << chair.status().to_string();
        expect_valid_chair(*chair, p, "trial " + std::to_string(trial));
        EXPECT_TRUE(geo::same_connectivity(*reference, *chair));
        EXPECT_NE(reference->positions, chair->positions);
      }
    }
  }
  // Different templates do not share connectivity.
  const Result<geo::TriMesh> a = make_chair(ChairParams{}, {false, 2});
  const Result<geo::TriMesh> b = make_chair(ChairParams{}, {true, 2});
  const Result<geo::TriMesh> c = make_chair(ChairParams{}, {false, 3});
  EXPECT_FALSE(geo::same_connectivity(*a, *b));
  EXPECT_FALSE(geo::same_connectivity(*a, *c));
}

TEST(Chair, IsDeterministic) {
  std::mt19937 rng(2);
  const ChairParams p = random_params(rng);
  const Result<geo::TriMesh> a = make_chair(p, {true, 2});
  const Result<geo::TriMesh> b = make_chair(p, {true, 2});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->triangles, b->triangles);
}

TEST(Chair, ValidateRejectsBadParams) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  double ChairParams::*const lengths[] = {
      &ChairParams::seat_height_m,    &ChairParams::seat_width_m,
      &ChairParams::seat_depth_m,     &ChairParams::seat_thickness_m,
      &ChairParams::back_height_m,    &ChairParams::leg_thickness_m,
      &ChairParams::armrest_height_m, &ChairParams::armrest_thickness_m};
  for (auto field : lengths) {
    for (double bad : {-0.1, 0.0, nan, inf}) {
      ChairParams p;
      p.*field = bad;
      const Status s = p.validate(false);
      EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << bad;
      EXPECT_FALSE(s.message().empty());
      EXPECT_FALSE(make_chair(p).ok());
    }
  }
  {
    ChairParams p;
    p.back_angle_rad = nan;
    EXPECT_THAT(p.validate(false).message(), HasSubstr("back_angle_rad"));
    p.back_angle_rad = 0.71;
    EXPECT_THAT(p.validate(false).message(), HasSubstr("back_angle_rad"));
    p.back_angle_rad = -0.71;
    EXPECT_EQ(p.validate(false).code(), StatusCode::kInvalidArgument);
    p.back_angle_rad = 0.7;
    EXPECT_TRUE(p.validate(false).ok());
  }
  {
    ChairParams p;
    p.seat_thickness_m = p.seat_height_m;
    EXPECT_THAT(p.validate(false).message(), HasSubstr("seat_thickness_m"));
  }
  {
    // Legs too thick for the seat width, then for the depth.
    ChairParams p;
    p.leg_thickness_m = p.seat_width_m / 2.4;
    EXPECT_THAT(p.validate(false).message(), HasSubstr("leg_thickness_m"));
    p = ChairParams{};
    p.seat_width_m = 1.0;
    p.leg_thickness_m = p.seat_depth_m / 2.4;
    EXPECT_THAT(p.validate(false).message(), HasSubstr("leg_thickness_m"));
    const Result<geo::TriMesh> r = make_chair(p);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  }
  {
    // Armrests reaching the top of the back matter only when the template has armrests.
    ChairParams p;
    p.armrest_height_m = p.back_height_m - p.armrest_thickness_m + 1e-6;
    EXPECT_TRUE(p.validate(false).ok());
    EXPECT_THAT(p.validate(true).message(), HasSubstr("armrests"));
    EXPECT_TRUE(make_chair(p, {false, 1}).ok());
    EXPECT_FALSE(make_chair(p, {true, 1}).ok());
    p.armrest_height_m = p.back_height_m + 0.1;
    EXPECT_EQ(p.validate(true).code(), StatusCode::kInvalidArgument);
  }
}

TEST(Chair, RejectsBadResolution) {
  for (int resolution : {0, -1, 9}) {
    const Result<geo::TriMesh> r = make_chair(ChairParams{}, {false, resolution});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), HasSubstr("resolution"));
  }
  EXPECT_TRUE(make_chair(ChairParams{}, {false, 8}).ok());
}

// A forward-tilted back rotates about the seat's rear top edge, so its front face swings down
// into the seat. validate() accepts such chairs; their surface must still be clean.
TEST(Chair, ForwardTiltedBackNeverYieldsASelfIntersectingSurface) {
  // Strong forward tilts are refused by validate(); milder ones with thick legs either build
  // a clean surface or are refused by make_chair's check of the result — never a bad mesh.
  ChairParams strong;
  strong.back_angle_rad = -0.7;
  EXPECT_FALSE(strong.validate(false).ok());
  for (const auto& [leg, back] :
       {std::pair{0.1, 0.45}, std::pair{0.045, 0.2}, std::pair{0.1, 0.2}}) {
    ChairParams p;
    p.back_angle_rad = -0.2;
    p.leg_thickness_m = leg;
    p.back_height_m = back;
    ASSERT_TRUE(p.validate(false).ok());
    const Result<geo::TriMesh> chair = make_chair(p, {false, 2});
    if (chair.ok()) {
      EXPECT_TRUE(geo::find_self_intersections(*chair).empty())
          << "leg " << leg << " back " << back;
    } else {
      EXPECT_EQ(chair.status().code(), StatusCode::kInvalidArgument);
      EXPECT_NE(chair.status().message().find("self-intersecting"), std::string::npos);
    }
  }
}

TEST(Chair, SlightForwardTiltIsClean) {
  ChairParams p;
  p.back_angle_rad = -0.1;
  for (bool armrests : {false, true}) {
    const Result<geo::TriMesh> chair = make_chair(p, {armrests, 2});
    ASSERT_TRUE(chair.ok());
    EXPECT_TRUE(geo::check_closed_oriented_manifold(*chair).ok());
    EXPECT_TRUE(geo::find_self_intersections(*chair).empty());
    EXPECT_EQ(geo::bounding_box(*chair).min().y(), 0.0);
  }
}

}  // namespace
}  // namespace hoi::assets
