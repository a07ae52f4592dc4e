#include "preprocess/object_regions.h"

#include <gtest/gtest.h>

#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

Vec3 point(const ObjectRegion& r, const std::string& name) {
  for (const auto& [n, p] : r.points) {
    if (n == name) return p;
  }
  ADD_FAILURE() << "no point " << name;
  return Vec3::Zero();
}

TEST(ObjectRegions, SeatTopOfTemplateChairsAtTheirKnownHeights) {
  for (double h : {0.38, 0.45, 0.60}) {
    assets::ChairParams p;
    p.seat_height_m = h;
    const geo::TriMesh chair = test::chair(p, 2);
    auto regions = find_regions(chair, ObjectKind::kSeat);
    ASSERT_TRUE(regions.ok()) << regions.status().to_string();
    ASSERT_EQ(regions->size(), 2u);  // the seat and the backrest
    const ObjectRegion& seat = regions->front();
    EXPECT_EQ(seat.name, "seat");
    EXPECT_NEAR(point(seat, "seat_center").y(), h, 0.005) << h;
    // Front and back edges about a seat depth apart, left and right about a width apart
    // (percentiles of the top: a little inside the edges); the back covers the seat's rear.
    EXPECT_NEAR(point(seat, "seat_left").x() - point(seat, "seat_right").x(), p.seat_width_m, 0.06);
    EXPECT_GT(point(seat, "seat_front").z() - point(seat, "seat_back").z(), 0.5 * p.seat_depth_m);
    EXPECT_GT(point(seat, "seat_front").z(), point(seat, "seat_center").z());
    EXPECT_NEAR(seat.area_m2, p.seat_width_m * p.seat_depth_m, 0.08);
    EXPECT_TRUE(seat.gated);
    // The backrest: its front face, above the seat, behind the seat's centre, not gated.
    const ObjectRegion& back = (*regions)[1];
    EXPECT_EQ(back.name, "back");
    EXPECT_FALSE(back.gated);
    const Vec3 c = point(back, "back_center");
    EXPECT_GT(c.y(), h + 0.08);
    EXPECT_LT(c.y(), h + p.back_height_m);
    EXPECT_LT(c.z(), point(seat, "seat_back").z() + 0.05);
    EXPECT_NEAR(c.x(), 0.0, 0.02);
    EXPECT_GT(back.area_m2, 0.01);
  }
}

// The template chair with armrests: their tops at the known height, one each side.
TEST(ObjectRegions, ArmrestTopsOfATemplateChair) {
  assets::ChairParams p;
  auto chair = assets::make_chair(p, {.armrests = true, .resolution = 2});
  ASSERT_TRUE(chair.ok()) << chair.status().to_string();
  auto regions = find_regions(*chair, ObjectKind::kSeat);
  ASSERT_TRUE(regions.ok()) << regions.status().to_string();
  ASSERT_EQ(regions->size(), 3u);
  const ObjectRegion& arms = (*regions)[2];
  EXPECT_EQ(arms.name, "arms");
  EXPECT_FALSE(arms.gated);
  const Vec3 l = point(arms, "arm_left"), r = point(arms, "arm_right");
  const double top = p.seat_height_m + p.armrest_height_m + p.armrest_thickness_m;
  EXPECT_NEAR(l.y(), top, 0.01);
  EXPECT_NEAR(r.y(), top, 0.01);
  EXPECT_GT(l.x(), 0.5 * p.seat_width_m - 0.05);
  EXPECT_LT(r.x(), -0.5 * p.seat_width_m + 0.05);
  // Without armrests, no "arms".
  auto plain = find_regions(test::chair(p, 2), ObjectKind::kSeat);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->size(), 2u);
}

// A stool (a seat on legs, nothing above it) has a seat and no backrest.
TEST(ObjectRegions, BacklessSeatHasNoBack) {
  geo::TriMesh stool = test::box_mesh(Vec3(-0.2, 0.40, -0.2), Vec3(0.2, 0.45, 0.2));
  for (double x : {-0.18, 0.15}) {
    for (double z : {-0.18, 0.15})
      stool = test::merged(stool, test::box_mesh(Vec3(x, 0, z), Vec3(x + 0.03, 0.40, z + 0.03)));
  }
  auto regions = find_regions(stool, ObjectKind::kSeat);
  ASSERT_TRUE(regions.ok()) << regions.status().to_string();
  ASSERT_EQ(regions->size(), 1u);
  EXPECT_NEAR(point(regions->front(), "seat_center").y(), 0.45, 1e-9);
}

// A back cushion resting on the seat base covers the strip under it: not part of the seat.
TEST(ObjectRegions, SeatUnderABackCushionIsNotTheSeat) {
  const geo::TriMesh base = test::subdivided_box(Vec3(-0.3, 0, -0.3), Vec3(0.3, 0.42, 0.3), 12);
  const geo::TriMesh cushion =
      test::subdivided_box(Vec3(-0.3, 0.42, -0.3), Vec3(0.3, 0.9, -0.18), 6);
  auto regions = find_regions(test::merged(base, cushion), ObjectKind::kSeat);
  ASSERT_TRUE(regions.ok()) << regions.status().to_string();
  const ObjectRegion& seat = regions->front();
  // The sittable top runs from the cushion's front face (z = -0.18) to the front (0.3).
  EXPECT_GT(point(seat, "seat_back").z(), -0.19);
  EXPECT_NEAR(seat.area_m2, 0.6 * 0.48, 0.03);
  ASSERT_EQ(regions->size(), 2u);
  EXPECT_NEAR(point((*regions)[1], "back_center").z(), -0.18, 1e-9);
}

// Refinement keeps the surface: the same area, every new triangle inside its parent, edges
// under the bound.
TEST(ObjectRegions, RefinementSplitsLongTrianglesAndKeepsTheSurface) {
  const geo::TriMesh box = test::box_mesh(Vec3(-0.3, 0, -0.3), Vec3(0.3, 0.42, 0.3));
  const geo::TriMesh fine = refined_for_regions(box, 0.03);
  auto area = [](const geo::TriMesh& m) {
    double a = 0;
    for (const auto& t : m.triangles) {
      a += 0.5 * (m.positions[static_cast<std::size_t>(t[1])] -
                  m.positions[static_cast<std::size_t>(t[0])])
                     .cross(m.positions[static_cast<std::size_t>(t[2])] -
                            m.positions[static_cast<std::size_t>(t[0])])
                     .norm();
    }
    return a;
  };
  EXPECT_NEAR(area(fine), area(box), 1e-9);
  EXPECT_GT(fine.triangles.size(), 100 * box.triangles.size());
  for (const auto& t : fine.triangles) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE((fine.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] -
                 fine.positions[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])])
                    .norm(),
                0.03 + 1e-12);
    }
  }
}

// The same sofa as above in two triangles a face (AWS SofaB is 654 triangles): found on the
// refined surface, the seat still stops at the cushion.
TEST(ObjectRegions, LowPolySeatUnderACushionIsSplitWhereTheCushionCoversIt) {
  const geo::TriMesh sofa =
      test::merged(test::box_mesh(Vec3(-0.3, 0, -0.3), Vec3(0.3, 0.42, 0.3)),
                   test::box_mesh(Vec3(-0.3, 0.42, -0.3), Vec3(0.3, 0.9, -0.18)));
  auto coarse = find_regions(sofa, ObjectKind::kSeat);
  ASSERT_TRUE(coarse.ok());
  EXPECT_GT(coarse->front().area_m2, 0.3);  // its two triangles reach under the cushion
  auto regions = find_regions(refined_for_regions(sofa), ObjectKind::kSeat);
  ASSERT_TRUE(regions.ok()) << regions.status().to_string();
  EXPECT_NEAR(regions->front().area_m2, 0.6 * 0.48, 0.02);
  EXPECT_GT(point(regions->front(), "seat_back").z(), -0.19);
}

TEST(ObjectRegions, NoSeatAtSittingHeightIsAClearError) {
  const geo::TriMesh low_box = test::box_mesh(Vec3(-0.2, 0, -0.2), Vec3(0.2, 0.1, 0.2));
  auto r = find_regions(low_box, ObjectKind::kSeat);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("faces up between 0.2 and 1.0 m"), std::string::npos)
      << r.status().to_string();
  // A thin pole: something at sitting height, but no area to sit on.
  const geo::TriMesh pole = test::box_mesh(Vec3(-0.01, 0, -0.01), Vec3(0.01, 0.5, 0.01));
  auto q = find_regions(pole, ObjectKind::kSeat);
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.status().message().find("no seat"), std::string::npos) << q.status().to_string();
}

TEST(ObjectRegions, RimIsTheTopTenthOfAGlass) {
  auto glass = assets::make_glass({});
  ASSERT_TRUE(glass.ok());
  auto regions = find_regions(*glass, ObjectKind::kHandheld);
  ASSERT_TRUE(regions.ok());
  ASSERT_EQ(regions->size(), 2u);
  EXPECT_EQ(regions->front().name, "rim");
  EXPECT_TRUE(regions->front().gated);
  EXPECT_NEAR(point(regions->front(), "rim_center").y(), geo::bounding_box(*glass).max().y(), 1e-9);
  EXPECT_GT(regions->front().area_m2, 0.0);
  const ObjectRegion& base = (*regions)[1];
  EXPECT_EQ(base.name, "base");
  EXPECT_FALSE(base.gated);
  EXPECT_NEAR(point(base, "base_center").y(), geo::bounding_box(*glass).min().y(), 1e-9);
  EXPECT_NEAR(point(base, "base_center").x(), 0.0, 1e-3);
  EXPECT_GT(base.area_m2, 0.0);
}

// Known answers: a surface that is the raw box grown by d on every side is d from it.
TEST(ObjectRegions, FidelityOfAnOffsetSurfaceIsTheOffset) {
  const geo::TriMesh raw = test::subdivided_box(Vec3(-0.2, 0, -0.2), Vec3(0.2, 0.45, 0.2), 8);
  const double d = 0.02;
  const geo::TriMesh grown =
      test::subdivided_box(Vec3(-0.2 - d, -d, -0.2 - d), Vec3(0.2 + d, 0.45 + d, 0.2 + d), 8);
  auto regions = find_regions(raw, ObjectKind::kSeat);
  ASSERT_TRUE(regions.ok()) << regions.status().to_string();
  const RegionFidelity seat = region_fidelity(raw, regions->front(), grown);
  EXPECT_NEAR(seat.raw_to_inner.p95_m, d, 1e-6);  // the top face is exactly d below the grown one
  EXPECT_NEAR(seat.inner_to_raw.p95_m, d, 0.3 * d);
  EXPECT_NEAR(seat.p95_m(), std::max(seat.raw_to_inner.p95_m, seat.inner_to_raw.p95_m), 0);
  const RegionFidelity same = region_fidelity(raw, regions->front(), raw);
  EXPECT_LT(same.p95_m(), 1e-9);
}

}  // namespace
}  // namespace hoi::pre
