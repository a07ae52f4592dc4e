#include "preprocess/clean.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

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

}  // namespace
}  // namespace hoi::pre

#include "core/geometry/self_intersection.h"
#include "preprocess/decimate.h"

namespace hoi::pre {
namespace {

TEST(Decimate, KeepsAClosedGenus0SurfaceCloseToTheOriginal) {
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(0.4, 0.3, 0.2));
  auto dense = genus0_surface(box, {.cells = 48});
  ASSERT_TRUE(dense.ok());
  ASSERT_GT(dense->num_vertices(), 3000u);
  DecimateSummary s;
  auto small = decimate(*dense, 500, &s, 0.002);
  ASSERT_TRUE(small.ok()) << small.status().to_string();
  EXPECT_LE(small->num_vertices(), 2000u);  // the error bound stops it above the target
  EXPECT_EQ(s.vertices_before, static_cast<int>(dense->num_vertices()));
  EXPECT_TRUE(geo::check_closed_oriented_manifold(*small).ok());
  EXPECT_EQ(geo::euler_characteristic(*small), 2);
  EXPECT_NEAR(geo::signed_volume(*small), geo::signed_volume(*dense),
              0.05 * geo::signed_volume(*dense));
  const geo::TriangleTree tree(*dense);
  double worst = 0;
  for (const Vec3& p : small->positions) worst = std::max(worst, tree.closest(p).distance);
  EXPECT_LT(worst, 0.005);
  // Already small enough: unchanged.
  auto same = decimate(*small, 10000);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->triangles, small->triangles);
  geo::TriMesh open = *small;
  open.triangles.pop_back();
  EXPECT_FALSE(decimate(open, 100).ok());
}

// A lens: a UV sphere of radius r flattened to `half_thickness`, its two sheets jittered
// across each other's direction by up to `jitter` of their local half-distance (never
// crossing), finely triangulated (nu x nv), closed and genus 0.
geo::TriMesh jittered_lens(double r, double half_thickness, double jitter, unsigned seed) {
  constexpr int kNu = 160, kNv = 80;
  geo::TriMesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  m.positions.emplace_back(0, half_thickness, 0);
  for (int i = 1; i < kNv; ++i) {
    const double th = std::numbers::pi * i / kNv;
    for (int j = 0; j < kNu; ++j) {
      const double ph = 2 * std::numbers::pi * j / kNu;
      const double c = std::cos(th);
      m.positions.emplace_back(r * std::sin(th) * std::cos(ph),
                               (c + u(rng) * std::abs(c)) * half_thickness,
                               r * std::sin(th) * std::sin(ph));
    }
  }
  m.positions.emplace_back(0, -half_thickness, 0);
  const auto south = static_cast<std::int32_t>(m.positions.size() - 1);
  auto id = [&](int i, int j) { return static_cast<std::int32_t>(1 + (i - 1) * kNu + j % kNu); };
  for (int j = 0; j < kNu; ++j) m.triangles.push_back({0, id(1, j + 1), id(1, j)});
  for (int i = 1; i < kNv - 1; ++i) {
    for (int j = 0; j < kNu; ++j) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      m.triangles.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
  }
  for (int j = 0; j < kNu; ++j) m.triangles.push_back({south, id(kNv - 1, j), id(kNv - 1, j + 1)});
  return m;
}

TEST(Decimate, NeverCoarsensTwoNearbySheetsIntoEachOther) {
  // Two sheets of one surface millimetres apart: OpenMesh's decimater judges each collapse by
  // its own neighbourhood, so coarse triangles of one sheet can pass through the other.
  // decimate() repairs that (an intermediate decimation, vertices locked around crossings).
  const geo::TriMesh lens = jittered_lens(0.2, 0.004, 0.4, 7);
  ASSERT_TRUE(geo::check_closed_oriented_manifold(lens).ok());
  ASSERT_TRUE(geo::find_self_intersections(lens, {.max_reported = 1}).empty());
  int repaired = 0;
  for (int target : {50, 100, 200, 400}) {
    DecimateSummary s;
    auto out = decimate(lens, target, &s);
    ASSERT_TRUE(out.ok()) << target << ": " << out.status().to_string();
    std::printf("target %d: %d -> %zu vertices, %d rounds, %d locked\n", target, s.vertices_before,
                out->num_vertices(), s.rounds, s.locked_vertices);
    EXPECT_TRUE(geo::find_self_intersections(*out, {.max_reported = 1}).empty()) << target;
    EXPECT_TRUE(geo::check_closed_oriented_manifold(*out).ok());
    EXPECT_EQ(geo::euler_characteristic(*out), 2);
    EXPECT_EQ(s.crossing_pairs, 0);
    EXPECT_LE(std::abs(static_cast<int>(out->num_vertices()) - target), target / 10 + 4);
    repaired += s.rounds > 1 ? 1 : 0;
  }
  // The case the repair is for occurs here: some plain decimation crossed itself.
  EXPECT_GT(repaired, 0);
}

}  // namespace
}  // namespace hoi::pre

#include "core/geometry/self_intersection.h"
#include "preprocess/shrink_wrap.h"

namespace hoi::pre {
namespace {

TEST(ShrinkWrap, ShrinksTheGenus0SurfaceBackOntoTheRawMesh) {
  // A holey chair of separate, intersecting boxes: genus-0 surface, decimate, shrink.
  geo::TriMesh chair = box_chair(3);
  chair.triangles.erase(chair.triangles.begin(), chair.triangles.begin() + 4);  // holes
  auto surface = genus0_surface(chair, {.cells = 48});
  ASSERT_TRUE(surface.ok()) << surface.status().to_string();
  // Kept small (800 vertices, 60 steps) so the test also runs in minutes under the dev
  // preset's ASan -O0 build.
  auto dec = decimate(*surface, 800);
  ASSERT_TRUE(dec.ok()) << dec.status().to_string();
  ShrinkSummary s;
  auto out = shrink_wrap(*dec, chair, {.max_steps = 60}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  std::printf("shrink: mean offset %.4f -> %.4f m (max %.4f m) in %d steps, %.2f s\n",
              s.initial_mean_offset_m, s.mean_offset_m, s.max_offset_m, s.steps, s.seconds);
  EXPECT_LT(s.mean_offset_m, 0.75 * s.initial_mean_offset_m);
  EXPECT_LE(s.max_offset_m, s.initial_max_offset_m + 1e-9);  // nothing is dragged away
  EXPECT_EQ(out->triangles, dec->triangles);                 // vertices move, connectivity stays
  EXPECT_TRUE(geo::check_closed_oriented_manifold(*out).ok());
  EXPECT_EQ(geo::euler_characteristic(*out), 2);
  EXPECT_TRUE(geo::find_self_intersections(*out).empty());
  EXPECT_GT(geo::signed_volume(*out), 0.0);
}

}  // namespace
}  // namespace hoi::pre

namespace hoi::pre {
namespace {

// The cleanup's own criteria, judged against the raw mesh: 95% of raw surface points within
// 1 cm of the cleaned surface, and no axis more than 2 cm larger than the raw object's.
void expect_faithful(const geo::TriMesh& raw, const char* what) {
  CleanSummary s;
  auto out = clean_mesh(raw, {}, &s);
  ASSERT_TRUE(out.ok()) << what << ": " << out.status().to_string();
  EXPECT_TRUE(geo::check_closed_oriented_manifold(*out).ok()) << what;
  EXPECT_EQ(geo::euler_characteristic(*out), 2) << what;
  const SurfaceDeviation& d = s.deviation;
  std::printf(
      "%s: voxel %.4f m, raw->clean p95 %.4f m, clean->raw p95 %.4f m, growth %.3f %.3f %.3f m, "
      "cut %.4f m2, filled %.4f m2, %.2f s\n",
      what, s.surface.voxel_m, d.raw_to_surface.p95_m, d.surface_to_raw.p95_m,
      d.extent_growth_m.x(), d.extent_growth_m.y(), d.extent_growth_m.z(), s.surface.cut_area_m2,
      s.surface.filled_area_m2, s.seconds);
  EXPECT_LE(d.raw_to_surface.p95_m, 0.01) << what;
  for (int a = 0; a < 3; ++a) EXPECT_LE(d.extent_growth_m[a], 0.02) << what << " axis " << a;
}

TEST(CleanMesh, ChairOfBoxesStaysWithinACentimetre) { expect_faithful(box_chair(1), "box chair"); }

TEST(CleanMesh, TemplateChairStaysWithinACentimetre) {
  expect_faithful(test::chair({}), "template chair");
}

}  // namespace
}  // namespace hoi::pre
