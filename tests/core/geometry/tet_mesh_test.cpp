#include "core/geometry/tet_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "tests/core/test_meshes.h"

namespace hoi::geo {
namespace {

std::array<std::int32_t, 3> sorted_face(const Tet& t, int f) {
  const auto& lf = kTetFaces[static_cast<std::size_t>(f)];
  std::array<std::int32_t, 3> v = {t[static_cast<std::size_t>(lf[0])],
                                   t[static_cast<std::size_t>(lf[1])],
                                   t[static_cast<std::size_t>(lf[2])]};
  std::sort(v.begin(), v.end());
  return v;
}

// Orients every tet positively by swapping its last two vertices where needed.
void orient_positively(TetMesh* mesh) {
  for (std::size_t t = 0; t < mesh->tets.size(); ++t) {
    if (signed_tet_volume(*mesh, t) < 0) std::swap(mesh->tets[t][2], mesh->tets[t][3]);
  }
}

// The neighbour relation is symmetric and neighbours really share the face.
void expect_consistent_neighbors(const std::vector<Tet>& tets,
                                 const std::vector<std::array<std::int32_t, 4>>& nbrs) {
  ASSERT_EQ(nbrs.size(), tets.size());
  for (std::size_t t = 0; t < tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const std::int32_t n = nbrs[t][static_cast<std::size_t>(f)];
      if (n < 0) continue;
      ASSERT_LT(static_cast<std::size_t>(n), tets.size());
      ASSERT_NE(static_cast<std::size_t>(n), t);
      int back = -1;
      for (int g = 0; g < 4; ++g) {
        if (sorted_face(tets[static_cast<std::size_t>(n)], g) == sorted_face(tets[t], f)) back = g;
      }
      ASSERT_GE(back, 0) << "tet " << t << " face " << f << " is not a face of tet " << n;
      EXPECT_EQ(nbrs[static_cast<std::size_t>(n)][static_cast<std::size_t>(back)],
                static_cast<std::int32_t>(t));
    }
  }
}

TEST(SignedTetVolume, CanonicalTetIsPositiveSixth) {
  EXPECT_DOUBLE_EQ(signed_tet_volume(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()),
                   1.0 / 6.0);
  EXPECT_DOUBLE_EQ(signed_tet_volume(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitX(), Vec3::UnitZ()),
                   -1.0 / 6.0);
  EXPECT_EQ(signed_tet_volume(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3(1, 1, 0)), 0.0);
}

TEST(SignedTetVolume, PermutationParityTranslationAndScale) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> s_d(0.1, 5.0);
  for (int trial = 0; trial < 500; ++trial) {
    std::array<Vec3, 4> p;
    for (Vec3& v : p) v = Vec3(u(rng), u(rng), u(rng));
    const double vol = signed_tet_volume(p[0], p[1], p[2], p[3]);
    Eigen::Matrix3d edges;
    for (int k = 0; k < 3; ++k) edges.col(k) = p[static_cast<std::size_t>(k) + 1] - p[0];
    EXPECT_NEAR(vol, edges.determinant() / 6.0, 1e-14);
    // Odd permutations flip the sign, even ones keep it.
    EXPECT_NEAR(signed_tet_volume(p[1], p[0], p[2], p[3]), -vol, 1e-14);
    EXPECT_NEAR(signed_tet_volume(p[0], p[1], p[3], p[2]), -vol, 1e-14);
    EXPECT_NEAR(signed_tet_volume(p[1], p[2], p[0], p[3]), vol, 1e-14);
    EXPECT_NEAR(signed_tet_volume(p[3], p[2], p[1], p[0]), vol, 1e-14);
    const Vec3 b(u(rng), u(rng), u(rng));
    EXPECT_NEAR(signed_tet_volume(p[0] + b, p[1] + b, p[2] + b, p[3] + b), vol, 1e-13);
    const double s = s_d(rng);
    EXPECT_NEAR(signed_tet_volume(s * p[0], s * p[1], s * p[2], s * p[3]), s * s * s * vol,
                1e-13 * s * s * s);
  }
}

TEST(SignedTetVolume, MeshOverload) {
  TetMesh mesh;
  mesh.positions = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3(1, 1, 1)};
  mesh.tets = {{0, 1, 2, 3}, {0, 2, 1, 3}, {1, 2, 3, 4}};
  EXPECT_DOUBLE_EQ(signed_tet_volume(mesh, 0), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(signed_tet_volume(mesh, 1), -1.0 / 6.0);
  EXPECT_DOUBLE_EQ(signed_tet_volume(mesh, 2), 2.0 / 6.0);
}

// Face k excludes vertex k, and its right-hand normal points away from vertex k for every
// positively oriented tet.
TEST(TetFaces, OppositeVertexAndOutwardNormal) {
  for (int k = 0; k < 4; ++k) {
    const auto& f = kTetFaces[static_cast<std::size_t>(k)];
    std::set<int> s(f.begin(), f.end());
    EXPECT_EQ(s.size(), 3u);
    EXPECT_EQ(s.count(k), 0u);
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0;
  while (tested < 300) {
    std::array<Vec3, 4> p;
    for (Vec3& v : p) v = Vec3(u(rng), u(rng), u(rng));
    if (signed_tet_volume(p[0], p[1], p[2], p[3]) < 1e-3) continue;
    ++tested;
    for (int k = 0; k < 4; ++k) {
      const auto& f = kTetFaces[static_cast<std::size_t>(k)];
      const Vec3& a = p[static_cast<std::size_t>(f[0])];
      const Vec3& b = p[static_cast<std::size_t>(f[1])];
      const Vec3& c = p[static_cast<std::size_t>(f[2])];
      const Vec3 normal = (b - a).cross(c - a);
      EXPECT_GT(normal.dot((a + b + c) / 3.0 - p[static_cast<std::size_t>(k)]), 0.0);
    }
  }
}

TEST(TetFaceNeighbors, SingleTetHasNoNeighbors) {
  const auto nbrs = tet_face_neighbors({{0, 1, 2, 3}});
  ASSERT_EQ(nbrs.size(), 1u);
  EXPECT_EQ(nbrs[0], (std::array<std::int32_t, 4>{-1, -1, -1, -1}));
  EXPECT_EQ(boundary_faces(nbrs).size(), 4u);
  EXPECT_TRUE(tet_face_neighbors({}).empty());
}

TEST(TetFaceNeighbors, TwoTetsAcrossOneFace) {
  // Tet 1 = (1, 2, 3, 4) shares face (1, 2, 3) with tet 0; that face is opposite local vertex 0
  // of tet 0 and local vertex 3 of tet 1.
  const std::vector<Tet> tets = {{0, 1, 2, 3}, {1, 2, 3, 4}};
  const auto nbrs = tet_face_neighbors(tets);
  EXPECT_EQ(nbrs[0], (std::array<std::int32_t, 4>{1, -1, -1, -1}));
  EXPECT_EQ(nbrs[1], (std::array<std::int32_t, 4>{-1, -1, -1, 0}));
  expect_consistent_neighbors(tets, nbrs);
  const auto boundary = boundary_faces(nbrs);
  ASSERT_EQ(boundary.size(), 6u);
  for (const BoundaryFace& b : boundary) {
    EXPECT_FALSE(b.tet == 0 && b.local_face == 0);
    EXPECT_FALSE(b.tet == 1 && b.local_face == 3);
  }
}

TEST(TetFaceNeighbors, FiveTetCube) {
  // Unit cube (vertex index = x + 2y + 4z) as a central tet and four corner tets.
  TetMesh mesh;
  mesh.positions = test::cube().positions;
  mesh.tets = {{0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}};
  orient_positively(&mesh);
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    EXPECT_GT(signed_tet_volume(mesh, t), 0.0);
    total += signed_tet_volume(mesh, t);
  }
  EXPECT_NEAR(total, 1.0, 1e-15);
  const auto nbrs = tet_face_neighbors(mesh.tets);
  expect_consistent_neighbors(mesh.tets, nbrs);
  // The central tet touches every corner tet; each corner touches only the centre, across the
  // face opposite its corner vertex.
  std::set<std::int32_t> around_centre(nbrs[0].begin(), nbrs[0].end());
  EXPECT_EQ(around_centre, (std::set<std::int32_t>{1, 2, 3, 4}));
  const std::array<std::int32_t, 5> corner_vertex = {-1, 1, 2, 4, 7};
  for (std::size_t t = 1; t < 5; ++t) {
    int inner = 0;
    for (int f = 0; f < 4; ++f) {
      const std::int32_t n = nbrs[t][static_cast<std::size_t>(f)];
      if (n < 0) continue;
      ++inner;
      EXPECT_EQ(n, 0);
      EXPECT_EQ(mesh.tets[t][static_cast<std::size_t>(f)], corner_vertex[t]);
    }
    EXPECT_EQ(inner, 1);
  }
  EXPECT_EQ(boundary_faces(nbrs).size(), 12u);  // 6 cube faces, 2 triangles each
}

TEST(TetFaceNeighbors, KuhnGrids) {
  for (int n = 1; n <= 3; ++n) {
    const TetMesh grid = test::kuhn_grid(n, n, n, Vec3::Zero(), 1.0);
    ASSERT_EQ(grid.tets.size(), static_cast<std::size_t>(6 * n * n * n));
    const auto nbrs = tet_face_neighbors(grid.tets);
    expect_consistent_neighbors(grid.tets, nbrs);
    // Conforming: only the faces on the outer surface are boundary faces.
    EXPECT_EQ(boundary_faces(nbrs).size(), static_cast<std::size_t>(6 * 2 * n * n));
  }
}

TEST(TetFaceNeighborsDeathTest, FaceSharedByThreeTetsAborts) {
  const std::vector<Tet> tets = {{0, 1, 2, 3}, {0, 1, 2, 4}, {2, 1, 0, 5}};
  EXPECT_DEATH((void)tet_face_neighbors(tets), "more than two tets");
}

TEST(TryTetFaceNeighbors, AgreesWithTetFaceNeighborsOrReportsBrokenMesh) {
  const TetMesh grid = test::kuhn_grid(2, 3, 2, Vec3::Zero(), 0.5);
  std::vector<std::array<std::int32_t, 4>> nbrs = {{7, 7, 7, 7}};  // overwritten
  ASSERT_TRUE(try_tet_face_neighbors(grid.tets, &nbrs));
  EXPECT_EQ(nbrs, tet_face_neighbors(grid.tets));
  ASSERT_TRUE(try_tet_face_neighbors({}, &nbrs));
  EXPECT_TRUE(nbrs.empty());
  // Three tets on one face, and a copy of an interior tet.
  EXPECT_FALSE(try_tet_face_neighbors({{0, 1, 2, 3}, {0, 1, 2, 4}, {2, 1, 0, 5}}, &nbrs));
  std::vector<Tet> with_copy = grid.tets;
  with_copy.push_back(with_copy[10]);
  EXPECT_FALSE(try_tet_face_neighbors(with_copy, &nbrs));
  // Two copies of a lone tet are a (degenerate) pair, not a broken mesh.
  EXPECT_TRUE(try_tet_face_neighbors({{0, 1, 2, 3}, {0, 1, 2, 3}}, &nbrs));
}

TEST(SortedFaceKey, PermutationInvariantAndInjective) {
  const std::uint64_t k = sorted_face_key(3, 7, 11);
  EXPECT_EQ(sorted_face_key(7, 3, 11), k);
  EXPECT_EQ(sorted_face_key(11, 7, 3), k);
  EXPECT_EQ(sorted_face_key(3, 11, 7), k);
  std::mt19937 rng(9);
  std::uniform_int_distribution<std::int32_t> v((1 << 21) - 40, (1 << 21) - 1);
  std::set<std::uint64_t> keys;
  std::set<std::array<std::int32_t, 3>> faces;
  for (int i = 0; i < 2000; ++i) {
    std::array<std::int32_t, 3> f = {v(rng), v(rng), v(rng)};
    const std::uint64_t key = sorted_face_key(f[0], f[1], f[2]);
    std::sort(f.begin(), f.end());
    faces.insert(f);
    keys.insert(key);
    EXPECT_LT(key, 1ull << 63);
  }
  EXPECT_EQ(keys.size(), faces.size());
  EXPECT_NE(sorted_face_key(0, 0, 1), sorted_face_key(0, 1, 1));
  EXPECT_NE(sorted_face_key(0, 1, 2), sorted_face_key(0, 1, 3));
}

TEST(SortedFaceKeyDeathTest, OutOfRangeIndicesAbort) {
  EXPECT_DEATH((void)sorted_face_key(-1, 2, 3), "HOI_CHECK");
  EXPECT_DEATH((void)sorted_face_key(1, 2, 1 << 21), "HOI_CHECK");
}

}  // namespace
}  // namespace hoi::geo
