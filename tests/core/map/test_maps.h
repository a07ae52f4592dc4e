#pragma once
/// \file
/// A small hand-built MapData for the map tests: M1 is the 3x3x3 Kuhn grid of unit cells
/// (162 positive tets), M2 = A * M1 + b for a given affine map, the centre cell is the
/// object interior, and the first five vertices stand in for the inner surface.

#include <gtest/gtest.h>

#include "core/map/map_data.h"
#include "tests/core/test_meshes.h"

namespace hoi::test {

/// A general affine map with positive determinant (shear included).
inline Mat3 general_affine() {
  Mat3 a;
  // clang-format off
  a << 1.2, 0.1, -0.2,
       0.05, 0.9, 0.1,
       0.0, -0.15, 1.1;
  // clang-format on
  return a;
}
inline Vec3 general_shift() { return {0.3, -0.2, 0.5}; }

/// An affine map that keeps the floor y = 0 in place: a turn about +Y and an axis scale.
inline Mat3 floor_preserving_affine() {
  return Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix() *
         Eigen::Vector3d(1.2, 0.8, 0.9).asDiagonal();
}
inline Vec3 floor_preserving_shift() { return {0.25, 0.0, -0.1}; }

/// Whether grid tet `tet` lies in the centre cell (cell 13 of 27, six tets per cell).
inline bool is_centre_tet(std::size_t tet) { return tet / 6 == 13; }

/// The grid spans [-1.5, 1.5]^3 (or [-1.5, 1.5] x [0, 3] x [-1.5, 1.5] in floor mode); the
/// ball E is centred at the origin with radius `radius_m`.
inline map::MapData make_test_map(const Mat3& a, const Vec3& b, bool floor_mode = false,
                                  double radius_m = 10.0) {
  const Vec3 lo = floor_mode ? Vec3(-1.5, 0.0, -1.5) : Vec3::Constant(-1.5);
  const geo::TetMesh grid = kuhn_grid(3, 3, 3, lo, 1.0);
  map::MapData d;
  d.generator = "hoi core tests 0.1";
  d.source_name = "source.obj";
  d.target_name = "target.obj";
  d.source_positions = grid.positions;
  for (const Vec3& p : grid.positions) d.target_positions.push_back(a * p + b);
  d.tets = grid.tets;
  for (std::size_t t = 0; t < d.tets.size(); ++t) {
    d.tet_regions.push_back(is_centre_tet(t) ? map::Region::kInterior
                                             : map::Region::kInteractionSpace);
  }
  constexpr std::size_t kInner = 5;
  d.inner_source_positions.assign(d.source_positions.begin(), d.source_positions.begin() + kInner);
  d.inner_target_positions.assign(d.target_positions.begin(), d.target_positions.begin() + kInner);
  d.inner_triangles = {{0, 1, 4}, {1, 2, 4}};
  for (std::size_t v = 0; v < d.source_positions.size(); ++v) {
    const Vec3& p = d.source_positions[v];
    std::uint8_t flags = 0;
    if (v < kInner) flags |= map::kVertexInner;
    if ((p - lo).cwiseAbs().minCoeff() == 0.0 ||
        (p - lo - Vec3::Constant(3.0)).cwiseAbs().minCoeff() == 0.0) {
      flags |= map::kVertexOuter;
    }
    if (floor_mode && p.y() == 0.0) flags |= map::kVertexFloor;
    d.vertex_flags.push_back(flags);
  }
  d.source_mesh_sha256 = map::mesh_sha256(d.inner_source());
  d.target_mesh_sha256 = map::mesh_sha256(d.inner_target());
  d.build.floor_mode = floor_mode;
  d.build.center = Vec3::Zero();
  d.build.outer_radius_m = radius_m;
  d.build.max_tet_volume_m3 = 0.5;
  d.build.radius_edge_ratio = 1.5;
  d.build.outer_edge_m = 0.25;
  d.build.tetgen_switches = "pq1.5a0.5YQ";
  d.stats.vertices = static_cast<std::uint32_t>(d.source_positions.size());
  d.stats.tets = static_cast<std::uint32_t>(d.tets.size());
  d.stats.inner_vertices = kInner;
  d.stats.inner_triangles = 2;
  d.stats.interior_tets = 6;
  d.stats.floor_vertices = floor_mode ? 16 : 0;
  d.stats.outer_vertices = 56;
  d.stats.inverted_tets_before = 3;
  d.stats.inverted_tets_after = 0;
  d.stats.min_jacobian_det_before = -0.125;
  d.stats.min_jacobian_det = 0.0625;
  d.stats.untangle_iterations = 17;
  d.stats.untangle_free_vertices = 12;
  d.stats.timings = {1.5, 0.25, 0.125, 2.0};
  return d;
}

inline map::MapData make_test_map() { return make_test_map(general_affine(), general_shift()); }

/// Every field equal (doubles exactly: the file stores them bit for bit).
inline void expect_map_data_eq(const map::MapData& a, const map::MapData& b) {
  EXPECT_EQ(a.generator, b.generator);
  EXPECT_EQ(a.source_name, b.source_name);
  EXPECT_EQ(a.target_name, b.target_name);
  EXPECT_EQ(a.source_mesh_sha256, b.source_mesh_sha256);
  EXPECT_EQ(a.target_mesh_sha256, b.target_mesh_sha256);
  EXPECT_EQ(a.build.floor_mode, b.build.floor_mode);
  EXPECT_EQ(a.build.center, b.build.center);
  EXPECT_EQ(a.build.outer_radius_m, b.build.outer_radius_m);
  EXPECT_EQ(a.build.max_tet_volume_m3, b.build.max_tet_volume_m3);
  EXPECT_EQ(a.build.radius_edge_ratio, b.build.radius_edge_ratio);
  EXPECT_EQ(a.build.outer_edge_m, b.build.outer_edge_m);
  EXPECT_EQ(a.build.tetgen_switches, b.build.tetgen_switches);
  EXPECT_EQ(a.inner_source_positions, b.inner_source_positions);
  EXPECT_EQ(a.inner_target_positions, b.inner_target_positions);
  EXPECT_EQ(a.inner_triangles, b.inner_triangles);
  EXPECT_EQ(a.source_positions, b.source_positions);
  EXPECT_EQ(a.target_positions, b.target_positions);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.tet_regions, b.tet_regions);
  EXPECT_EQ(a.vertex_flags, b.vertex_flags);
  const map::MapStats& s = a.stats;
  const map::MapStats& t = b.stats;
  EXPECT_EQ(s.vertices, t.vertices);
  EXPECT_EQ(s.tets, t.tets);
  EXPECT_EQ(s.inner_vertices, t.inner_vertices);
  EXPECT_EQ(s.inner_triangles, t.inner_triangles);
  EXPECT_EQ(s.interior_tets, t.interior_tets);
  EXPECT_EQ(s.floor_vertices, t.floor_vertices);
  EXPECT_EQ(s.outer_vertices, t.outer_vertices);
  EXPECT_EQ(s.inverted_tets_before, t.inverted_tets_before);
  EXPECT_EQ(s.inverted_tets_after, t.inverted_tets_after);
  EXPECT_EQ(s.min_jacobian_det_before, t.min_jacobian_det_before);
  EXPECT_EQ(s.min_jacobian_det, t.min_jacobian_det);
  EXPECT_EQ(s.untangle_iterations, t.untangle_iterations);
  EXPECT_EQ(s.untangle_free_vertices, t.untangle_free_vertices);
  EXPECT_EQ(s.timings.tetgen_s, t.timings.tetgen_s);
  EXPECT_EQ(s.timings.solve_s, t.timings.solve_s);
  EXPECT_EQ(s.timings.untangle_s, t.timings.untangle_s);
  EXPECT_EQ(s.timings.total_s, t.timings.total_s);
}

}  // namespace hoi::test
