#include "preprocess/harmonic_map.h"

#include <gtest/gtest.h>

#include <random>

#include "preprocess/build_map.h"
#include "preprocess/interaction_space.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

TEST(Stiffness, GradientFormEqualsCotangentFormula) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<Vec3, 4> p;
    for (Vec3& q : p) q = Vec3(u(rng), u(rng), u(rng));
    if (std::abs(geo::signed_tet_volume(p[0], p[1], p[2], p[3])) < 1e-3) continue;
    geo::TetMesh m{{p[0], p[1], p[2], p[3]}, {{0, 1, 2, 3}}};
    const Eigen::MatrixXd k = Eigen::MatrixXd(stiffness_matrix(m));
    const Eigen::Matrix4d cot = cotangent_local_stiffness(p[0], p[1], p[2], p[3]);
    EXPECT_LT((k - cot).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + cot.cwiseAbs().maxCoeff()))
        << "trial " << trial;
  }
}

// A small closed domain: the interaction space around a box, full-ball mode.
InteractionSpace box_space() {
  const geo::TriMesh box = test::subdivided_box(Vec3(-0.2, -0.1, -0.15), Vec3(0.2, 0.3, 0.15), 3);
  InteractionSpaceOptions opt;
  opt.outer_radius_m = 1.0;
  auto space = build_interaction_space(box, box, opt);
  EXPECT_TRUE(space.ok()) << space.status().to_string();
  return std::move(space).value();
}

TEST(Stiffness, SymmetricRowsSumToZeroPositiveSemidefinite) {
  const InteractionSpace space = box_space();
  const Eigen::SparseMatrix<double> k = stiffness_matrix(space.mesh);
  const Eigen::SparseMatrix<double> kt = k.transpose();
  EXPECT_LT((k - kt).norm(), 1e-12 * k.norm());
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(k.rows());
  EXPECT_LT((k * ones).cwiseAbs().maxCoeff(), 1e-10);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd x(k.rows());
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = n(rng);
    EXPECT_GE(x.dot(k * x), -1e-9);
  }
}

FixedMask boundary_mask(const InteractionSpace& space, bool floor_slides) {
  FixedMask fixed;
  const std::size_t nv = space.mesh.positions.size();
  for (auto& m : fixed) m.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint8_t f = space.vertex_flags[v];
    if (f & (map::kVertexInner | map::kVertexOuter)) {
      fixed[0][v] = fixed[1][v] = fixed[2][v] = 1;
    } else if ((f & map::kVertexFloor) && floor_slides) {
      fixed[1][v] = 1;
    }
  }
  return fixed;
}

TEST(Harmonic, LinearPrecisionFullBall) {
  const InteractionSpace space = box_space();
  Mat3 a;
  a << 1.2, 0.1, -0.05, 0.02, 0.9, 0.1, -0.1, 0.05, 1.1;
  const Vec3 b(0.3, -0.2, 0.1);
  std::vector<Vec3> values(space.mesh.positions.size());
  for (std::size_t v = 0; v < values.size(); ++v) values[v] = a * space.mesh.positions[v] + b;
  const FixedMask fixed = boundary_mask(space, false);
  std::vector<Vec3> given = values;
  for (std::size_t v = 0; v < given.size(); ++v) {
    if (!fixed[0][v]) given[v] = Vec3::Zero();  // free values must be ignored
  }
  HarmonicSummary summary;
  auto solved = solve_harmonic(stiffness_matrix(space.mesh), fixed, given, &summary);
  ASSERT_TRUE(solved.ok()) << solved.status().to_string();
  EXPECT_EQ(summary.factorizations, 1);
  int interior = 0;
  for (std::size_t v = 0; v < values.size(); ++v) {
    if (!fixed[0][v]) ++interior;
    EXPECT_LT(((*solved)[v] - values[v]).norm(), 1e-9) << "vertex " << v;
  }
  EXPECT_GT(interior, 50);
}

TEST(Harmonic, LinearPrecisionFloorSliding) {
  // Floor mode: an affine map that keeps the floor (y' depends on y only) is reproduced,
  // floor vertices included, although only their y is prescribed.
  const geo::TriMesh box = test::subdivided_box(Vec3(-0.2, 0.0, -0.15), Vec3(0.2, 0.4, 0.15), 3);
  InteractionSpaceOptions opt;
  opt.floor_mode = true;
  opt.outer_radius_m = 1.2;
  auto space = build_interaction_space(box, box, opt);
  ASSERT_TRUE(space.ok()) << space.status().to_string();
  Mat3 a;
  a << 1.1, 0.0, 0.2, 0.0, 0.8, 0.0, -0.1, 0.0, 0.95;
  const Vec3 b(0.05, 0.0, -0.03);
  std::vector<Vec3> values(space->mesh.positions.size());
  for (std::size_t v = 0; v < values.size(); ++v) values[v] = a * space->mesh.positions[v] + b;
  const FixedMask fixed = boundary_mask(*space, true);
  HarmonicSummary summary;
  auto solved = solve_harmonic(stiffness_matrix(space->mesh), fixed, values, &summary);
  ASSERT_TRUE(solved.ok());
  EXPECT_EQ(summary.factorizations, 2);
  int sliding = 0;
  for (std::size_t v = 0; v < values.size(); ++v) {
    if (fixed[1][v] && !fixed[0][v]) ++sliding;
    EXPECT_LT(((*solved)[v] - values[v]).norm(), 1e-9) << "vertex " << v;
  }
  EXPECT_GT(sliding, 20);
}

TEST(Harmonic, SingularSystemIsAnError) {
  geo::TetMesh m{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}, {{0, 1, 2, 3}}};
  FixedMask fixed;
  for (auto& f : fixed) f.assign(4, 0);
  auto solved = solve_harmonic(stiffness_matrix(m), fixed, m.positions);
  EXPECT_FALSE(solved.ok());
}

}  // namespace
}  // namespace hoi::pre
