#include "core/map/map_data.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "tests/core/map/test_maps.h"

namespace hoi::map {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The data is refused with data_loss and a message naming the problem.
void expect_refused(const MapData& d, const std::string& fragment) {
  const Status s = validate_map_data(d);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.to_string();
  EXPECT_THAT(s.message(), HasSubstr(fragment));
}

TEST(ValidateMapData, TestMapsAreValid) {
  for (bool floor_mode : {false, true}) {
    const MapData d =
        test::make_test_map(test::general_affine(), test::general_shift(), floor_mode);
    const Status s = validate_map_data(d);
    EXPECT_TRUE(s.ok()) << s.to_string();
    EXPECT_EQ(d.source_positions.size(), 64u);
    EXPECT_EQ(d.tets.size(), 162u);
  }
  // An empty inner surface is allowed.
  MapData d = test::make_test_map();
  d.inner_source_positions.clear();
  d.inner_target_positions.clear();
  d.inner_triangles.clear();
  EXPECT_TRUE(validate_map_data(d).ok());
}

TEST(ValidateMapData, CountMismatches) {
  MapData d = test::make_test_map();
  d.inner_target_positions.pop_back();
  expect_refused(d, "I1 has 5 vertices but I2 has 4");

  d = test::make_test_map();
  d.target_positions.push_back(Vec3::Zero());
  expect_refused(d, "M1 has 64 vertices but M2 has 65");

  d = test::make_test_map();
  d.tet_regions.pop_back();
  expect_refused(d, "162 tets but 161 region entries");

  d = test::make_test_map();
  d.vertex_flags.push_back(0);
  expect_refused(d, "64 vertices but 65 vertex flags");

  d = test::make_test_map();
  d.inner_source_positions = d.source_positions;
  d.inner_source_positions.push_back(Vec3::Zero());
  d.inner_target_positions = d.target_positions;
  d.inner_target_positions.push_back(Vec3::Zero());
  expect_refused(d, "more vertices than the tet mesh");
}

TEST(ValidateMapData, EmptyMapsAreRefused) {
  expect_refused(MapData{}, "no vertices or no tets");
  MapData d = test::make_test_map();
  d.tets.clear();
  d.tet_regions.clear();
  expect_refused(d, "no vertices or no tets");
}

TEST(ValidateMapData, NonFiniteValues) {
  for (double bad : {kNaN, kInf, -kInf}) {
    for (int axis = 0; axis < 3; ++axis) {
      MapData d = test::make_test_map();
      d.source_positions[40][axis] = bad;
      expect_refused(d, "M1 vertex 40 is not finite");

      d = test::make_test_map();
      d.target_positions[63][axis] = bad;
      expect_refused(d, "M2 vertex 63 is not finite");

      d = test::make_test_map();
      d.inner_source_positions[2][axis] = bad;
      d.source_positions[2][axis] = bad;
      expect_refused(d, "I1 vertex 2 is not finite");

      d = test::make_test_map();
      d.inner_target_positions[4][axis] = bad;
      expect_refused(d, "I2 vertex 4 is not finite");

      d = test::make_test_map();
      d.build.center[axis] = bad;
      expect_refused(d, "outer ball");
    }
    MapData d = test::make_test_map();
    d.build.outer_radius_m = bad;
    expect_refused(d, "outer ball");
  }
  for (double bad_radius : {0.0, -1.0}) {
    MapData d = test::make_test_map();
    d.build.outer_radius_m = bad_radius;
    expect_refused(d, "outer ball");
  }
}

TEST(ValidateMapData, InnerSurfaceMustBeTheFirstVertices) {
  MapData d = test::make_test_map();
  d.inner_source_positions[3].x() += 1e-12;
  expect_refused(d, "inner-surface vertex 3 differs from tet-mesh vertex 3");
  d = test::make_test_map();
  d.inner_target_positions[0].z() -= 1.0;
  expect_refused(d, "inner-surface vertex 0");
}

TEST(ValidateMapData, IndicesOutOfRange) {
  for (std::int32_t bad : {5, 64, -1, std::numeric_limits<std::int32_t>::max()}) {
    MapData d = test::make_test_map();
    d.inner_triangles[1][2] = bad;
    expect_refused(d, "inner triangle 1 has vertex index " + std::to_string(bad) + " outside 0..5");
  }
  for (std::int32_t bad : {64, 1000, -1, std::numeric_limits<std::int32_t>::min()}) {
    for (int k = 0; k < 4; ++k) {
      MapData d = test::make_test_map();
      d.tets[100][static_cast<std::size_t>(k)] = bad;
      expect_refused(d, "tet 100 has vertex index " + std::to_string(bad) + " outside 0..64");
    }
  }
}

TEST(ValidateMapData, BadTets) {
  MapData d = test::make_test_map();
  d.tets[7][3] = d.tets[7][1];
  expect_refused(d, "tet 7 repeats vertex");

  // Negative volume: two vertices swapped.
  d = test::make_test_map();
  std::swap(d.tets[20][0], d.tets[20][1]);
  expect_refused(d, "tet 20 is degenerate or not positively oriented in M1");

  // Zero volume: four coplanar grid vertices (0, 1, 4, 5 lie in z = -1.5).
  d = test::make_test_map();
  d.tets[0] = {0, 1, 4, 5};
  expect_refused(d, "tet 0 is degenerate or not positively oriented");

  // Nearly flat: volume over cubed longest edge below 1e-12 is corrupt data.
  d = test::make_test_map();
  {
    const geo::Tet& t = d.tets[30];
    const Vec3 p0 = d.source_positions[static_cast<std::size_t>(t[0])];
    const Vec3 p1 = d.source_positions[static_cast<std::size_t>(t[1])];
    const Vec3 p2 = d.source_positions[static_cast<std::size_t>(t[2])];
    // Put the fourth vertex 1e-14 above the plane of the other three (positive side).
    const Vec3 n = (p1 - p0).cross(p2 - p0).normalized();
    d.source_positions.push_back(p0 + 0.3 * (p1 - p0) + 0.3 * (p2 - p0) + 1e-14 * n);
    d.target_positions.push_back(d.source_positions.back());
    d.vertex_flags.push_back(0);
    d.tets.push_back({t[0], t[1], t[2], 64});
    d.tet_regions.push_back(Region::kInteractionSpace);
  }
  ASSERT_GT(geo::signed_tet_volume(d.source_positions[static_cast<std::size_t>(d.tets.back()[0])],
                                   d.source_positions[static_cast<std::size_t>(d.tets.back()[1])],
                                   d.source_positions[static_cast<std::size_t>(d.tets.back()[2])],
                                   d.source_positions[64]),
            0.0);
  expect_refused(d, "tet 162 is degenerate");

  // The orientation that counts is M1's: an inverted M2 is allowed (the untangler's
  // business, reported in the stats).
  d = test::make_test_map(-Mat3::Identity(), Vec3::Zero());
  EXPECT_TRUE(validate_map_data(d).ok());
}

TEST(ValidateMapData, FaceSharedByThreeTets) {
  // A copy of an interior tet puts a third tet on each of its inner faces.
  MapData d = test::make_test_map();
  d.tets.push_back(d.tets[40]);
  d.tet_regions.push_back(Region::kInteractionSpace);
  expect_refused(d, "a face is shared by more than two tets");
  // Three tets on one face, none of them a copy.
  d = test::make_test_map();
  d.source_positions.push_back(Vec3(-1.2, -1.2, -2.0));  // below the z = -1.5 boundary face
  d.target_positions.push_back(d.source_positions.back());
  d.vertex_flags.push_back(0);
  d.source_positions.push_back(Vec3(-1.2, -1.2, -3.0));
  d.target_positions.push_back(d.source_positions.back());
  d.vertex_flags.push_back(0);
  // Grid vertices 0, 1, 5 span a boundary triangle of z = -1.5 that belongs to one tet.
  for (std::int32_t apex : {64, 65}) {
    geo::Tet t = {0, 1, 5, apex};
    const auto p = [&](int k) {
      return d.source_positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
    };
    if (geo::signed_tet_volume(p(0), p(1), p(2), p(3)) < 0) std::swap(t[0], t[1]);
    d.tets.push_back(t);
    d.tet_regions.push_back(Region::kInteractionSpace);
  }
  expect_refused(d, "shared by more than two tets");
}

TEST(ValidateMapData, UnknownRegions) {
  for (std::uint8_t bad : {0, 3, 255}) {
    MapData d = test::make_test_map();
    d.tet_regions[55] = static_cast<Region>(bad);
    expect_refused(d, "tet 55 has an unknown region");
  }
}

TEST(MeshSha256, DeterministicHexAndSensitive) {
  const geo::TriMesh cube = test::cube();
  const std::string h = mesh_sha256(cube);
  ASSERT_EQ(h.size(), 64u);
  for (char c : h) EXPECT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
  EXPECT_EQ(mesh_sha256(test::cube()), h);

  geo::TriMesh moved = cube;
  moved.positions[3].y() = std::nextafter(moved.positions[3].y(), 2.0);
  EXPECT_NE(mesh_sha256(moved), h);

  geo::TriMesh reordered = cube;
  std::swap(reordered.triangles[0], reordered.triangles[1]);
  EXPECT_NE(mesh_sha256(reordered), h);

  geo::TriMesh rotated = cube;  // same triangle, different starting vertex
  rotated.triangles[0] = {cube.triangles[0][1], cube.triangles[0][2], cube.triangles[0][0]};
  EXPECT_NE(mesh_sha256(rotated), h);

  geo::TriMesh extra = cube;
  extra.positions.push_back(Vec3::Zero());
  EXPECT_NE(mesh_sha256(extra), h);

  EXPECT_NE(mesh_sha256(geo::TriMesh{}), h);
  EXPECT_EQ(mesh_sha256(geo::TriMesh{}), mesh_sha256(geo::TriMesh{}));
}

TEST(MapData, InnerSurfaceAccessors) {
  const MapData d = test::make_test_map();
  const geo::TriMesh i1 = d.inner_source();
  const geo::TriMesh i2 = d.inner_target();
  EXPECT_EQ(i1.positions, d.inner_source_positions);
  EXPECT_EQ(i2.positions, d.inner_target_positions);
  EXPECT_EQ(i1.triangles, d.inner_triangles);
  EXPECT_TRUE(geo::same_connectivity(i1, i2));
}

}  // namespace
}  // namespace hoi::map
