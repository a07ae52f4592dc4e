#include "core/map/spatial_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

#include "core/map/map_file.h"
#include "tests/core/allocation_counter.h"
#include "tests/core/known_bug.h"
#include "tests/core/map/test_maps.h"

namespace hoi::map {
namespace {

using ::testing::HasSubstr;

using test::AllocationCounter;

std::shared_ptr<const SpatialMap> make_map(const MapData& d) {
  Result<std::shared_ptr<const SpatialMap>> m = SpatialMap::create(d);
  EXPECT_TRUE(m.ok()) << m.status().to_string();
  return m.ok() ? *m : nullptr;
}

// Which cell of the 3x3x3 grid on [-1.5, 1.5]^3 a point is in, or -1 near a cell boundary.
int cell_of(const Vec3& p, const Vec3& lo) {
  const Vec3 q = p - lo;
  int cell[3];
  for (int a = 0; a < 3; ++a) {
    const double f = q[a] - std::floor(q[a]);
    if (f < 1e-9 || f > 1 - 1e-9) return -1;
    cell[a] = static_cast<int>(std::floor(q[a]));
  }
  return cell[0] + 3 * (cell[1] + 3 * cell[2]);
}

TEST(SpatialMap, CreateValidatesTheData) {
  MapData d = test::make_test_map();
  std::swap(d.tets[3][0], d.tets[3][1]);
  const auto r = SpatialMap::create(d);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("tet 3"));
  EXPECT_FALSE(SpatialMap::create(MapData{}).ok());
}

TEST(SpatialMap, Accessors) {
  const MapData d = test::make_test_map(test::general_affine(), test::general_shift(), true, 4.0);
  const auto m = make_map(d);
  ASSERT_NE(m, nullptr);
  EXPECT_TRUE(m->floor_mode());
  EXPECT_EQ(m->center(), Vec3::Zero());
  EXPECT_EQ(m->outer_radius_m(), 4.0);
  test::expect_map_data_eq(m->data(), d);
}

// With M2 = A M1 + b the barycentric map is exactly that affine map inside the mesh.
TEST(SpatialMap, AffineMapIsReproducedInside) {
  const Mat3 a = test::general_affine();
  const Vec3 b = test::general_shift();
  const auto m = make_map(test::make_test_map(a, b));
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> inside(-1.5, 1.5);
  std::int32_t hint = -1;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(inside(rng), inside(rng), inside(rng));
    const MappedPoint no_hint = m->map_point(p);
    EXPECT_LT((no_hint.p_in_target - (a * p + b)).norm(), 1e-12) << p.transpose();
    const MappedPoint with_hint = m->map_point(p, &hint);
    EXPECT_LT((with_hint.p_in_target - (a * p + b)).norm(), 1e-12);
    ASSERT_GE(hint, 0);
    ASSERT_LT(hint, 162);
    // The hint is now a tet that contains p.
    const geo::TetLocator locator(geo::TetMesh{m->data().source_positions, m->data().tets});
    EXPECT_GE(locator.barycentric(hint, p).minCoeff(), -1e-10);
    // Region: the centre cell is the object's interior.
    const int cell = cell_of(p, Vec3::Constant(-1.5));
    if (cell >= 0) {
      const Region expected = cell == 13 ? Region::kInterior : Region::kInteractionSpace;
      EXPECT_EQ(no_hint.region, expected);
      EXPECT_EQ(with_hint.region, expected);
    }
  }
}

TEST(SpatialMap, StaleAndBogusHintsAreHarmless) {
  const Mat3 a = test::general_affine();
  const Vec3 b = test::general_shift();
  const auto m = make_map(test::make_test_map(a, b));
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(62);
  std::uniform_real_distribution<double> inside(-1.5, 1.5);
  for (std::int32_t bogus : {-1, -100, 161, 162, 1 << 30}) {
    for (int i = 0; i < 50; ++i) {
      const Vec3 p(inside(rng), inside(rng), inside(rng));
      std::int32_t hint = bogus;
      const MappedPoint r = m->map_point(p, &hint);
      EXPECT_LT((r.p_in_target - (a * p + b)).norm(), 1e-12);
      EXPECT_GE(hint, 0);
      EXPECT_LT(hint, 162);
    }
  }
}

TEST(SpatialMap, IdentityOutsideTheBallAndOutsideTheMesh) {
  const auto m =
      make_map(test::make_test_map(test::general_affine(), test::general_shift(), false, 4.0));
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(63);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> radius(0.0, 12.0);
  int outside_ball = 0, between = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p = Vec3(n(rng), n(rng), n(rng)).normalized() * radius(rng);
    if (p.cwiseAbs().maxCoeff() <= 1.5 + 1e-9) continue;  // in the mesh
    std::int32_t hint = 77;
    const MappedPoint r = m->map_point(p, &hint);
    EXPECT_EQ(r.p_in_target, p);  // exactly
    EXPECT_EQ(r.region, Region::kOutside);
    EXPECT_EQ(hint, 77);  // a miss leaves the hint alone
    (p.norm() >= 4.0 ? outside_ball : between) += 1;
  }
  EXPECT_GT(outside_ball, 500);
  EXPECT_GT(between, 100);
  // On the sphere itself: outside (the ball is open).
  const MappedPoint on = m->map_point(Vec3(4.0, 0.0, 0.0));
  EXPECT_EQ(on.region, Region::kOutside);
  EXPECT_EQ(on.p_in_target, Vec3(4.0, 0.0, 0.0));
}

TEST(SpatialMap, BallSmallerThanTheMeshCutsItOff) {
  // Corners of the mesh beyond E map by identity even though a tet contains them.
  const auto m =
      make_map(test::make_test_map(test::general_affine(), test::general_shift(), false, 2.0));
  ASSERT_NE(m, nullptr);
  const Vec3 corner(1.4, 1.4, 1.4);  // |corner| = 2.42 > 2
  const MappedPoint r = m->map_point(corner);
  EXPECT_EQ(r.region, Region::kOutside);
  EXPECT_EQ(r.p_in_target, corner);
  const Vec3 near(0.5, 0.5, 0.5);
  EXPECT_LT(
      (m->map_point(near).p_in_target - (test::general_affine() * near + test::general_shift()))
          .norm(),
      1e-12);
}

TEST(SpatialMap, BatchEqualsSinglePoints) {
  const auto m = make_map(test::make_test_map());
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(64);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  constexpr std::size_t kJoints = 64;
  std::vector<Vec3> points(kJoints);
  std::vector<Vec3> mapped(kJoints);
  std::vector<Region> regions(kJoints);
  std::vector<std::int32_t> hints(kJoints, -1);
  std::vector<std::int32_t> single_hints(kJoints, -1);
  for (int frame = 0; frame < 20; ++frame) {
    for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng));
    m->map_points(points, mapped, regions, hints);
    for (std::size_t j = 0; j < kJoints; ++j) {
      const MappedPoint single = m->map_point(points[j], &single_hints[j]);
      EXPECT_EQ(mapped[j], single.p_in_target);
      EXPECT_EQ(regions[j], single.region);
      EXPECT_EQ(hints[j], single_hints[j]);
    }
  }
  // Some joints landed inside, so hints were set.
  int set = 0;
  for (std::int32_t h : hints) set += h >= 0 ? 1 : 0;
  EXPECT_GT(set, 0);
  // Empty batches are fine.
  m->map_points({}, {}, {}, {});
}

TEST(SpatialMapDeathTest, BatchSpanSizesMustAgree) {
  const auto m = make_map(test::make_test_map());
  ASSERT_NE(m, nullptr);
  std::vector<Vec3> points(3), mapped(2);
  std::vector<Region> regions(3);
  std::vector<std::int32_t> hints(3);
  EXPECT_DEATH(m->map_points(points, mapped, regions, hints), "HOI_CHECK");
}

TEST(SpatialMap, QueriesAllocateNothing) {
  const auto m = make_map(test::make_test_map());
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(65);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Vec3> points(32), mapped(32);
  std::vector<Region> regions(32);
  std::vector<std::int32_t> hints(32, -1);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng));
  long allocations = 0;
  {
    const AllocationCounter counter;
    for (int frame = 0; frame < 10; ++frame) {
      m->map_points(points, mapped, regions, hints);
      std::int32_t hint = -1;
      (void)m->map_point(points[static_cast<std::size_t>(frame)], &hint);
      (void)m->map_point(points[static_cast<std::size_t>(frame) + 1]);
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  // The counter does count (or the test above would pass vacuously).
  {
    const AllocationCounter counter;
    std::vector<int>* v = new std::vector<int>(100);
    allocations = counter.count();
    delete v;
  }
  EXPECT_GE(allocations, 2);
}

TEST(SpatialMap, ConcurrentQueriesAgree) {
  const auto m = make_map(test::make_test_map());
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(66);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Vec3> points(4000);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng));
  std::vector<Vec3> expected(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) expected[i] = m->map_point(points[i]).p_in_target;
  std::vector<std::vector<Vec3>> results(3, std::vector<Vec3>(points.size()));
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < results.size(); ++t) {
    threads.emplace_back([&, t] {
      std::int32_t hint = -1;
      for (std::size_t i = 0; i < points.size(); ++i) {
        results[t][i] = m->map_point(points[i], &hint).p_in_target;
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (const auto& r : results) EXPECT_EQ(r, expected);
}

// --- Floor mode ----------------------------------------------------------------------------

TEST(SpatialMapFloor, BelowTheFloorMapsAsProjectionPlusDepth) {
  const Mat3 a = test::floor_preserving_affine();
  const Vec3 b = test::floor_preserving_shift();
  const auto m = make_map(test::make_test_map(a, b, true));
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> xz(-1.5, 1.5);
  std::uniform_real_distribution<double> depth(-2.0, -1e-9);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(xz(rng), depth(rng), xz(rng));
    const Vec3 on_floor(p.x(), 0.0, p.z());
    const MappedPoint floor_image = m->map_point(on_floor);
    ASSERT_NE(floor_image.region, Region::kOutside);
    std::int32_t hint = -1;
    const MappedPoint r = m->map_point(p, &hint);
    EXPECT_LT((r.p_in_target - (floor_image.p_in_target + Vec3(0, p.y(), 0))).norm(), 1e-12);
    EXPECT_LT((r.p_in_target - (a * on_floor + b + Vec3(0, p.y(), 0))).norm(), 1e-12);
    EXPECT_EQ(r.region, floor_image.region);
    EXPECT_GE(hint, 0);
  }
}

TEST(SpatialMapFloor, ContinuousAcrossTheFloor) {
  const auto m = make_map(
      test::make_test_map(test::floor_preserving_affine(), test::floor_preserving_shift(), true));
  ASSERT_NE(m, nullptr);
  std::mt19937 rng(72);
  std::uniform_real_distribution<double> xz(-1.4, 1.4);
  for (int i = 0; i < 200; ++i) {
    const double x = xz(rng), z = xz(rng);
    const Vec3 above = m->map_point(Vec3(x, 1e-9, z)).p_in_target;
    const Vec3 below = m->map_point(Vec3(x, -1e-9, z)).p_in_target;
    EXPECT_LT((above - below).norm(), 1e-8);
  }
}

TEST(SpatialMapFloor, BelowTheFloorOutsideTheBallIsIdentity) {
  const auto m = make_map(test::make_test_map(test::floor_preserving_affine(),
                                              test::floor_preserving_shift(), true, 2.0));
  ASSERT_NE(m, nullptr);
  // Projection (1.5, 0, 1.5) is at distance 2.12 > 2 from the centre.
  const Vec3 p(1.5, -0.3, 1.5);
  const MappedPoint r = m->map_point(p);
  EXPECT_EQ(r.region, Region::kOutside);
  EXPECT_EQ(r.p_in_target, p);
  // A deep point whose projection is inside the ball is still mapped: the ball test uses the
  // projection.
  const Vec3 deep(0.2, -5.0, 0.1);
  EXPECT_NE(m->map_point(deep).region, Region::kOutside);
}

TEST(SpatialMapFloor, WithoutFloorModeNegativeYIsAnOrdinaryPoint) {
  const Mat3 a = test::general_affine();
  const Vec3 b = test::general_shift();
  const auto m = make_map(test::make_test_map(a, b, false));
  ASSERT_NE(m, nullptr);
  const Vec3 p(0.3, -0.7, 0.2);
  EXPECT_LT((m->map_point(p).p_in_target - (a * p + b)).norm(), 1e-12);
}

// The documented rule, f(x, 0, z) + (0, y, 0), for a map whose M2 moves the floor.
TEST(SpatialMapFloor, ProjectionPlusDepthWhenTheTargetFloorMoves) {
  const Mat3 a = test::general_affine();
  const Vec3 b = test::general_shift();
  const auto m = make_map(test::make_test_map(a, b, true));
  ASSERT_NE(m, nullptr);
  const Vec3 p(0.4, -0.25, -0.3);
  const Vec3 on_floor(p.x(), 0.0, p.z());
  const Vec3 expected = a * on_floor + b + Vec3(0, p.y(), 0);
  EXPECT_LT((m->map_point(p).p_in_target - expected).norm(), 1e-12);
}

// --- Broken tet meshes are refused, not aborted on ------------------------------------------

// create() on the data, in a child process: exits 0 when refused with a Status, 1 when
// accepted, and dies if a check in the locator fires.
void expect_create_refuses(const MapData& d) {
  EXPECT_EXIT(
      {
        const auto r = SpatialMap::create(d);
        std::_Exit(r.ok() ? 1 : 0);
      },
      ::testing::ExitedWithCode(0), "");
  const auto r = SpatialMap::create(d);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
  // A file carrying the same data is refused by the reader too.
  const Result<MapData> decoded = decode_map(encode_map(d));
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kDataLoss);
}

TEST(SpatialMapDeathTest, ThreeTetsOnOneFaceAreRefused) {
  MapData d = test::make_test_map();
  for (int copy = 0; copy < 2; ++copy) {
    d.tets.push_back(d.tets[40]);
    d.tet_regions.push_back(Region::kInteractionSpace);
  }
  expect_create_refuses(d);
}

// signed_tet_volume and Eigen's determinant expand the 3x3 determinant differently: with
// edges (0, 1e-200, 0), (1e200, 0, 0), (0, 0, -1e-200) the first gives 1e-200 and the second
// 0 (1e-200 * -1e-200 underflows). Validation must refuse what the locator cannot invert.
TEST(SpatialMapDeathTest, TetWithUnderflowingDeterminantIsRefused) {
  MapData d = test::make_test_map();
  const auto base = static_cast<std::int32_t>(d.source_positions.size());
  const std::vector<Vec3> extra = {Vec3::Zero(), Vec3(0, 1e-200, 0), Vec3(1e200, 0, 0),
                                   Vec3(0, 0, -1e-200)};
  for (const Vec3& p : extra) {
    d.source_positions.push_back(p);
    d.target_positions.push_back(p);
    d.vertex_flags.push_back(0);
  }
  d.tets.push_back({base, base + 1, base + 2, base + 3});
  d.tet_regions.push_back(Region::kInteractionSpace);
  ASSERT_GT(geo::signed_tet_volume(extra[0], extra[1], extra[2], extra[3]), 0.0);
  expect_create_refuses(d);
}

TEST(SpatialMapDeathTest, SliverTetIsRefused) {
  MapData d = test::make_test_map();
  const auto base = static_cast<std::int32_t>(d.source_positions.size());
  const std::vector<Vec3> extra = {Vec3(5, 5, 5), Vec3(6, 5, 5), Vec3(5, 6, 5),
                                   Vec3(5.3, 5.3, 5 + 1e-13)};
  for (const Vec3& p : extra) {
    d.source_positions.push_back(p);
    d.target_positions.push_back(p);
    d.vertex_flags.push_back(0);
  }
  d.tets.push_back({base, base + 1, base + 2, base + 3});
  d.tet_regions.push_back(Region::kInteractionSpace);
  ASSERT_GT(geo::signed_tet_volume(extra[0], extra[1], extra[2], extra[3]), 0.0);
  expect_create_refuses(d);
}

}  // namespace
}  // namespace hoi::map
