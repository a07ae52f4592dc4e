#include "core/geometry/tri_mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "tests/core/test_meshes.h"

namespace hoi::geo {
namespace {

using ::testing::HasSubstr;

TEST(TriMesh, CubeIsClosedOrientedGenusZero) {
  const TriMesh cube = test::cube();
  EXPECT_EQ(cube.num_vertices(), 8u);
  EXPECT_EQ(cube.num_triangles(), 12u);
  EXPECT_EQ(euler_characteristic(cube), 2);
  const Status s = check_closed_oriented_manifold(cube);
  EXPECT_TRUE(s.ok()) << s.to_string();
  EXPECT_TRUE(check_indices_and_finite(cube).ok());
}

TEST(TriMesh, TetrahedronIsClosedOrientedGenusZero) {
  const TriMesh tet = test::tetrahedron();
  EXPECT_EQ(euler_characteristic(tet), 2);
  const Status s = check_closed_oriented_manifold(tet);
  EXPECT_TRUE(s.ok()) << s.to_string();
  // kTetFaces orients the canonical (positive) tet's faces outwards.
  EXPECT_NEAR(signed_volume(tet), 1.0 / 6.0, 1e-15);
}

TEST(TriMesh, CubeMeasures) {
  const TriMesh cube = test::cube();
  EXPECT_NEAR(signed_volume(cube), 1.0, 1e-15);
  EXPECT_NEAR(surface_area(cube), 6.0, 1e-14);
  // Every triangle has two unit edges and one diagonal.
  EXPECT_NEAR(mean_edge_length(cube), (2.0 + std::sqrt(2.0)) / 3.0, 1e-15);
  const Eigen::AlignedBox3d box = bounding_box(cube);
  EXPECT_EQ(box.min(), Vec3::Zero());
  EXPECT_EQ(box.max(), Vec3::Ones());
}

TEST(TriMesh, EmptyMesh) {
  const TriMesh empty;
  EXPECT_TRUE(bounding_box(empty).isEmpty());
  EXPECT_EQ(euler_characteristic(empty), 0);
  EXPECT_EQ(mean_edge_length(empty), 0.0);
  EXPECT_EQ(signed_volume(empty), 0.0);
  EXPECT_EQ(surface_area(empty), 0.0);
  const Status s = check_closed_oriented_manifold(empty);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("no triangles"));
}

TEST(TriMesh, ReversedCubeHasNegativeVolumeButIsStillOriented) {
  TriMesh cube = test::cube();
  for (auto& t : cube.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(signed_volume(cube), -1.0, 1e-15);
  EXPECT_TRUE(check_closed_oriented_manifold(cube).ok());
}

TEST(TriMesh, CubeWithOneTriangleRemovedHasHole) {
  TriMesh cube = test::cube();
  cube.triangles.erase(cube.triangles.begin() + 5);
  EXPECT_EQ(euler_characteristic(cube), 1);  // V=8, E=18, F=11
  const Status s = check_closed_oriented_manifold(cube);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("hole"));
  EXPECT_TRUE(check_indices_and_finite(cube).ok());  // only indices and values are checked
}

TEST(TriMesh, CubeWithOneFaceRemovedHasHole) {
  TriMesh cube = test::cube();
  cube.triangles.erase(cube.triangles.begin() + 2, cube.triangles.begin() + 4);
  EXPECT_EQ(euler_characteristic(cube), 1);  // V=8, E=17, F=10: a disk
  const Status s = check_closed_oriented_manifold(cube);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("hole"));
  EXPECT_THAT(s.message(), HasSubstr("edge"));
}

TEST(TriMesh, EveryFlippedTriangleIsDetected) {
  for (std::size_t f = 0; f < 12; ++f) {
    TriMesh cube = test::cube();
    std::swap(cube.triangles[f][0], cube.triangles[f][1]);
    EXPECT_EQ(euler_characteristic(cube), 2);  // topology alone does not see it
    const Status s = check_closed_oriented_manifold(cube);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << "flipped " << f;
    EXPECT_THAT(s.message(), HasSubstr("same direction")) << s.message();
  }
}

TEST(TriMesh, DuplicatedTriangleIsDetected) {
  TriMesh cube = test::cube();
  cube.triangles.push_back(cube.triangles[7]);
  const Status s = check_closed_oriented_manifold(cube);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("used twice"));
  EXPECT_THAT(s.message(), HasSubstr("triangles 7 and 12"));
}

TEST(TriMesh, OutOfRangeIndexIsDetected) {
  TriMesh cube = test::cube();
  cube.triangles[3][1] = 8;
  Status s = check_closed_oriented_manifold(cube);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("triangle 3 references vertex 8 of 8"));
  EXPECT_EQ(check_indices_and_finite(cube).code(), StatusCode::kInvalidArgument);

  cube.triangles[3][1] = -1;
  s = check_closed_oriented_manifold(cube);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("vertex -1"));
}

TEST(TriMesh, NonFiniteVertexIsDetected) {
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    for (int axis = 0; axis < 3; ++axis) {
      TriMesh cube = test::cube();
      cube.positions[6][axis] = bad;
      const Status s = check_closed_oriented_manifold(cube);
      EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
      EXPECT_THAT(s.message(), HasSubstr("vertex 6 has a non-finite coordinate"));
      EXPECT_EQ(check_indices_and_finite(cube).code(), StatusCode::kInvalidArgument);
    }
  }
}

TEST(TriMesh, DegenerateTrianglesAreDetected) {
  TriMesh repeated = test::cube();
  repeated.triangles[4][2] = repeated.triangles[4][0];
  Status s = check_closed_oriented_manifold(repeated);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("triangle 4 repeats a vertex"));

  // A closed "pillow" whose two triangles are collinear: zero area.
  TriMesh flat;
  flat.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  flat.triangles = {{0, 1, 2}, {0, 2, 1}};
  s = check_closed_oriented_manifold(flat);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("zero area"));
}

TEST(TriMesh, TwoDisjointCubes) {
  const TriMesh two = test::merge(test::cube(), test::cube(Vec3(3, 0, 0), 2.0));
  EXPECT_EQ(euler_characteristic(two), 4);
  EXPECT_TRUE(check_closed_oriented_manifold(two).ok());
  EXPECT_NEAR(signed_volume(two), 1.0 + 8.0, 1e-13);
  EXPECT_NEAR(surface_area(two), 6.0 + 24.0, 1e-13);
}

TEST(TriMesh, EulerCharacteristicCountsOnlyReferencedVertices) {
  TriMesh cube = test::cube();
  cube.positions.push_back(Vec3(5, 5, 5));  // unreferenced
  EXPECT_EQ(euler_characteristic(cube), 2);
}

// Volume and area transform as they should under random rigid motions and scales, and the
// checks do not care where the mesh is.
TEST(TriMesh, MeasuresUnderRigidMotionAndScale) {
  std::mt19937 rng(20240501);
  std::uniform_real_distribution<double> scale_d(0.1, 10.0);
  std::uniform_real_distribution<double> shift_d(-2.0, 2.0);
  const TriMesh cube = test::cube();
  for (int trial = 0; trial < 200; ++trial) {
    const double s = scale_d(rng);
    const Mat3 r = test::random_rotation(rng);
    const Vec3 b(shift_d(rng), shift_d(rng), shift_d(rng));
    const TriMesh moved = test::transformed(cube, s * r, b);
    ASSERT_TRUE(check_closed_oriented_manifold(moved).ok());
    EXPECT_EQ(euler_characteristic(moved), 2);
    // Rounding of the a·(b×c) sum grows with the cube of the coordinates' magnitude.
    const double vol_tol = 1e-13 * std::pow(b.norm() + 2.0 * s, 3);
    EXPECT_NEAR(signed_volume(moved), s * s * s, vol_tol);
    EXPECT_NEAR(surface_area(moved), 6.0 * s * s, 1e-10 * s * s);
    EXPECT_NEAR(mean_edge_length(moved), s * (2.0 + std::sqrt(2.0)) / 3.0, 1e-12 * s);
    // A mirror flips the sign of the volume.
    const Mat3 mirror = Eigen::Vector3d(-1, 1, 1).asDiagonal();
    EXPECT_NEAR(signed_volume(test::transformed(cube, s * r * mirror, b)), -s * s * s, vol_tol);
    EXPECT_TRUE(same_connectivity(cube, moved));
  }
}

TEST(TriMesh, SameConnectivity) {
  const TriMesh a = test::cube();
  TriMesh b = test::cube(Vec3(1, 2, 3), 4.0);
  EXPECT_TRUE(same_connectivity(a, b));
  std::swap(b.triangles[0], b.triangles[1]);
  EXPECT_FALSE(same_connectivity(a, b));
  TriMesh c = test::cube();
  c.positions.push_back(Vec3::Zero());
  EXPECT_FALSE(same_connectivity(a, c));
  TriMesh d = test::cube();
  std::swap(d.triangles[3][0], d.triangles[3][1]);
  EXPECT_FALSE(same_connectivity(a, d));
}

TEST(TriMesh, CountFlipped) {
  const TriMesh a = test::cube();
  // Moved and scaled: nothing turns. Mirrored in x (M): a normal n becomes -M n, so the
  // four faces across y and z turn (8 triangles) and the two across x do not.
  const TriMesh moved = test::cube(Vec3(1, 2, 3), 4.0);
  EXPECT_EQ(count_flipped(a.positions, moved.positions, a.triangles, true), 0);
  std::vector<Vec3> mirrored = a.positions;
  for (Vec3& p : mirrored) p.x() = -p.x();
  ASSERT_EQ(a.triangles.size(), 12u);
  EXPECT_EQ(count_flipped(a.positions, mirrored, a.triangles, false), 8);
  // Collapsed onto the plane x = 0: triangles with area only in x lose it; they count only
  // when degenerate ones do.
  std::vector<Vec3> flat = a.positions;
  for (Vec3& p : flat) p.x() = 0.0;
  EXPECT_EQ(count_flipped(a.positions, flat, a.triangles, false), 0);
  EXPECT_GT(count_flipped(a.positions, flat, a.triangles, true), 0);
}

}  // namespace
}  // namespace hoi::geo
