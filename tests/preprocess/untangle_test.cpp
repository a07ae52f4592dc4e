#include "preprocess/untangle.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "preprocess/interaction_space.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

// An independent implementation of the Garanzha et al. energy over ceres::Jet, the oracle
// for the analytic gradient.
template <typename T>
T energy_oracle(const Eigen::Matrix<T, 3, 3>& j, double eps, double theta) {
  const T det = j.determinant();
  // χ = (D + sqrt(ε² + D²)) / 2; for D < 0 as ε² / (2 (sqrt(ε² + D²) - D)), the same number
  // without the cancellation that costs the direct sum its digits when |D| >> ε (at D = -1.5,
  // ε = 1e-3 the direct sum was off by 3.5e-9 relative).
  const T root = sqrt(T(eps * eps) + det * det);
  const T chi = det >= T(0.0) ? (det + root) / T(2.0) : T(eps * eps) / (T(2.0) * (root - det));
  const T tr = (j.transpose() * j).trace();
  return T(1.0 - theta) * tr / pow(chi, T(2.0 / 3.0)) + T(theta) * (det * det + T(1.0)) / chi;
}

TEST(UntangleEnergy, GradientMatchesAutodiff) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  using Jet = ceres::Jet<double, 9>;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Matrix3d j;
    for (int k = 0; k < 9; ++k) j(k / 3, k % 3) = u(rng);
    const double eps = trial % 3 == 0 ? 1e-3 : 0.5;
    const double theta = trial % 2 == 0 ? 0.5 : 0.2;
    Eigen::Matrix<Jet, 3, 3> jj;
    for (int k = 0; k < 9; ++k) jj(k / 3, k % 3) = Jet(j(k / 3, k % 3), k);
    const Jet e = energy_oracle(jj, eps, theta);
    Eigen::Matrix3d grad;
    const double value = untangle_tet_energy(j, eps, theta, &grad);
    EXPECT_NEAR(value, e.a, 1e-9 * (1 + std::abs(e.a)));
    for (int k = 0; k < 9; ++k) {
      EXPECT_NEAR(grad(k / 3, k % 3), e.v[k], 1e-7 * (1 + std::abs(e.v[k]))) << "trial " << trial;
    }
  }
}

TEST(UntangleEnergy, IdentityIsTheMinimumOfTheVolumeTerm) {
  Eigen::Matrix3d g;
  const double e = untangle_tet_energy(Eigen::Matrix3d::Identity(), 1e-9, 0.5, &g);
  EXPECT_NEAR(e, 0.5 * 3.0 + 0.5 * 2.0, 1e-6);
  EXPECT_LT(g.norm(), 1e-6);
}

// The interaction space of a subdivided box inside a 1 m ball, the untangling tests' mesh.
Result<InteractionSpace> box_space() {
  const geo::TriMesh box = test::subdivided_box(Vec3(-0.2, -0.1, -0.15), Vec3(0.2, 0.3, 0.15), 3);
  InteractionSpaceOptions opt;
  opt.outer_radius_m = 1.0;
  opt.max_tet_volume_m3 = 0.002;
  return build_interaction_space(box, box, opt);
}

TEST(Untangle, RemovesAFoldAndKeepsFixedCoordinates) {
  auto space = box_space();
  ASSERT_TRUE(space.ok());
  const std::size_t nv = space->mesh.positions.size();
  FixedMask fixed;
  for (auto& m : fixed) m.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (space->vertex_flags[v]) fixed[0][v] = fixed[1][v] = fixed[2][v] = 1;
  }
  // Fold the map: push free vertices near the box through it.
  std::vector<Vec3> positions = space->mesh.positions;
  int moved = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (fixed[0][v]) continue;
    const Vec3& p = positions[v];
    if (p.norm() < 0.6) {
      positions[v] = -0.3 * p;
      ++moved;
    }
  }
  ASSERT_GT(moved, 10);
  const std::vector<Vec3> before = positions;
  const UntangleSummary s = untangle(space->mesh, fixed, &positions);
  EXPECT_GT(s.inverted_before, 0);
  EXPECT_EQ(s.inverted_after, 0);
  EXPECT_GT(s.min_det_after, 0.0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (fixed[0][v]) {
      EXPECT_EQ(positions[v], before[v]) << "fixed vertex " << v << " moved";
    }
  }
  const std::vector<double> dets = jacobian_determinants(space->mesh, positions);
  for (double d : dets) EXPECT_GT(d, 0.0);
}

// An inverted tet with every vertex fixed cannot be untangled exactly (the hard phase leaves
// it); with slack on the box's vertices the fold-free stage moves them as little as it can.
TEST(Untangle, SlackLetsFixedVerticesGiveWayOnlyWhereNeeded) {
  auto space = box_space();
  ASSERT_TRUE(space.ok());
  const std::size_t nv = space->mesh.positions.size();
  const std::size_t ni = space->inner_target.size();
  FixedMask fixed, slack;
  for (auto& m : fixed) m.assign(nv, 0);
  for (auto& m : slack) m.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (space->vertex_flags[v]) fixed[0][v] = fixed[1][v] = fixed[2][v] = 1;
    if (v < ni) slack[0][v] = slack[1][v] = slack[2][v] = 1;
  }
  // Push one box vertex deep into the box, well past the opposite side of its tets.
  std::vector<Vec3> positions = space->mesh.positions;
  std::size_t corner = 0;
  for (std::size_t v = 1; v < ni; ++v) {
    if (positions[v].sum() > positions[corner].sum()) corner = v;
  }
  positions[corner] -= Vec3(0.15, 0.15, 0.15);
  const std::vector<Vec3> before = positions;
  std::vector<Vec3> hard = positions;
  UntangleOptions hard_options;
  hard_options.time_limit_s = 5.0;
  const UntangleSummary h = untangle(space->mesh, fixed, &hard, hard_options);
  ASSERT_GT(h.inverted_before, 0);
  EXPECT_GT(h.unfixable, 0);
  EXPECT_GT(h.inverted_after, 0);
  EXPECT_FALSE(h.slack_used);

  UntangleOptions options;
  options.time_limit_s = 30.0;
  const UntangleSummary s = untangle(space->mesh, fixed, &positions, options, &slack);
  EXPECT_TRUE(s.slack_used);
  EXPECT_EQ(s.inverted_after, 0);
  EXPECT_GT(s.min_det_after, 0.0);
  EXPECT_EQ(s.slack_candidates, static_cast<int>(ni));
  EXPECT_GT(s.slack_vertices, 0);
  EXPECT_GT(s.slack_max_m, 0.0);
  EXPECT_LT(s.slack_max_m, Vec3(0.15, 0.15, 0.15).norm());  // less than the push
  double max_move = 0.0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (v >= ni && fixed[0][v]) {
      EXPECT_EQ(positions[v], before[v]) << "outer vertex " << v << " moved";
    }
    if (v < ni) max_move = std::max(max_move, (positions[v] - before[v]).norm());
  }
  EXPECT_DOUBLE_EQ(max_move, s.slack_max_m);
  // Box vertices far from the pushed corner barely move (slack is local).
  int far = 0;
  double far_move = 0.0;
  for (std::size_t v = 0; v < ni; ++v) {
    if ((before[v] - before[corner]).norm() < 0.3) continue;
    ++far;
    far_move = std::max(far_move, (positions[v] - before[v]).norm());
  }
  EXPECT_GT(far, 0);
  EXPECT_LT(far_move, 0.1 * s.slack_max_m) << "far vertices moved " << far_move;
  for (double d : jacobian_determinants(space->mesh, positions)) EXPECT_GT(d, 0.0);
}

TEST(Untangle, NothingToDoLeavesPositionsUnchanged) {
  const geo::TriMesh box = test::box_mesh(Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1));
  auto space = build_interaction_space(box, box, {.outer_radius_m = 0.5});
  ASSERT_TRUE(space.ok());
  FixedMask fixed;
  for (auto& m : fixed) m.assign(space->mesh.positions.size(), 0);
  std::vector<Vec3> positions = space->mesh.positions;
  const UntangleSummary s = untangle(space->mesh, fixed, &positions);
  EXPECT_EQ(s.inverted_before, 0);
  EXPECT_EQ(positions, space->mesh.positions);
}

}  // namespace
}  // namespace hoi::pre
