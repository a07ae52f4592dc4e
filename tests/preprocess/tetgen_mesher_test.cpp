#include "preprocess/tetgen_mesher.h"

#include <gtest/gtest.h>

#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

Plc cube_plc() {
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  Plc plc;
  plc.points = box.positions;
  for (const auto& t : box.triangles) plc.facets.push_back({{t[0], t[1], t[2]}});
  return plc;
}

TEST(Tetgen, MeshesACubeWithPositiveTetsAndKeepsInputPoints) {
  // Without Y so that refinement may split boundary faces (with Y, a cube has no interior
  // place for a Steiner point that does not encroach upon a boundary face).
  auto r = tetrahedralize(cube_plc(), {.max_volume_m3 = 0.01, .preserve_boundary = false});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  double volume = 0.0;
  for (std::size_t t = 0; t < r->mesh.tets.size(); ++t) {
    const double v = geo::signed_tet_volume(r->mesh, t);
    EXPECT_GT(v, 0.0);
    volume += v;
  }
  EXPECT_NEAR(volume, 1.0, 1e-12);
  EXPECT_GT(r->mesh.tets.size(), 100u);
  EXPECT_EQ(r->mesh.positions[7], Vec3(1, 1, 1));
  EXPECT_EQ(r->switches.find('Y'), std::string::npos);
  auto kept = tetrahedralize(cube_plc(), {});
  ASSERT_TRUE(kept.ok());
  EXPECT_NE(kept->switches.find('Y'), std::string::npos);
  EXPECT_EQ(kept->mesh.positions.size(), 8u);  // Y: no Steiner point on the boundary
}

TEST(Tetgen, FacetWithSegmentsAndIsolatedPoints) {
  // A square facet carrying an inner segment and a point: both must be in its triangulation.
  Plc plc = cube_plc();
  plc.points.emplace_back(0.3, 0.3, 0.0);
  plc.points.emplace_back(0.7, 0.6, 0.0);
  plc.points.emplace_back(0.5, 0.8, 0.0);
  // Replace the z = 0 face by one facet: the square, a segment and a point.
  plc.facets.erase(plc.facets.begin(), plc.facets.begin() + 2);
  plc.facets.push_back({{0, 1, 3, 2}, {8, 9}, {10}});
  auto r = tetrahedralize(plc, {});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  bool has_segment = false;
  bool has_point = false;
  for (const auto& t : r->mesh.tets) {
    int a = 0;
    for (int v : t) {
      a += (v == 8 || v == 9) ? 1 : 0;
      has_point |= v == 10;
    }
    has_segment |= a == 2;
  }
  EXPECT_TRUE(has_segment);
  EXPECT_TRUE(has_point);
}

TEST(Tetgen, BadInputIsAnError) {
  EXPECT_FALSE(tetrahedralize({}, {}).ok());
  Plc plc = cube_plc();
  plc.facets[0][0][0] = 99;
  EXPECT_FALSE(tetrahedralize(plc, {}).ok());
  EXPECT_FALSE(tetrahedralize(cube_plc(), {.radius_edge_ratio = 0.5}).ok());
}

}  // namespace
}  // namespace hoi::pre
