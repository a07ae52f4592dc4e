#include "preprocess/offset_surface.h"

#include <numbers>

#include <gtest/gtest.h>

#include "core/geometry/closest_point.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

// A chair of separate, intersecting boxes (seat, four legs, back), as downloads often are;
// `n` subdivides each box face.
geo::TriMesh box_chair(int n) {
  geo::TriMesh chair;
  auto add = [&](const Vec3& lo, const Vec3& hi) {
    const geo::TriMesh b = n > 1 ? test::subdivided_box(lo, hi, n) : test::box_mesh(lo, hi);
    const auto off = static_cast<std::int32_t>(chair.positions.size());
    chair.positions.insert(chair.positions.end(), b.positions.begin(), b.positions.end());
    for (auto t : b.triangles) chair.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  };
  add(Vec3(-0.22, 0.40, -0.2), Vec3(0.22, 0.45, 0.2));
  for (double x : {-0.2, 0.16}) {
    for (double z : {-0.18, 0.14}) add(Vec3(x, 0.0, z), Vec3(x + 0.04, 0.42, z + 0.04));
  }
  add(Vec3(-0.22, 0.43, -0.2), Vec3(0.22, 0.9, -0.16));
  return chair;
}

void expect_genus0_near(const geo::TriMesh& out, const geo::TriMesh& raw, double max_offset) {
  EXPECT_TRUE(geo::check_closed_oriented_manifold(out).ok()) << geo::check_closed_oriented_manifold(out).to_string();
  EXPECT_EQ(geo::euler_characteristic(out), 2);
  std::vector<int> comp;
  EXPECT_EQ(triangle_components(out, &comp), 1);
  EXPECT_GT(geo::signed_volume(out), 0.0);
  // Every output vertex lies within the offset (plus a voxel of discretisation) of the raw
  // surface.
  const geo::TriangleTree tree(raw);
  double worst = 0;
  for (const Vec3& p : out.positions) worst = std::max(worst, tree.closest(p).distance);
  EXPECT_LT(worst, max_offset);
}

TEST(OffsetSurface, BoxWithAMissingFaceAndADuplicatedFlippedFace) {
  geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(0.4, 0.3, 0.2));
  box.triangles.erase(box.triangles.begin());  // a hole
  auto dup = box.triangles[3];
  std::swap(dup[1], dup[2]);
  box.triangles.push_back(dup);  // duplicated, flipped
  OffsetSummary s;
  auto out = genus0_offset_surface(box, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0_near(*out, box, s.offset_m + 2 * s.voxel_m);
  EXPECT_EQ(s.attempts, 1);
}

TEST(OffsetSurface, ChairOfIntersectingSeparateBoxes) {
  const geo::TriMesh chair = box_chair(1);
  OffsetSummary s;
  auto out = genus0_offset_surface(chair, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0_near(*out, chair, s.offset_m + 2 * s.voxel_m);
}

TEST(OffsetSurface, TorusHoleIsClosedByGrowingTheOffset) {
  geo::TriMesh torus;
  const int nu = 32, nv = 16;
  const double big = 0.3, small = 0.08;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
      torus.positions.emplace_back((big + small * std::cos(v)) * std::cos(u), small * std::sin(v),
                                   (big + small * std::cos(v)) * std::sin(u));
    }
  }
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      torus.triangles.push_back({a, c, b});
      torus.triangles.push_back({a, d, c});
    }
  }
  ASSERT_EQ(geo::euler_characteristic(torus), 0);
  OffsetSummary s;
  auto out = genus0_offset_surface(torus, {.resolution = 48, .max_attempts = 14}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  EXPECT_GT(s.attempts, 1);
  // The hole has radius big - small = 0.22: the offset must reach about that.
  EXPECT_GT(s.offset_m, 0.15);
  EXPECT_EQ(geo::euler_characteristic(*out), 2);
}

TEST(OffsetSurface, StrayFarTriangleIsDropped) {
  geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(0.3, 0.3, 0.3));
  const auto base = static_cast<std::int32_t>(box.positions.size());
  box.positions.emplace_back(1.0, 1.0, 1.0);
  box.positions.emplace_back(1.02, 1.0, 1.0);
  box.positions.emplace_back(1.0, 1.02, 1.0);
  box.triangles.push_back({base, base + 1, base + 2});
  OffsetSummary s;
  auto out = genus0_offset_surface(box, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  EXPECT_GE(s.dropped_components, 1);
  EXPECT_LT(geo::bounding_box(*out).max().x(), 0.5);
  EXPECT_EQ(geo::euler_characteristic(*out), 2);
}

TEST(OffsetSurface, BadInput) {
  EXPECT_FALSE(genus0_offset_surface({}).ok());
  geo::TriMesh nan = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  nan.positions[0].x() = std::nan("");
  EXPECT_FALSE(genus0_offset_surface(nan).ok());
  EXPECT_FALSE(genus0_offset_surface(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)), {.resolution = 2}).ok());
}

}  // namespace
}  // namespace hoi::pre

#include "preprocess/decimate.h"

namespace hoi::pre {
namespace {

TEST(Decimate, KeepsAClosedGenus0SurfaceCloseToTheOriginal) {
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(0.4, 0.3, 0.2));
  auto dense = genus0_offset_surface(box, {.resolution = 48});
  ASSERT_TRUE(dense.ok());
  ASSERT_GT(dense->num_vertices(), 3000u);
  DecimateSummary s;
  auto small = decimate(*dense, 500, &s);
  ASSERT_TRUE(small.ok()) << small.status().to_string();
  EXPECT_LE(small->num_vertices(), 520u);
  EXPECT_EQ(s.vertices_before, static_cast<int>(dense->num_vertices()));
  EXPECT_TRUE(geo::check_closed_oriented_manifold(*small).ok());
  EXPECT_EQ(geo::euler_characteristic(*small), 2);
  EXPECT_NEAR(geo::signed_volume(*small), geo::signed_volume(*dense), 0.05 * geo::signed_volume(*dense));
  const geo::TriangleTree tree(*dense);
  double worst = 0;
  for (const Vec3& p : small->positions) worst = std::max(worst, tree.closest(p).distance);
  EXPECT_LT(worst, 0.01);
  // Already small enough: unchanged.
  auto same = decimate(*small, 10000);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->triangles, small->triangles);
  geo::TriMesh open = *small;
  open.triangles.pop_back();
  EXPECT_FALSE(decimate(open, 100).ok());
}

}  // namespace
}  // namespace hoi::pre

#include "core/geometry/self_intersection.h"
#include "preprocess/shrink_wrap.h"

namespace hoi::pre {
namespace {

TEST(ShrinkWrap, ShrinksTheOffsetSurfaceBackOntoTheRawMesh) {
  // A holey chair of separate, intersecting boxes: offset, decimate, shrink.
  geo::TriMesh chair = box_chair(3);
  chair.triangles.erase(chair.triangles.begin(), chair.triangles.begin() + 4);  // holes
  auto offset = genus0_offset_surface(chair, {.resolution = 48});
  ASSERT_TRUE(offset.ok()) << offset.status().to_string();
  // Kept small (800 vertices, 60 steps) so the test also runs in minutes under the dev
  // preset's ASan -O0 build.
  auto dec = decimate(*offset, 800);
  ASSERT_TRUE(dec.ok()) << dec.status().to_string();
  ShrinkSummary s;
  auto out = shrink_wrap(*dec, chair, {.max_steps = 60}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  std::printf("shrink: mean offset %.4f -> %.4f m (max %.4f m) in %d steps, %.2f s\n", s.initial_mean_offset_m,
              s.mean_offset_m, s.max_offset_m, s.steps, s.seconds);
  EXPECT_LT(s.mean_offset_m, 0.75 * s.initial_mean_offset_m);
  EXPECT_LE(s.max_offset_m, s.initial_max_offset_m + 1e-9);  // nothing is dragged away
  EXPECT_EQ(out->triangles, dec->triangles);  // vertices move, connectivity stays
  EXPECT_TRUE(geo::check_closed_oriented_manifold(*out).ok());
  EXPECT_EQ(geo::euler_characteristic(*out), 2);
  EXPECT_TRUE(geo::find_self_intersections(*out).empty());
  EXPECT_GT(geo::signed_volume(*out), 0.0);
}

}  // namespace
}  // namespace hoi::pre
