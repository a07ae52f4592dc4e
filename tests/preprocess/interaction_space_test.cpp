#include "preprocess/interaction_space.h"

#include <gtest/gtest.h>

#include "core/geometry/tet_mesh.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

TEST(InteractionSpace, FullBallKeepsInnerSurfaceAndLabelsRegions) {
  const geo::TriMesh box = test::subdivided_box(Vec3(-0.2, -0.1, -0.15), Vec3(0.2, 0.3, 0.15), 3);
  auto space = build_interaction_space(box, box, {.outer_radius_m = 1.0});
  ASSERT_TRUE(space.ok()) << space.status().to_string();
  // Inner vertices first, unchanged.
  for (std::size_t i = 0; i < box.positions.size(); ++i) {
    EXPECT_EQ(space->mesh.positions[i], box.positions[i]);
    EXPECT_TRUE(space->vertex_flags[i] & map::kVertexInner);
  }
  EXPECT_EQ(space->inner_triangles, box.triangles);
  double interior_volume = 0.0;
  double total_volume = 0.0;
  for (std::size_t t = 0; t < space->mesh.tets.size(); ++t) {
    const double v = geo::signed_tet_volume(space->mesh, t);
    EXPECT_GT(v, 0.0);
    total_volume += v;
    if (space->tet_regions[t] == map::Region::kInterior) interior_volume += v;
  }
  // The interior region is exactly the box; the whole is the inscribed polyhedron of E.
  EXPECT_NEAR(interior_volume, 0.4 * 0.4 * 0.3, 1e-12);
  EXPECT_LT(total_volume, 4.0 / 3.0 * M_PI);
  EXPECT_GT(total_volume, 0.8 * 4.0 / 3.0 * M_PI);
  for (std::size_t v = 0; v < space->mesh.positions.size(); ++v) {
    if (space->vertex_flags[v] & map::kVertexOuter) {
      EXPECT_NEAR((space->mesh.positions[v] - space->center).norm(), 1.0, 1e-12);
    }
  }
}

TEST(InteractionSpace, FloorModeCutsAtTheFloorAndMeshesTheHalfBall) {
  const geo::TriMesh chair = test::chair({}, 1);
  auto space = build_interaction_space(chair, chair, {.floor_mode = true, .outer_radius_m = 1.6});
  ASSERT_TRUE(space.ok()) << space.status().to_string();
  double min_y = 1e9;
  int floor_vertices = 0;
  for (std::size_t v = 0; v < space->mesh.positions.size(); ++v) {
    min_y = std::min(min_y, space->mesh.positions[v].y());
    if (space->vertex_flags[v] & map::kVertexFloor) {
      ++floor_vertices;
      EXPECT_EQ(space->mesh.positions[v].y(), 0.0);
    }
  }
  EXPECT_EQ(min_y, 0.0);
  EXPECT_GT(floor_vertices, 30);
  // The four leg bottoms are no longer part of the inner surface.
  EXPECT_LT(space->inner_triangles.size(), chair.triangles.size());
  std::size_t interior = 0;
  for (map::Region r : space->tet_regions) interior += r == map::Region::kInterior ? 1 : 0;
  EXPECT_GT(interior, 0u);
  EXPECT_LT(interior, space->tet_regions.size() / 2);
}

TEST(FloorCut, ClipsTrianglesThatCrossTheFloor) {
  const geo::TriMesh box = test::subdivided_box(Vec3(-0.2, -0.13, -0.15), Vec3(0.2, 0.37, 0.15), 2);
  const geo::TriMesh target = test::transformed(box, Mat3::Identity() * 1.1, Vec3(0, 0.013, 0));
  auto cut = cut_at_floor(box, target, 1e-9);
  ASSERT_TRUE(cut.ok()) << cut.status().to_string();
  for (const Vec3& p : cut->source.positions) EXPECT_GE(p.y(), 0.0);
  for (const Vec3& p : cut->target.positions) EXPECT_GE(p.y(), 0.0);
  // The open boundary lies on the floor: every edge used once has both ends at y = 0.
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : cut->source.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      uses[{std::min(a, b), std::max(a, b)}]++;
    }
  }
  int boundary = 0;
  for (const auto& [e, n] : uses) {
    if (n == 1) {
      ++boundary;
      EXPECT_EQ(cut->source.positions[static_cast<std::size_t>(e.first)].y(), 0.0);
      EXPECT_EQ(cut->source.positions[static_cast<std::size_t>(e.second)].y(), 0.0);
    } else {
      EXPECT_EQ(n, 2);
    }
  }
  EXPECT_GT(boundary, 8);
}

TEST(InteractionSpace, RefusesBadInput) {
  const geo::TriMesh box = test::box_mesh(Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1));
  // Different connectivity.
  const geo::TriMesh other = test::subdivided_box(Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1), 2);
  auto r = build_interaction_space(box, other, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  // A hole.
  geo::TriMesh holed = box;
  holed.triangles.pop_back();
  r = build_interaction_space(holed, holed, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("hole"), std::string::npos) << r.status().message();
  // Non-finite.
  geo::TriMesh nan = box;
  nan.positions[3].x() = std::nan("");
  EXPECT_FALSE(build_interaction_space(nan, nan, {}).ok());
  // Radius too small.
  r = build_interaction_space(box, box, {.outer_radius_m = 0.1});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("radius"), std::string::npos);
}

// The box [-0.1, 0.1]^3 and the box [lo, hi] as one mesh (the second's vertices last).
geo::TriMesh two_boxes(const Vec3& lo, const Vec3& hi) {
  geo::TriMesh a = test::box_mesh(Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1));
  const geo::TriMesh b = test::box_mesh(lo, hi);
  const auto offset = static_cast<std::int32_t>(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return a;
}

TEST(InteractionSpace, SelfIntersectingInputIsAnErrorNotACrash) {
  // Two interpenetrating boxes in one mesh: closed and oriented, but self-intersecting.
  const geo::TriMesh a = two_boxes(Vec3(0.0, 0.0, 0.0), Vec3(0.2, 0.2, 0.2));
  auto r = build_interaction_space(a, a, {.outer_radius_m = 1.0});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("intersects itself"), std::string::npos);
}

TEST(InteractionSpace, ACrossingTargetIsAcceptedOnlyWhenAllowed) {
  // I1 is two separate boxes (fine for TetGen); in I2 the second is moved into the first.
  const geo::TriMesh a = two_boxes(Vec3(0.2, 0.0, 0.0), Vec3(0.4, 0.2, 0.2));
  geo::TriMesh crossing = a;
  for (std::size_t v = crossing.positions.size() / 2; v < crossing.positions.size(); ++v)
    crossing.positions[v].x() -= 0.25;
  auto refused = build_interaction_space(a, crossing, {.outer_radius_m = 1.5});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("target surface intersects itself"), std::string::npos)
      << refused.status().message();
  auto accepted =
      build_interaction_space(a, crossing, {.outer_radius_m = 1.5, .target_may_intersect = true});
  ASSERT_TRUE(accepted.ok()) << accepted.status().to_string();
  EXPECT_EQ(accepted->inner_target, crossing.positions);
  // The source still may not cross: TetGen meshes it.
  EXPECT_FALSE(
      build_interaction_space(crossing, a, {.outer_radius_m = 1.5, .target_may_intersect = true})
          .ok());
}

TEST(InteractionSpace, TargetBelowTheFloorIsRefused) {
  const geo::TriMesh chair = test::chair({}, 1);
  geo::TriMesh sunk = chair;
  for (Vec3& p : sunk.positions) p.y() -= 0.1;
  auto r = build_interaction_space(chair, sunk, {.floor_mode = true});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hoi::pre
