#include "preprocess/genus0_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "preprocess/fidelity.h"
#include "preprocess/kuhn_topology.h"
#include "preprocess/marching_tets.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

// --- The Kuhn link and the simple-point table --------------------------------------------

TEST(KuhnTopology, LinkIsATriangulatedSphereOnFourteenNeighbours) {
  const auto& off = kuhn::neighbour_offsets();
  for (int m = 0; m < 7; ++m)
    EXPECT_EQ(off[static_cast<std::size_t>(2 * m)], -off[static_cast<std::size_t>(2 * m + 1)]);
  // Every link edge is in exactly two triangles (a closed surface), V - E + F = 2.
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : kuhn::link_triangles()) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[static_cast<std::size_t>(e)], b = t[static_cast<std::size_t>((e + 1) % 3)];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const auto& [e, n] : edges) EXPECT_EQ(n, 2) << e.first << "-" << e.second;
  EXPECT_EQ(14 - static_cast<int>(edges.size()) + 24, 2);
}

TEST(KuhnTopology, SimpleTableKnownCases) {
  EXPECT_FALSE(kuhn::is_simple(0));               // an isolated point: a new component
  EXPECT_FALSE(kuhn::is_simple((1u << 14) - 1));  // the last point of a cavity
  for (int k = 0; k < 14; ++k) EXPECT_TRUE(kuhn::is_simple(static_cast<std::uint16_t>(1u << k)));
  EXPECT_FALSE(kuhn::is_simple(0b11));  // +x and -x only: joins two ends, a loop
  // Symmetric under complement (adding to X = removing from the complement).
  for (std::uint32_t m = 0; m < (1u << 14); ++m) {
    EXPECT_EQ(kuhn::is_simple(static_cast<std::uint16_t>(m)),
              kuhn::is_simple(static_cast<std::uint16_t>(~m & 0x3fff)));
  }
}

// Exactness against the extractor: starting from random topological balls on a small grid,
// a point is simple exactly when marching tetrahedra on X ∪ {v} is still one sphere.
TEST(KuhnTopology, SimpleIffTheExtractedSurfaceStaysOneSphere) {
  GridFrame g;
  g.voxel_m = 1.0;
  g.cells = Eigen::Vector3i(12, 12, 12);
  std::mt19937 rng(7);
  const auto& off = kuhn::neighbour_offsets();
  auto mask_of = [&](const std::vector<char>& x, const Eigen::Vector3i& c) {
    std::uint16_t m = 0;
    for (int k = 0; k < 14; ++k) {
      const Eigen::Vector3i w = c + off[static_cast<std::size_t>(k)];
      if (x[g.index(w.x(), w.y(), w.z())]) m = static_cast<std::uint16_t>(m | (1u << k));
    }
    return m;
  };
  auto is_sphere = [&](const std::vector<char>& x) {
    std::vector<double> v(g.size());
    for (std::size_t s = 0; s < g.size(); ++s) v[s] = x[s] ? -1.0 : 1.0;
    const geo::TriMesh m = marching_tets(g, v);
    std::vector<int> comp;
    return !m.triangles.empty() && triangle_components(m, &comp) == 1 &&
           geo::euler_characteristic(m) == 2 && geo::check_closed_oriented_manifold(m).ok();
  };
  std::uniform_int_distribution<int> coord(2, 9);
  int simple_seen = 0, non_simple_seen = 0;
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<char> x(g.size(), 0);
    x[g.index(6, 6, 6)] = 1;
    // Grow a random ball by simple points.
    for (int added = 0, tries = 0; added < 150 && tries < 20000; ++tries) {
      const Eigen::Vector3i c(coord(rng), coord(rng), coord(rng));
      const std::size_t s = g.index(c.x(), c.y(), c.z());
      const std::uint16_t m = mask_of(x, c);
      if (x[s] || m == 0 || !kuhn::is_simple(m)) continue;
      x[s] = 1;
      ++added;
    }
    ASSERT_TRUE(is_sphere(x));
    // Every candidate next to the ball: simple iff one sphere after adding it.
    for (int k = 2; k < 10; ++k) {
      for (int j = 2; j < 10; ++j) {
        for (int i = 2; i < 10; ++i) {
          const std::size_t s = g.index(i, j, k);
          const std::uint16_t m = mask_of(x, Eigen::Vector3i(i, j, k));
          if (x[s] || m == 0) continue;
          x[s] = 1;
          const bool sphere = is_sphere(x);
          x[s] = 0;
          EXPECT_EQ(kuhn::is_simple(m), sphere) << i << " " << j << " " << k;
          (sphere ? simple_seen : non_simple_seen) += 1;
        }
      }
    }
  }
  EXPECT_GT(simple_seen, 100);
  EXPECT_GT(non_simple_seen, 20);
}

// --- Procedural objects with known loops -------------------------------------------------

geo::TriMesh merged(std::initializer_list<geo::TriMesh> parts) {
  geo::TriMesh out;
  for (const auto& p : parts) {
    const auto off = static_cast<std::int32_t>(out.positions.size());
    out.positions.insert(out.positions.end(), p.positions.begin(), p.positions.end());
    for (auto t : p.triangles) out.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  }
  return out;
}

geo::TriMesh box(const Vec3& lo, const Vec3& hi) { return test::box_mesh(lo, hi); }

// A torus about +Y through `center`: ring radius `big`, tube radius `small`.
geo::TriMesh torus(const Vec3& center, double big, double small, int nu = 48, int nv = 16) {
  geo::TriMesh t;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
      t.positions.push_back(center + Vec3((big + small * std::cos(v)) * std::cos(u),
                                          small * std::sin(v),
                                          (big + small * std::cos(v)) * std::sin(u)));
    }
  }
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                d = i * nv + (j + 1) % nv;
      t.triangles.push_back({a, c, b});
      t.triangles.push_back({a, d, c});
    }
  }
  return t;
}

// Four legs (4 cm square) under a seat; `stretchers` joins the legs at 15 cm.
geo::TriMesh chair_with_stretchers() {
  std::vector<geo::TriMesh> parts;
  geo::TriMesh c = box(Vec3(-0.22, 0.40, -0.2), Vec3(0.22, 0.44, 0.2));
  for (double x : {-0.2, 0.16}) {
    for (double z : {-0.18, 0.14})
      c = merged({c, box(Vec3(x, 0.0, z), Vec3(x + 0.04, 0.42, z + 0.04))});
  }
  // Stretchers, 2 cm square, between neighbouring legs at 0.15 m (a loop each side).
  c = merged({c, box(Vec3(-0.19, 0.14, -0.17), Vec3(0.19, 0.16, -0.15))});
  c = merged({c, box(Vec3(-0.19, 0.14, 0.15), Vec3(0.19, 0.16, 0.17))});
  c = merged({c, box(Vec3(-0.19, 0.14, -0.17), Vec3(-0.17, 0.16, 0.17))});
  c = merged({c, box(Vec3(0.17, 0.14, -0.17), Vec3(0.19, 0.16, 0.17))});
  // A back of two posts, a top rail and slats with `gap` between them.
  return c;
}

geo::TriMesh slatted_back(double gap) {
  geo::TriMesh c = box(Vec3(-0.22, 0.0, -0.02), Vec3(-0.18, 0.5, 0.02));  // left post
  c = merged({c, box(Vec3(0.18, 0.0, -0.02), Vec3(0.22, 0.5, 0.02))});    // right post
  c = merged({c, box(Vec3(-0.22, 0.45, -0.02), Vec3(0.22, 0.5, 0.02))});  // top rail
  c = merged({c, box(Vec3(-0.22, 0.0, -0.02), Vec3(0.22, 0.05, 0.02))});  // bottom rail
  const double slat = 0.03;
  for (double x = -0.18 + gap; x + slat <= 0.18 - gap + 1e-9; x += slat + gap) {
    c = merged({c, box(Vec3(x, 0.04, -0.01), Vec3(x + slat, 0.46, 0.01))});
  }
  return c;
}

void expect_genus0(const geo::TriMesh& out) {
  EXPECT_TRUE(geo::check_closed_oriented_manifold(out).ok())
      << geo::check_closed_oriented_manifold(out).to_string();
  EXPECT_EQ(geo::euler_characteristic(out), 2);
  std::vector<int> comp;
  EXPECT_EQ(triangle_components(out, &comp), 1);
  EXPECT_GT(geo::signed_volume(out), 0.0);
}

// Before the shrink the surface sits at the band offset (a voxel): raw points within 1.5
// voxels at the 95th percentile, every axis at most 2 band widths + a voxel larger.
// `hidden_m`: how far raw points may lie inside a fill (half the widest filled gap).
void expect_hugs(const geo::TriMesh& raw, const geo::TriMesh& out, const Genus0Summary& s,
                 double hidden_m = 0.0) {
  const SurfaceDeviation dev = surface_deviation(raw, out);
  const double h = s.voxel_m;
  EXPECT_LT(dev.raw_to_surface.p95_m, 1.5 * h + hidden_m) << "raw -> surface";
  EXPECT_LT(dev.surface_to_raw.p95_m, 1.5 * h) << "surface -> raw";
  for (int a = 0; a < 3; ++a) EXPECT_LT(dev.extent_growth_m[a], 3.0 * h) << "axis " << a;
  std::printf(
      "voxel %.4f m: raw->surface p95 %.4f m, surface->raw p95 %.4f m, growth %.3f %.3f %.3f m; "
      "cut %.4f m2, filled %.4f m2, dropped %d, %zu sites; %.2f + %.2f + %.2f s\n",
      h, dev.raw_to_surface.p95_m, dev.surface_to_raw.p95_m, dev.extent_growth_m.x(),
      dev.extent_growth_m.y(), dev.extent_growth_m.z(), s.cut_area_m2, s.filled_area_m2,
      s.dropped_parts, s.sites.size(), s.grid_s, s.grow_s, s.extract_s);
}

int count_sites(const Genus0Summary& s, TopologySite::Kind kind) {
  int n = 0;
  for (const auto& site : s.sites) n += site.kind == kind ? 1 : 0;
  return n;
}

TEST(Genus0Surface, TorusIsCutOnceAcrossItsTube) {
  const geo::TriMesh t = torus(Vec3(0, 0.2, 0), 0.3, 0.05);
  ASSERT_EQ(geo::euler_characteristic(t), 0);
  Genus0Summary s;
  auto out = genus0_surface(t, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0(*out);
  expect_hugs(t, *out, s);
  ASSERT_EQ(count_sites(s, TopologySite::Kind::kCut), 1);
  EXPECT_EQ(count_sites(s, TopologySite::Kind::kFill), 0);  // the hole is far wider than a fill
  // One cross-section of the tube (radius 5 cm + the band): about π (6 cm)², not the 0.28 m²
  // membrane across the hole.
  EXPECT_LT(s.cut_area_m2, 0.03);
  EXPECT_NEAR(s.sites[0].center_m.y(), 0.2, 0.03);
  EXPECT_NEAR(std::hypot(s.sites[0].center_m.x(), s.sites[0].center_m.z()), 0.3, 0.03);
}

TEST(Genus0Surface, ChairStretchersAreCutTheSeatIsKept) {
  const geo::TriMesh chair = chair_with_stretchers();
  Genus0Summary s;
  auto out = genus0_surface(chair, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0(*out);
  expect_hugs(chair, *out, s);
  // The frame (4 legs, 4 stretchers, the seat) has 4 independent loops; the cuts fall where
  // it is thinnest — in the stretchers, at their height, never in the seat.
  EXPECT_GE(count_sites(s, TopologySite::Kind::kCut), 4);
  for (const auto& site : s.sites) {
    if (site.kind != TopologySite::Kind::kCut) continue;
    EXPECT_NEAR(site.center_m.y(), 0.15, 0.03) << site.center_m.transpose();
  }
}

TEST(Genus0Surface, StoolFootRingIsCutNotFilled) {
  // Seat at 0.74 m, four thin splayed legs, a foot ring (1.2 cm tube) through them at 0.25 m.
  geo::TriMesh stool = box(Vec3(-0.2, 0.72, -0.2), Vec3(0.2, 0.76, 0.2));
  for (double sx : {-1.0, 1.0}) {
    for (double sz : {-1.0, 1.0})
      stool = merged({stool, box(Vec3(0.17 * sx - 0.015, 0, 0.17 * sz - 0.015),
                                 Vec3(0.17 * sx + 0.015, 0.74, 0.17 * sz + 0.015))});
  }
  stool = merged({stool, torus(Vec3(0, 0.25, 0), 0.17 * std::numbers::sqrt2, 0.012)});
  Genus0Summary s;
  auto out = genus0_surface(stool, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0(*out);
  expect_hugs(stool, *out, s);
  EXPECT_GE(count_sites(s, TopologySite::Kind::kCut), 4);
  EXPECT_LT(s.filled_area_m2, 0.01);  // not a membrane across the 0.48 m ring
  EXPECT_LT(s.cut_area_m2, 0.02);
}

TEST(Genus0Surface, NarrowGapsBetweenSlatsAreFilledWideOnesCut) {
  Genus0Summary narrow, wide;
  const geo::TriMesh a = slatted_back(0.035), b = slatted_back(0.09);
  auto out_a = genus0_surface(a, {}, &narrow);
  auto out_b = genus0_surface(b, {}, &wide);
  ASSERT_TRUE(out_a.ok()) << out_a.status().to_string();
  ASSERT_TRUE(out_b.ok()) << out_b.status().to_string();
  expect_genus0(*out_a);
  expect_genus0(*out_b);
  expect_hugs(a, *out_a, narrow, 0.035 / 2);
  expect_hugs(b, *out_b, wide);
  EXPECT_GT(narrow.filled_area_m2, 0.0);
  EXPECT_EQ(count_sites(narrow, TopologySite::Kind::kCut), 0);
  EXPECT_GT(count_sites(wide, TopologySite::Kind::kCut), 0);
}

TEST(Genus0Surface, OpenSheetBecomesAThinClosedSlab) {
  // A seat shell: one open square sheet, 4 x 4 quads.
  geo::TriMesh sheet;
  for (int j = 0; j <= 4; ++j) {
    for (int i = 0; i <= 4; ++i) sheet.positions.emplace_back(-0.2 + 0.1 * i, 0.42, -0.2 + 0.1 * j);
  }
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      const int a = j * 5 + i;
      sheet.triangles.push_back({a, a + 5, a + 1});
      sheet.triangles.push_back({a + 1, a + 5, a + 6});
    }
  }
  Genus0Summary s;
  auto out = genus0_surface(sheet, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0(*out);
  expect_hugs(sheet, *out, s);
  EXPECT_EQ(s.sites.size(), 0u);
}

TEST(Genus0Surface, HolesDuplicatesAndFlipsAreHarmless) {
  geo::TriMesh b = test::subdivided_box(Vec3(0, 0, 0), Vec3(0.4, 0.3, 0.2), 6);
  b.triangles.erase(b.triangles.begin() + 40);  // a hole, as scans have
  auto dup = b.triangles[3];
  std::swap(dup[1], dup[2]);
  b.triangles.push_back(dup);  // duplicated, flipped
  Genus0Summary s;
  auto out = genus0_surface(b, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0(*out);
  expect_hugs(b, *out, s);
  EXPECT_EQ(s.cut_voxels, 0);
  // Half a face missing: the surface spans the hole (the winding number's ½ level bulges
  // into it), still closed and genus 0, and every raw point is still close to it.
  geo::TriMesh open_box = test::box_mesh(Vec3(0, 0, 0), Vec3(0.4, 0.3, 0.2));
  open_box.triangles.erase(open_box.triangles.begin());
  auto out2 = genus0_surface(open_box, {}, &s);
  ASSERT_TRUE(out2.ok()) << out2.status().to_string();
  expect_genus0(*out2);
  EXPECT_LT(surface_deviation(open_box, *out2).raw_to_surface.p95_m, 1.5 * s.voxel_m);
}

TEST(Genus0Surface, HollowBallHasItsCavityFilled) {
  // A box inside a box, the inner one inverted: a hollow solid (an enclosed cavity).
  geo::TriMesh inner = box(Vec3(0.1, 0.1, 0.1), Vec3(0.3, 0.3, 0.3));
  for (auto& t : inner.triangles) std::swap(t[1], t[2]);
  const geo::TriMesh hollow = merged({box(Vec3(0, 0, 0), Vec3(0.4, 0.4, 0.4)), inner});
  Genus0Summary s;
  auto out = genus0_surface(hollow, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0(*out);
  EXPECT_NEAR(geo::signed_volume(*out), 0.42 * 0.42 * 0.42, 0.02);
}

TEST(Genus0Surface, NearPartsAreBridgedFarOnesDroppedAndReported) {
  const geo::TriMesh near_parts =
      merged({box(Vec3(0, 0, 0), Vec3(0.3, 0.3, 0.3)), box(Vec3(0.33, 0, 0), Vec3(0.6, 0.3, 0.3))});
  Genus0Summary s;
  auto out = genus0_surface(near_parts, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  expect_genus0(*out);
  EXPECT_EQ(s.dropped_parts, 0);
  EXPECT_GT(geo::bounding_box(*out).max().x(), 0.6);
  EXPECT_GT(s.filled_area_m2, 0.0);  // the bridge

  geo::TriMesh far_parts = merged(
      {box(Vec3(0, 0, 0), Vec3(0.3, 0.3, 0.3)), box(Vec3(0.8, 0, 0), Vec3(0.85, 0.05, 0.05))});
  auto out2 = genus0_surface(far_parts, {}, &s);
  ASSERT_TRUE(out2.ok()) << out2.status().to_string();
  expect_genus0(*out2);
  EXPECT_EQ(s.dropped_parts, 1);
  EXPECT_EQ(count_sites(s, TopologySite::Kind::kDropped), 1);
  EXPECT_LT(geo::bounding_box(*out2).max().x(), 0.4);
}

TEST(Genus0Surface, SameResultUnderTranslation) {
  const geo::TriMesh t = torus(Vec3(0, 0.2, 0), 0.3, 0.05);
  Genus0Summary a, b;
  auto out_a = genus0_surface(t, {}, &a);
  auto out_b =
      genus0_surface(test::transformed(t, Mat3::Identity(), Vec3(10.0, -3.0, 7.0)), {}, &b);
  ASSERT_TRUE(out_a.ok() && out_b.ok());
  // The grid is anchored to the bounding box, so only rounding of the moved coordinates
  // differs.
  EXPECT_NEAR(static_cast<double>(out_a->triangles.size()),
              static_cast<double>(out_b->triangles.size()),
              0.01 * static_cast<double>(out_a->triangles.size()));
  EXPECT_NEAR(a.cut_area_m2, b.cut_area_m2, 0.2 * a.cut_area_m2);
  EXPECT_EQ(a.sites.size(), b.sites.size());
}

TEST(Genus0Surface, BadInput) {
  EXPECT_FALSE(genus0_surface({}).ok());
  geo::TriMesh nan = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  nan.positions[0].x() = std::nan("");
  EXPECT_FALSE(genus0_surface(nan).ok());
  EXPECT_FALSE(genus0_surface(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), {.min_cells = 2}).ok());
  geo::TriMesh flat;  // all points on one line
  flat.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  flat.triangles = {{0, 1, 2}};
  const auto r = genus0_surface(flat);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no area"), std::string::npos) << r.status().to_string();
}

}  // namespace
}  // namespace hoi::pre
