#include "core/geometry/self_intersection.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "tests/core/known_bug.h"
#include "tests/core/test_meshes.h"

namespace hoi::geo {
namespace {

const Vec3 kA(0, 0, 0), kB(1, 0, 0), kC(0, 1, 0);

TEST(SegmentIntersectsTriangle, CrossingSegment) {
  EXPECT_TRUE(segment_intersects_triangle(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1), kA, kB, kC, 0.0));
  EXPECT_TRUE(segment_intersects_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, -1), kA, kB, kC, 0.0));
  // Slanted.
  EXPECT_TRUE(segment_intersects_triangle(Vec3(-0.5, 0.1, -1), Vec3(0.9, 0.1, 1), kA, kB, kC, 0.0));
  // Orientation of the triangle does not matter.
  EXPECT_TRUE(segment_intersects_triangle(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1), kA, kC, kB, 0.0));
}

TEST(SegmentIntersectsTriangle, MissingSegments) {
  // Crosses the plane outside the triangle.
  EXPECT_FALSE(segment_intersects_triangle(Vec3(0.8, 0.8, -1), Vec3(0.8, 0.8, 1), kA, kB, kC, 0.0));
  EXPECT_FALSE(
      segment_intersects_triangle(Vec3(-0.1, 0.5, -1), Vec3(-0.1, 0.5, 1), kA, kB, kC, 0.0));
  // Both ends on one side.
  EXPECT_FALSE(
      segment_intersects_triangle(Vec3(0.2, 0.2, 0.5), Vec3(0.2, 0.2, 1), kA, kB, kC, 0.0));
  EXPECT_FALSE(
      segment_intersects_triangle(Vec3(0.2, 0.2, -0.5), Vec3(0.3, 0.1, -1), kA, kB, kC, 0.0));
  // Stops short of the plane.
  EXPECT_FALSE(
      segment_intersects_triangle(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, -1e-3), kA, kB, kC, 1e-6));
  // Coplanar: not handled by this test (documented).
  EXPECT_FALSE(segment_intersects_triangle(Vec3(-1, 0.2, 0), Vec3(1, 0.2, 0), kA, kB, kC, 0.0));
  // Degenerate triangle.
  EXPECT_FALSE(
      segment_intersects_triangle(Vec3(0.5, 0, -1), Vec3(0.5, 0, 1), kA, kB, Vec3(2, 0, 0), 0.0));
}

TEST(SegmentIntersectsTriangle, ToleranceWidensTheTriangle) {
  // Passes 1e-9 outside an edge: a miss without tolerance, a touch with 1e-6.
  const Vec3 r(-1e-9, 0.5, -1), s(-1e-9, 0.5, 1);
  EXPECT_FALSE(segment_intersects_triangle(r, s, kA, kB, kC, 0.0));
  EXPECT_TRUE(segment_intersects_triangle(r, s, kA, kB, kC, 1e-6));
  // An end exactly on the triangle touches it.
  EXPECT_TRUE(segment_intersects_triangle(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 0), kA, kB, kC, 0.0));
}

TEST(SegmentIntersectsTriangle, ToleranceAppliesToAnEndNearThePlane) {
  const Vec3 p(0.2, 0.2, -1), q(0.2, 0.2, -1e-9);
  EXPECT_FALSE(segment_intersects_triangle(p, q, kA, kB, kC, 0.0));
  EXPECT_TRUE(segment_intersects_triangle(p, q, kA, kB, kC, 1e-6));
  EXPECT_TRUE(segment_intersects_triangle(q, p, kA, kB, kC, 1e-6));
}

// Random segments against the canonical triangle, with an independent oracle (plane crossing
// parameter and barycentric test), staying clear of the boundary cases.
TEST(SegmentIntersectsTriangle, MatchesOracle) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.5);
  int hits = 0, tested = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng)), q(u(rng), u(rng), u(rng));
    if (std::abs(p.z()) < 1e-6 || std::abs(q.z()) < 1e-6) continue;
    bool expected = false;
    if ((p.z() < 0) != (q.z() < 0)) {
      const double s = p.z() / (p.z() - q.z());
      const Vec3 x = p + s * (q - p);
      const double margin = std::min({x.x(), x.y(), 1.0 - x.x() - x.y()});
      if (std::abs(margin) < 1e-6) continue;
      expected = margin > 0;
    }
    ++tested;
    hits += expected ? 1 : 0;
    EXPECT_EQ(segment_intersects_triangle(p, q, kA, kB, kC, 0.0), expected)
        << p.transpose() << " | " << q.transpose();
  }
  EXPECT_GT(hits, 500);
  EXPECT_GT(tested, 15000);
}

TEST(FindSelfIntersections, ClosedCubesHaveNone) {
  EXPECT_TRUE(find_self_intersections(test::cube()).empty());
  EXPECT_TRUE(find_self_intersections(test::tetrahedron()).empty());
  // Two cubes apart, and two cubes touching only at a gap of 1 mm.
  EXPECT_TRUE(
      find_self_intersections(test::merge(test::cube(), test::cube(Vec3(2, 0, 0)))).empty());
  EXPECT_TRUE(
      find_self_intersections(test::merge(test::cube(), test::cube(Vec3(1.001, 0, 0)))).empty());
  // A cube nested inside another does not intersect it either.
  EXPECT_TRUE(
      find_self_intersections(test::merge(test::cube(Vec3::Constant(-1), 3.0), test::cube()))
          .empty());
  EXPECT_TRUE(find_self_intersections(TriMesh{}).empty());
}

TEST(FindSelfIntersections, InterpenetratingCubes) {
  const TriMesh a = test::cube();
  const TriMesh two = test::merge(a, test::cube(Vec3(0.5, 0.3, 0.2)));
  const auto pairs = find_self_intersections(two);
  ASSERT_FALSE(pairs.empty());
  std::set<std::pair<std::int32_t, std::int32_t>> unique(pairs.begin(), pairs.end());
  EXPECT_EQ(unique.size(), pairs.size());
  for (const auto& [i, j] : pairs) {
    EXPECT_LT(i, j);
    // One triangle from each cube: each cube alone is clean.
    EXPECT_LT(i, 12);
    EXPECT_GE(j, 12);
    EXPECT_LT(j, 24);
  }
}

TEST(FindSelfIntersections, MaxReportedLimitsTheList) {
  const TriMesh two = test::merge(test::cube(), test::cube(Vec3(0.5, 0.3, 0.2)));
  const auto all = find_self_intersections(two, {1000, 1e-9});
  ASSERT_GT(all.size(), 2u);
  SelfIntersectionOptions one;
  one.max_reported = 1;
  EXPECT_EQ(find_self_intersections(two, one).size(), 1u);
  SelfIntersectionOptions two_only;
  two_only.max_reported = 2;
  EXPECT_EQ(find_self_intersections(two, two_only).size(), 2u);
}

TEST(FindSelfIntersections, RandomRigidMotionsOfOverlappingCubes) {
  // Two unit cubes whose centres are closer than 1 along every axis always overlap; farther
  // than sqrt(3) apart they never do.
  std::mt19937 rng(100);
  std::uniform_real_distribution<double> close(-0.8, 0.8);
  std::uniform_real_distribution<double> shift(-5.0, 5.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Mat3 r = test::random_rotation(rng);
    const Vec3 b(shift(rng), shift(rng), shift(rng));
    const Vec3 offset(close(rng), close(rng), close(rng));
    const TriMesh overlapping =
        test::transformed(test::merge(test::cube(), test::cube(offset)), r, b);
    EXPECT_FALSE(find_self_intersections(overlapping).empty()) << offset.transpose();
    const Vec3 far_offset = offset.normalized() * 1.8;
    const TriMesh apart =
        test::transformed(test::merge(test::cube(), test::cube(far_offset)), r, b);
    EXPECT_TRUE(find_self_intersections(apart).empty()) << far_offset.transpose();
  }
}

// A small cube resting against the x = 1 face of the unit cube, its footprint
// [0.1, 0.3] x [0.6, 0.8] clear of that face's edges and diagonal, so only the small cube's
// x-direction edges can meet the big face.
TriMesh cube_against_face(double gap) {
  return test::merge(test::cube(), test::cube(Vec3(1.0 + gap, 0.1, 0.6), 0.2));
}

TEST(FindSelfIntersections, TouchingCubesCount) {
  EXPECT_FALSE(find_self_intersections(cube_against_face(0.0)).empty());
  EXPECT_TRUE(find_self_intersections(cube_against_face(1e-6)).empty());
  // Overlapping partly across the face edge is found too.
  EXPECT_FALSE(
      find_self_intersections(test::merge(test::cube(), test::cube(Vec3(1.0, 0.3, 0.2)))).empty());
}

TEST(FindSelfIntersections, CloserThanToleranceCounts) {
  EXPECT_FALSE(find_self_intersections(cube_against_face(1e-12)).empty());
}

TEST(FindSelfIntersections, FoldedVertexIsDetected) {
  // Push one cube corner through the opposite face: its triangles cross the far ones.
  TriMesh cube = test::cube();
  cube.positions[7] = Vec3(0.4, 0.4, -0.5);
  EXPECT_FALSE(find_self_intersections(cube).empty());
}

TEST(FindSelfIntersections, CoplanarOverlapWithoutSharedVertices) {
  // Two triangles in the plane z = 0 overlapping in their interiors, no shared vertex.
  TriMesh mesh;
  mesh.positions = {Vec3(0, 0, 0),     Vec3(1, 0, 0),     Vec3(0, 1, 0),
                    Vec3(0.2, 0.2, 0), Vec3(1.2, 0.2, 0), Vec3(0.2, 1.2, 0)};
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_FALSE(find_self_intersections(mesh).empty());
}

}  // namespace
}  // namespace hoi::geo
