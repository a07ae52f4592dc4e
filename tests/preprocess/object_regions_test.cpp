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
    ASSERT_EQ(regions->size(), 1u);
    const ObjectRegion& seat = regions->front();
    EXPECT_EQ(seat.name, "seat");
    EXPECT_NEAR(point(seat, "seat_center").y(), h, 0.005) << h;
    // Front and back edges about a seat depth apart, left and right about a width apart
    // (percentiles of the top: a little inside the edges); the back covers the seat's rear.
    EXPECT_NEAR(point(seat, "seat_left").x() - point(seat, "seat_right").x(), p.seat_width_m, 0.06);
    EXPECT_GT(point(seat, "seat_front").z() - point(seat, "seat_back").z(), 0.5 * p.seat_depth_m);
    EXPECT_GT(point(seat, "seat_front").z(), point(seat, "seat_center").z());
    EXPECT_NEAR(seat.area_m2, p.seat_width_m * p.seat_depth_m, 0.08);
  }
}

TEST(ObjectRegions, NoSeatAtSittingHeightIsAClearError) {
  const geo::TriMesh low_box = test::box_mesh(Vec3(-0.2, 0, -0.2), Vec3(0.2, 0.1, 0.2));
  auto r = find_regions(low_box, ObjectKind::kSeat);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("faces up between 0.2 and 1.0 m"), std::string::npos) << r.status().to_string();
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
  ASSERT_EQ(regions->size(), 1u);
  EXPECT_EQ(regions->front().name, "rim");
  EXPECT_NEAR(point(regions->front(), "rim_center").y(), geo::bounding_box(*glass).max().y(), 1e-9);
  EXPECT_GT(regions->front().area_m2, 0.0);
}

// Known answers: a surface that is the raw box grown by d on every side is d from it.
TEST(ObjectRegions, FidelityOfAnOffsetSurfaceIsTheOffset) {
  const geo::TriMesh raw = test::subdivided_box(Vec3(-0.2, 0, -0.2), Vec3(0.2, 0.45, 0.2), 8);
  const double d = 0.02;
  const geo::TriMesh grown = test::subdivided_box(Vec3(-0.2 - d, -d, -0.2 - d), Vec3(0.2 + d, 0.45 + d, 0.2 + d), 8);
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
