#include "preprocess/build_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "core/geometry/winding_number.h"
#include "core/map/map_file.h"
#include "core/map/spatial_map.h"
#include "preprocess/mesh_io.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

using map::Region;
using map::SpatialMap;

std::shared_ptr<const SpatialMap> build(const geo::TriMesh& a, const geo::TriMesh& b,
                                        BuildMapOptions opt) {
  auto data = build_map(a, b, opt);
  EXPECT_TRUE(data.ok()) << data.status().to_string();
  if (!data.ok()) return nullptr;
  auto sm = SpatialMap::create(std::move(data).value());
  EXPECT_TRUE(sm.ok()) << sm.status().to_string();
  return sm.ok() ? *sm : nullptr;
}

BuildMapOptions floor_options() {
  BuildMapOptions opt;
  opt.space.floor_mode = true;
  return opt;
}

Vec3 random_in_ball(std::mt19937& rng, const Vec3& c, double r, bool upper_half) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (true) {
    Vec3 p(u(rng), u(rng), u(rng));
    if (p.squaredNorm() > 1.0) continue;
    if (upper_half) p.y() = std::abs(p.y());
    return c + r * p;
  }
}

TEST(BuildMap, IdentityPairMapsEveryPointToItself) {
  const geo::TriMesh chair = test::chair({}, 1);
  auto sm = build(chair, chair, floor_options());
  ASSERT_TRUE(sm);
  const map::MapData& d = sm->data();
  EXPECT_EQ(d.stats.inverted_tets_after, 0u);
  for (std::size_t v = 0; v < d.source_positions.size(); ++v) {
    ASSERT_LT((d.target_positions[v] - d.source_positions[v]).norm(), 1e-10) << v;
  }
  std::mt19937 rng(1);
  std::int32_t hint = -1;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p = random_in_ball(rng, sm->center(), 1.2 * sm->outer_radius_m(), false);
    const map::MappedPoint m = sm->map_point(p, &hint);
    EXPECT_LT((m.p_in_target - p).norm(), 1e-9) << p.transpose();
  }
}

// After the split no tet has its four vertices on I or E (unless all its edges lie on I), the
// tets still tile the same volume with positive orientation, I's vertices keep their indices
// and places, and midpoints on the floor disk are floor vertices at y = 0.
TEST(BuildMap, SplittingFixedEdgesLeavesNoWhollyFixedTet) {
  const geo::TriMesh chair = test::chair({}, 2);
  InteractionSpaceOptions opt;
  opt.floor_mode = true;
  auto space = build_interaction_space(chair, chair, opt);
  ASSERT_TRUE(space.ok()) << space.status().to_string();
  const InteractionSpace before = *space;
  auto fixed = [&](std::int32_t v) {
    return (space->vertex_flags[static_cast<std::size_t>(v)] &
            (map::kVertexInner | map::kVertexOuter)) != 0;
  };
  auto wholly_fixed = [&](const geo::Tet& t) {
    return fixed(t[0]) && fixed(t[1]) && fixed(t[2]) && fixed(t[3]);
  };
  const auto count_before =
      std::count_if(space->mesh.tets.begin(), space->mesh.tets.end(), wholly_fixed);
  ASSERT_GT(count_before, 0) << "the case shows nothing";
  const int splits = split_fixed_edges(&*space, true);
  EXPECT_GT(splits, 0);
  EXPECT_EQ(space->mesh.positions.size(),
            before.mesh.positions.size() + static_cast<std::size_t>(splits));
  EXPECT_EQ(space->vertex_flags.size(), space->mesh.positions.size());
  EXPECT_EQ(space->tet_regions.size(), space->mesh.tets.size());
  EXPECT_EQ(std::count_if(space->mesh.tets.begin(), space->mesh.tets.end(), wholly_fixed), 0);
  for (std::size_t v = 0; v < before.mesh.positions.size(); ++v) {
    ASSERT_EQ(space->mesh.positions[v], before.mesh.positions[v]);
    ASSERT_EQ(space->vertex_flags[v], before.vertex_flags[v]);
  }
  double volume_before = 0.0, volume_after = 0.0;
  for (std::size_t t = 0; t < before.mesh.tets.size(); ++t)
    volume_before += geo::signed_tet_volume(before.mesh, t);
  for (std::size_t t = 0; t < space->mesh.tets.size(); ++t) {
    const double v = geo::signed_tet_volume(space->mesh, t);
    EXPECT_GT(v, 0.0) << "tet " << t;
    volume_after += v;
  }
  EXPECT_NEAR(volume_after, volume_before, 1e-9 * volume_before);
  int floor_midpoints = 0;
  for (std::size_t v = before.mesh.positions.size(); v < space->mesh.positions.size(); ++v) {
    EXPECT_EQ(space->vertex_flags[v] & (map::kVertexInner | map::kVertexOuter), 0);
    if (space->vertex_flags[v] & map::kVertexFloor) {
      EXPECT_EQ(space->mesh.positions[v].y(), 0.0);
      ++floor_midpoints;
    }
  }
  EXPECT_GT(floor_midpoints, 0);
  // A second pass finds nothing left to split.
  EXPECT_EQ(split_fixed_edges(&*space, true), 0);
}

TEST(BuildMap, LowerChairIsFoldFreeAndPreservesSurfaceFloorAndOutside) {
  const geo::TriMesh src = test::chair({}, 2);
  const geo::TriMesh dst = test::chair(
      {.seat_height_m = 0.30, .seat_width_m = 0.70, .back_height_m = 0.6, .back_angle_rad = 0.5},
      2);
  auto sm = build(src, dst, floor_options());
  ASSERT_TRUE(sm);
  const map::MapData& d = sm->data();
  EXPECT_EQ(d.stats.inverted_tets_after, 0u);
  EXPECT_GT(d.stats.min_jacobian_det, 0.0);
  // The fold-free stage had work to do here (else the test shows nothing).
  EXPECT_GT(d.stats.inverted_tets_before, 0u);

  std::mt19937 rng(5);
  // Points on I1 map onto I2, at the same barycentric place (f_I is exact).
  const geo::TriMesh i1 = d.inner_source();
  const geo::TriMesh i2 = d.inner_target();
  for (int i = 0; i < 500; ++i) {
    const test::SurfacePoint s = test::random_surface_point(i1, rng);
    const map::MappedPoint m = sm->map_point(test::evaluate(i1, s));
    EXPECT_LT((m.p_in_target - test::evaluate(i2, s)).norm(), 1e-9);
    EXPECT_NE(m.region, Region::kOutside);
  }
  // Points outside I1 (winding number 0) map outside I2; inside maps inside.
  int outside_checked = 0;
  int inside_checked = 0;
  for (int i = 0; i < 600; ++i) {
    const Vec3 p = random_in_ball(rng, Vec3(0, 0.5, 0), 0.7, false);
    if (p.y() < 0.0) continue;
    const double w1 = geo::winding_number(src, p);
    const map::MappedPoint m = sm->map_point(p);
    const double w2 = geo::winding_number(dst, m.p_in_target);
    if (w1 < 0.5) {
      ++outside_checked;
      EXPECT_LT(w2, 0.5) << "outside point " << p.transpose() << " mapped inside";
      EXPECT_EQ(m.region, Region::kInteractionSpace);
    } else {
      ++inside_checked;
      EXPECT_GT(w2, 0.5) << "inside point " << p.transpose() << " mapped outside";
      EXPECT_EQ(m.region, Region::kInterior);
    }
  }
  EXPECT_GT(outside_checked, 300);
  EXPECT_GT(inside_checked, 3);
  // Floor points stay on the floor.
  for (int i = 0; i < 500; ++i) {
    Vec3 p = random_in_ball(rng, sm->center(), sm->outer_radius_m(), false);
    p.y() = 0.0;
    EXPECT_NEAR(sm->map_point(p).p_in_target.y(), 0.0, 1e-12);
  }
  // Floor vertices of M2 stay on the floor, E's vertices stay put.
  for (std::size_t v = 0; v < d.vertex_flags.size(); ++v) {
    if (d.vertex_flags[v] & map::kVertexFloor) {
      EXPECT_EQ(d.target_positions[v].y(), 0.0);
    }
    if (d.vertex_flags[v] & map::kVertexOuter) {
      EXPECT_EQ(d.target_positions[v], d.source_positions[v]);
    }
  }
  // On and outside E: identity.
  for (int i = 0; i < 300; ++i) {
    Vec3 dir = random_in_ball(rng, Vec3::Zero(), 1.0, true).normalized();
    const Vec3 p = sm->center() + sm->outer_radius_m() * (1.0 + 0.5 * i / 300.0) * dir;
    const map::MappedPoint m = sm->map_point(p);
    EXPECT_LT((m.p_in_target - p).norm(), 1e-12);
    EXPECT_EQ(m.region, Region::kOutside);
  }
}

TEST(BuildMap, MapIsContinuousAcrossEAndTheInnerSurface) {
  const geo::TriMesh src = test::chair({}, 1);
  const geo::TriMesh dst = test::chair({.seat_height_m = 0.5, .back_angle_rad = 0.0}, 1);
  auto sm = build(src, dst, floor_options());
  ASSERT_TRUE(sm);
  std::mt19937 rng(9);
  const double delta = 1e-6;
  // Across E (the polyhedral boundary is fixed, so the map is the identity on both sides).
  for (int i = 0; i < 200; ++i) {
    const Vec3 dir = random_in_ball(rng, Vec3::Zero(), 1.0, true).normalized();
    const Vec3 p = sm->center() + sm->outer_radius_m() * dir;
    const Vec3 a = sm->map_point(p - delta * dir).p_in_target;
    const Vec3 b = sm->map_point(p + delta * dir).p_in_target;
    EXPECT_LT((a - b).norm(), 100 * delta);
  }
  // Across I: interior and exterior agree on the surface.
  const geo::TriMesh i1 = sm->data().inner_source();
  for (int i = 0; i < 300; ++i) {
    const test::SurfacePoint s = test::random_surface_point(i1, rng);
    const auto& t = i1.triangles[s.triangle];
    const Vec3 n = (i1.positions[static_cast<std::size_t>(t[1])] -
                    i1.positions[static_cast<std::size_t>(t[0])])
                       .cross(i1.positions[static_cast<std::size_t>(t[2])] -
                              i1.positions[static_cast<std::size_t>(t[0])])
                       .normalized();
    const Vec3 p = test::evaluate(i1, s);
    const map::MappedPoint out = sm->map_point(p + delta * n);
    const map::MappedPoint in = sm->map_point(p - delta * n);
    EXPECT_LT((out.p_in_target - in.p_in_target).norm(), 1e3 * delta);
  }
}

TEST(BuildMap, ChairPairsAcrossTheParameterRangeAreFoldFree) {
  const geo::TriMesh src = test::chair({}, 1);
  const std::vector<assets::ChairParams> targets = {
      {.seat_height_m = 0.30},
      {.seat_height_m = 0.60, .back_height_m = 0.30},
      {.seat_width_m = 0.75, .seat_depth_m = 0.55},  // the paper's "wide chair" (Fig. 14)
      {.back_angle_rad = 0.45},                      // reclined (Fig. 6)
      {.back_angle_rad = -0.05, .leg_thickness_m = 0.03},
  };
  for (const auto& p : targets) {
    auto sm = build(src, test::chair(p, 1), floor_options());
    ASSERT_TRUE(sm);
    EXPECT_EQ(sm->data().stats.inverted_tets_after, 0u)
        << "seat " << p.seat_height_m << " width " << p.seat_width_m << " angle "
        << p.back_angle_rad;
  }
}

TEST(BuildMap, GlassPairFullBallIsFoldFree) {
  const geo::TriMesh g1 = assets::make_glass({}).value();
  const geo::TriMesh g2 =
      assets::make_glass({.height_m = 0.2, .bottom_radius_m = 0.025, .top_radius_m = 0.03}).value();
  auto sm = build(g1, g2, {});
  ASSERT_TRUE(sm);
  EXPECT_FALSE(sm->floor_mode());
  EXPECT_EQ(sm->data().stats.inverted_tets_after, 0u);
  // A point in the cavity maps into the other glass's cavity.
  const map::MappedPoint m = sm->map_point(Vec3(0.0, 0.1, 0.0));
  EXPECT_EQ(m.region, Region::kInteractionSpace);
  EXPECT_LT(geo::winding_number(g2, m.p_in_target), 0.5);
}

TEST(BuildMap, WithoutTheFoldFreeStageInversionsRemain) {
  // The comparison the fold-free stage exists for.
  const geo::TriMesh src = test::chair({}, 1);
  const geo::TriMesh dst = test::chair({.seat_height_m = 0.30, .back_angle_rad = 0.45}, 1);
  BuildMapOptions opt = floor_options();
  opt.untangle_enabled = false;
  auto data = build_map(src, dst, opt);
  ASSERT_TRUE(data.ok());
  EXPECT_GT(data->stats.inverted_tets_after, 0u);
  EXPECT_LT(data->stats.min_jacobian_det, 0.0);
}

TEST(BuildMap, FileRoundTripAnswersTheSameQueries) {
  const geo::TriMesh src = test::chair({}, 1);
  const geo::TriMesh dst = test::chair({.seat_height_m = 0.4}, 1);
  auto data = build_map(src, dst, floor_options());
  ASSERT_TRUE(data.ok());
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "roundtrip.hoimap").string();
  ASSERT_TRUE(map::write_map_file(path, *data).ok());
  auto read = map::read_map_file(path);
  ASSERT_TRUE(read.ok()) << read.status().to_string();
  EXPECT_EQ(read->source_positions, data->source_positions);
  EXPECT_EQ(read->target_positions, data->target_positions);
  EXPECT_EQ(read->tets, data->tets);
  EXPECT_EQ(read->stats.inverted_tets_before, data->stats.inverted_tets_before);
  EXPECT_EQ(read->source_mesh_sha256, map::mesh_sha256(src));
  auto a = SpatialMap::create(std::move(data).value());
  auto b = SpatialMap::create(std::move(read).value());
  ASSERT_TRUE(a.ok() && b.ok());
  std::mt19937 rng(2);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = random_in_ball(rng, Vec3(0, 0.5, 0), 1.0, false);
    EXPECT_EQ((*a)->map_point(p).p_in_target, (*b)->map_point(p).p_in_target);
  }
}

// Real third-party data: the rpt wine glass (closed, genus 0; SOURCES.md) against a taller,
// thinner copy of itself. Skips when ../shared/data is absent (a user's clone).
TEST(BuildMap, RealWineGlassToTallerGlass) {
  const std::string path =
      std::string(HOI_SHARED_DATA_DIR) + "/objects/glasses/rpt_wine_glass/wine_glass.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data at " << path;
  auto raw = read_tri_mesh(path);
  ASSERT_TRUE(raw.ok()) << raw.status().to_string();
  // Decimetres (SOURCES.md) to metres.
  const geo::TriMesh src = test::transformed(*raw, Mat3::Identity() * 0.1, Vec3::Zero());
  Mat3 stretch = Mat3::Identity() * 0.1;
  stretch(0, 0) = stretch(2, 2) = 0.08;
  stretch(1, 1) = 0.13;
  const geo::TriMesh dst = test::transformed(*raw, stretch, Vec3::Zero());
  // No wall-clock limit: under the dev preset (ASan, -O0) the untangling of this 16K-triangle
  // glass takes minutes, and a time-limited result would depend on the machine.
  // Exactness on I is what is checked here, so I2 may not give way (no slack).
  BuildMapOptions opt;
  opt.untangle.time_limit_s = 1e9;
  opt.surface_slack = false;
  auto sm = build(src, dst, opt);
  ASSERT_TRUE(sm);
  EXPECT_EQ(sm->data().stats.inverted_tets_after, 0u);
  std::mt19937 rng(4);
  for (int i = 0; i < 200; ++i) {
    const test::SurfacePoint s = test::random_surface_point(src, rng);
    EXPECT_LT((sm->map_point(test::evaluate(src, s)).p_in_target - test::evaluate(dst, s)).norm(),
              1e-9);
  }
}

}  // namespace
}  // namespace hoi::pre
