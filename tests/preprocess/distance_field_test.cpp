// The raw object's distance field (preprocess/distance_field.h): exact at grid points, signed by
// the winding number on a closed box, on a box with a hole and with flipped faces, and the
// distance fields a map carries.
#include "preprocess/distance_field.h"

#include <gtest/gtest.h>

#include <random>

#include "core/geometry/closest_point.h"
#include "core/map/map_file.h"
#include "preprocess/build_map.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

// Signed distance to the axis-aligned box [lo, hi] (negative inside).
double box_sdf(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  const Vec3 q = (p - c).cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

void expect_box_field(const geo::TriMesh& mesh, const Vec3& lo, const Vec3& hi, double tolerance) {
  const auto g = make_distance_grid(mesh, {.margin_m = 0.1, .cells_longest = 40});
  ASSERT_TRUE(g.ok()) << g.status().to_string();
  // At the grid points: exact (float precision).
  for (std::size_t s = 0; s < g->values.size(); s += 37) {
    const int nx = g->points.x(), ny = g->points.y();
    const auto sx = static_cast<std::size_t>(nx), sy = static_cast<std::size_t>(ny);
    const std::size_t ix = s % sx, iy = (s / sx) % sy, iz = s / (sx * sy);  // grid indices
    const Vec3 p = g->origin + g->cell_m * Vec3(static_cast<double>(ix), static_cast<double>(iy),
                                                static_cast<double>(iz));
    EXPECT_NEAR(g->values[s], box_sdf(p, lo, hi), tolerance) << p.transpose();
  }
  // Between them, anywhere in the grid: within half a cell.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::AlignedBox3d box = g->box();
  for (int i = 0; i < 300; ++i) {
    const Vec3 p = box.min() + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(box.sizes());
    EXPECT_NEAR(g->value(p), box_sdf(p, lo, hi), 0.5 * g->cell_m) << p.transpose();
  }
}

TEST(DistanceField, ExactOnAClosedBox) {
  const Vec3 lo(-0.2, 0.0, -0.1), hi(0.2, 0.45, 0.1);
  expect_box_field(test::subdivided_box(lo, hi, 3), lo, hi, 1e-6);
}

TEST(DistanceField, SignedByTheWindingNumberOnABoxWithAHoleAndFlippedFaces) {
  const Vec3 lo(-0.2, 0.0, -0.1), hi(0.2, 0.45, 0.1);
  geo::TriMesh m = test::subdivided_box(lo, hi, 6);
  // A hole: drop the two triangles nearest the top's centre; flip a tenth of the rest.
  std::vector<std::pair<double, std::size_t>> by_distance;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    Vec3 c = Vec3::Zero();
    for (int v : m.triangles[f]) c += m.positions[static_cast<std::size_t>(v)] / 3.0;
    by_distance.emplace_back((c - Vec3(0, 0.45, 0)).norm(), f);
  }
  std::sort(by_distance.begin(), by_distance.end());
  std::vector<bool> drop(m.triangles.size(), false);
  drop[by_distance[0].second] = drop[by_distance[1].second] = true;
  geo::TriMesh holed;
  holed.positions = m.positions;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    if (drop[f]) continue;
    auto t = m.triangles[f];
    if (f % 10 == 3) std::swap(t[1], t[2]);
    holed.triangles.push_back(t);
  }
  // Distances are to the remaining triangles: compare signs away from the hole only.
  const auto g = make_distance_grid(holed, {.margin_m = 0.1, .cells_longest = 40});
  ASSERT_TRUE(g.ok());
  int checked = 0;
  for (const Vec3& p : {Vec3(0, 0.2, 0), Vec3(0.1, 0.1, 0.05), Vec3(-0.15, 0.3, -0.05)}) {
    EXPECT_LT(g->value(p), 0.0) << p.transpose();
    ++checked;
  }
  for (const Vec3& p : {Vec3(0, 0.6, 0), Vec3(0.3, 0.1, 0), Vec3(0, -0.05, 0.2)}) {
    EXPECT_GT(g->value(p), 0.0) << p.transpose();
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

TEST(DistanceField, BadInputIsRefused) {
  EXPECT_FALSE(make_distance_grid(geo::TriMesh{}).ok());
  geo::TriMesh flat;
  flat.positions = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  flat.triangles = {{0, 1, 2}};
  EXPECT_FALSE(make_distance_grid(flat).ok());
  EXPECT_FALSE(
      make_distance_grid(test::box_mesh(Vec3::Zero(), Vec3::Ones()), {.cells_longest = 1}).ok());
  EXPECT_FALSE(make_distance_grid(test::box_mesh(Vec3::Zero(), Vec3::Ones()),
                                  {.min_cell_m = 0.1, .max_cell_m = 0.01})
                   .ok());
}

TEST(DistanceField, AMapCarriesTheRawObjectsFieldsThroughItsFile) {
  const Vec3 lo(-0.2, 0.0, -0.2), hi(0.2, 0.45, 0.2);
  const geo::TriMesh a = test::subdivided_box(lo, hi, 2);
  const geo::TriMesh b = test::subdivided_box(lo, Vec3(0.2, 0.55, 0.2), 2);
  // The "raw" target stands 2 cm higher than the surface the map is built on.
  geo::TriMesh raw_b = b;
  for (Vec3& p : raw_b.positions) p.y() += 0.02;
  BuildMapOptions opt;
  opt.space.floor_mode = true;
  opt.raw_target = &raw_b;
  const auto d = build_map(a, b, opt);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  ASSERT_FALSE(d->source_field.empty());
  ASSERT_FALSE(d->target_field.empty());
  EXPECT_NEAR(d->source_field.value(Vec3(0, 0.5, 0)), 0.05, 1e-3);
  EXPECT_NEAR(d->target_field.value(Vec3(0, 0.62, 0)), 0.05, 1e-3);  // raw top at 0.57
  const auto back = map::decode_map(map::encode_map(*d));
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->target_field.values, d->target_field.values);
  EXPECT_EQ(back->target_field.points, d->target_field.points);
  EXPECT_EQ(back->source_field.origin, d->source_field.origin);
  // Without fields (distance_fields = false) the map stays valid and smaller.
  opt.distance_fields = false;
  const auto bare = build_map(a, b, opt);
  ASSERT_TRUE(bare.ok());
  EXPECT_TRUE(bare->target_field.empty());
  EXPECT_LT(map::encode_map(*bare).size(), map::encode_map(*d).size());
}

}  // namespace
}  // namespace hoi::pre
