#include "core/geometry/tet_locator.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/core/test_meshes.h"

namespace hoi::geo {
namespace {

constexpr double kTol = 1e-10;  // the locator's inside tolerance

Vec3 reconstruct(const TetMesh& mesh, const TetLocation& loc) {
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < 4; ++k) {
    p += loc.bary[k] *
         mesh.positions[static_cast<std::size_t>(
             mesh.tets[static_cast<std::size_t>(loc.tet)][static_cast<std::size_t>(k)])];
  }
  return p;
}

// A found location is a real one: coordinates sum to 1, are >= -tolerance, reproduce p, and
// equal the locator's own barycentric() for that tet.
void expect_valid_location(const TetMesh& mesh, const TetLocator& locator, const Vec3& p,
                           const TetLocation& loc) {
  ASSERT_GE(loc.tet, 0);
  ASSERT_LT(static_cast<std::size_t>(loc.tet), mesh.tets.size());
  EXPECT_NEAR(loc.bary.sum(), 1.0, 1e-12);
  EXPECT_GE(loc.bary.minCoeff(), -kTol);
  EXPECT_LT((reconstruct(mesh, loc) - p).norm(), 1e-12);
  EXPECT_LT((locator.barycentric(loc.tet, p) - loc.bary).norm(), 1e-15);
}

// The 3x3x3 grid of unit cells on [-1.5, 1.5]^3, 6 Kuhn tets per cell: 162 tets.
TetMesh grid_mesh() { return test::kuhn_grid(3, 3, 3, Vec3::Constant(-1.5), 1.0); }

TEST(TetLocator, GridMeshIsValid) {
  const TetMesh mesh = grid_mesh();
  ASSERT_EQ(mesh.tets.size(), 162u);
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    ASSERT_GT(signed_tet_volume(mesh, t), 0.0);
    total += signed_tet_volume(mesh, t);
  }
  EXPECT_NEAR(total, 27.0, 1e-12);
  const TetLocator locator(mesh);
  EXPECT_EQ(locator.num_tets(), 162u);
  EXPECT_EQ(locator.neighbors(), tet_face_neighbors(mesh.tets));
}

TEST(TetLocator, EmptyLocatorFindsNothing) {
  const TetLocator empty;
  EXPECT_EQ(empty.num_tets(), 0u);
  EXPECT_EQ(empty.locate(Vec3::Zero()).tet, -1);
  EXPECT_EQ(empty.locate(Vec3::Zero(), 0).tet, -1);
  EXPECT_EQ(empty.locate_brute_force(Vec3::Zero()).tet, -1);
}

TEST(TetLocator, CanonicalTetBarycentrics) {
  TetMesh mesh;
  mesh.positions = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  mesh.tets = {{0, 1, 2, 3}};
  const TetLocator locator(mesh);
  const TetLocation loc = locator.locate(Vec3(0.1, 0.2, 0.3));
  ASSERT_EQ(loc.tet, 0);
  EXPECT_NEAR(loc.bary[0], 0.4, 1e-15);
  EXPECT_NEAR(loc.bary[1], 0.1, 1e-15);
  EXPECT_NEAR(loc.bary[2], 0.2, 1e-15);
  EXPECT_NEAR(loc.bary[3], 0.3, 1e-15);
  // Vertices and the face centroid are inside (closed tets); just outside is not.
  for (const Vec3& v : mesh.positions) EXPECT_EQ(locator.locate(v).tet, 0);
  EXPECT_EQ(locator.locate(Vec3::Constant(1.0 / 3.0)).tet, 0);
  EXPECT_EQ(locator.locate(Vec3(-1e-6, 0.2, 0.2)).tet, -1);
  EXPECT_EQ(locator.locate(Vec3(0.4, 0.4, 0.4)).tet, -1);
}

// 1000 seeded random points: the walk (no hint, a nearby hint, a far hint, a stale hint)
// agrees with brute force about containment, and every answer is a valid location.
TEST(TetLocator, LocateMatchesBruteForce) {
  const TetMesh mesh = grid_mesh();
  const TetLocator locator(mesh);
  std::mt19937 rng(1000);
  std::uniform_real_distribution<double> inside(-1.5, 1.5);
  std::uniform_int_distribution<std::int32_t> any_tet(0, 161);
  std::int32_t previous = -1;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(inside(rng), inside(rng), inside(rng));
    const TetLocation brute = locator.locate_brute_force(p);
    ASSERT_GE(brute.tet, 0) << p.transpose();
    expect_valid_location(mesh, locator, p, brute);
    const std::int32_t hints[] = {-1, previous, any_tet(rng), 0, 161, brute.tet, 1000000, -17};
    for (std::int32_t hint : hints) {
      const TetLocation loc = locator.locate(p, hint);
      ASSERT_GE(loc.tet, 0) << "hint " << hint << " p " << p.transpose();
      expect_valid_location(mesh, locator, p, loc);
      if (loc.tet != brute.tet) {
        // Only on a shared face can two tets both contain p.
        EXPECT_LT(std::min(loc.bary.minCoeff(), brute.bary.minCoeff()), 1e-9);
      }
    }
    // Seeded with the right tet, the walk returns it straight away.
    EXPECT_EQ(locator.locate(p, brute.tet).tet, brute.tet);
    previous = brute.tet;
  }
}

TEST(TetLocator, SmallStepsFromPreviousTet) {
  // A joint moving a little every frame: the hint is last frame's tet.
  const TetMesh mesh = grid_mesh();
  const TetLocator locator(mesh);
  std::mt19937 rng(7);
  std::normal_distribution<double> step(0.0, 0.03);
  Vec3 p = Vec3::Zero();
  std::int32_t hint = -1;
  for (int frame = 0; frame < 2000; ++frame) {
    p += Vec3(step(rng), step(rng), step(rng));
    p = p.cwiseMax(Vec3::Constant(-1.49)).cwiseMin(Vec3::Constant(1.49));
    const TetLocation loc = locator.locate(p, hint);
    ASSERT_GE(loc.tet, 0);
    expect_valid_location(mesh, locator, p, loc);
    hint = loc.tet;
  }
}

TEST(TetLocator, PointsOutsideTheMeshAreNotFound) {
  const TetMesh mesh = grid_mesh();
  const TetLocator locator(mesh);
  std::mt19937 rng(2000);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::uniform_int_distribution<std::int32_t> any_tet(0, 161);
  int outside = 0;
  while (outside < 1000) {
    const Vec3 p(u(rng), u(rng), u(rng));
    if (p.cwiseAbs().maxCoeff() <= 1.5 + 1e-9) continue;
    ++outside;
    EXPECT_EQ(locator.locate_brute_force(p).tet, -1);
    EXPECT_EQ(locator.locate(p).tet, -1);
    EXPECT_EQ(locator.locate(p, any_tet(rng)).tet, -1);
  }
  // Just outside each face.
  for (int axis = 0; axis < 3; ++axis) {
    for (double side : {-1.0, 1.0}) {
      Vec3 p = Vec3::Constant(0.123);
      p[axis] = side * (1.5 + 1e-6);
      EXPECT_EQ(locator.locate(p, 80).tet, -1);
      p[axis] = side * (1.5 - 1e-6);
      EXPECT_GE(locator.locate(p, 80).tet, 0);
    }
  }
}

TEST(TetLocator, GridVerticesAreFound) {
  const TetMesh mesh = grid_mesh();
  const TetLocator locator(mesh);
  for (const Vec3& v : mesh.positions) {
    const TetLocation loc = locator.locate(v, 13);
    ASSERT_GE(loc.tet, 0) << v.transpose();
    expect_valid_location(mesh, locator, v, loc);
    EXPECT_NEAR(loc.bary.maxCoeff(), 1.0, 1e-12);
  }
}

// Orientation may be either: flipping every other tet changes nothing about the answers.
TEST(TetLocator, MixedOrientation) {
  TetMesh mesh = grid_mesh();
  for (std::size_t t = 0; t < mesh.tets.size(); t += 2) std::swap(mesh.tets[t][0], mesh.tets[t][1]);
  const TetLocator locator(mesh);
  std::mt19937 rng(3000);
  std::uniform_real_distribution<double> inside(-1.5, 1.5);
  std::uniform_int_distribution<std::int32_t> any_tet(0, 161);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(inside(rng), inside(rng), inside(rng));
    const TetLocation brute = locator.locate_brute_force(p);
    ASSERT_GE(brute.tet, 0);
    const TetLocation loc = locator.locate(p, any_tet(rng));
    ASSERT_GE(loc.tet, 0);
    expect_valid_location(mesh, locator, p, loc);
  }
}

// A non-convex mesh (an L of cells with holes): the walk can leave the mesh, the tree must
// still answer, and points in the removed cells are outside.
TEST(TetLocator, NonConvexMesh) {
  auto keep = [](int i, int j, int k) { return !(i >= 1 && j >= 1) && !(i == 2 && k == 1); };
  const TetMesh mesh = test::kuhn_grid(3, 3, 3, Vec3::Zero(), 1.0, keep);
  const TetLocator locator(mesh);
  const auto n = static_cast<std::int32_t>(mesh.tets.size());
  std::mt19937 rng(4000);
  std::uniform_real_distribution<double> u(-0.2, 3.2);
  std::uniform_int_distribution<std::int32_t> any_tet(0, n - 1);
  int found = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    // Stay clear of cell boundaries so the oracle is unambiguous.
    const Vec3 frac = p - p.array().floor().matrix();
    if ((frac.array() < 1e-6).any() || (frac.array() > 1 - 1e-6).any()) continue;
    const int ci = static_cast<int>(std::floor(p.x()));
    const int cj = static_cast<int>(std::floor(p.y()));
    const int ck = static_cast<int>(std::floor(p.z()));
    const bool in_grid = ci >= 0 && cj >= 0 && ck >= 0 && ci < 3 && cj < 3 && ck < 3;
    const bool expected = in_grid && keep(ci, cj, ck);
    const std::int32_t hint = any_tet(rng);
    const TetLocation loc = locator.locate(p, hint);
    EXPECT_EQ(loc.tet >= 0, expected) << p.transpose() << " hint " << hint;
    EXPECT_EQ(locator.locate_brute_force(p).tet >= 0, expected);
    if (loc.tet >= 0) {
      ++found;
      expect_valid_location(mesh, locator, p, loc);
    }
  }
  EXPECT_GT(found, 300);
}

// Answers do not depend on where the mesh is or how it is turned and scaled.
TEST(TetLocator, InvariantUnderRigidMotionAndScale) {
  const TetMesh base = grid_mesh();
  std::mt19937 rng(5000);
  std::uniform_real_distribution<double> inside(-1.5, 1.5);
  std::uniform_real_distribution<double> shift(-10.0, 10.0);
  std::uniform_real_distribution<double> scale(0.01, 100.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Mat3 r = test::random_rotation(rng);
    const double s = scale(rng);
    const Vec3 b(shift(rng), shift(rng), shift(rng));
    TetMesh moved = base;
    for (Vec3& p : moved.positions) p = s * r * p + b;
    const TetLocator locator(base);
    const TetLocator moved_locator(moved);
    for (int i = 0; i < 100; ++i) {
      const Vec3 p(inside(rng), inside(rng), inside(rng));
      const TetLocation a = locator.locate(p);
      const TetLocation c = moved_locator.locate(s * r * p + b);
      ASSERT_GE(a.tet, 0);
      ASSERT_GE(c.tet, 0);
      if (a.tet == c.tet) {
        EXPECT_LT((a.bary - c.bary).cwiseAbs().maxCoeff(), 1e-9);
      } else {
        EXPECT_LT(std::min(a.bary.minCoeff(), c.bary.minCoeff()), 1e-8);
      }
    }
  }
}

TEST(TetLocatorDeathTest, DegenerateTetAborts) {
  TetMesh mesh;
  mesh.positions = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3(1, 1, 0)};
  mesh.tets = {{0, 1, 2, 3}};
  EXPECT_DEATH(TetLocator{mesh}, "degenerate tet");
}

}  // namespace
}  // namespace hoi::geo
