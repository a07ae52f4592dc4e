// LmSolver (core/retarget/lm_solver.h) on problems with known minima: Rosenbrock's valley as
// least squares, an exponential fit to exact data, a linear problem it must solve in a few steps;
// and what it reports when a cost is not finite or the iterations run out.
#include "core/retarget/lm_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

namespace hoi::retarget {
namespace {

// A dense least-squares problem: residuals and Jacobian of the parameters x.
struct Dense {
  using Fn = std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j)>;
  Fn fn;
  Eigen::VectorXd x, candidate, r, g;
  Eigen::MatrixXd j, h;
  int evaluations = 0;

  Dense(Fn f, Eigen::VectorXd start) : fn(std::move(f)), x(std::move(start)) {}
  double cost_at(const Eigen::VectorXd& at, bool linearize) {
    ++evaluations;
    fn(at, &r, &j);
    if (linearize) {
      h = j.transpose() * j;
      g = j.transpose() * r;
    }
    return 0.5 * r.squaredNorm();
  }
  double linearize() { return cost_at(x, true); }
  const Eigen::MatrixXd& hessian() const { return h; }
  const Eigen::VectorXd& gradient() const { return g; }
  double try_step(const Eigen::VectorXd& delta) {
    candidate = x + delta;
    return cost_at(candidate, false);
  }
  void accept() { x = candidate; }
};

Dense rosenbrock() {
  Eigen::VectorXd start(2);
  start << -1.2, 1.0;
  return Dense(
      [](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
        r->resize(2);
        *r << 10 * (x[1] - x[0] * x[0]), 1 - x[0];
        j->resize(2, 2);
        *j << -20 * x[0], 10, -1, 0;
      },
      start);
}

TEST(LmSolver, FindsRosenbrocksMinimum) {
  Dense p = rosenbrock();
  LmSolver lm(2);
  LmOptions o;
  const LmSummary s = lm.solve(p, o, 200);
  EXPECT_TRUE(s.ok);
  EXPECT_NEAR(p.x[0], 1.0, 1e-6);
  EXPECT_NEAR(p.x[1], 1.0, 1e-6);
  EXPECT_LT(s.final_cost, 1e-12);
  EXPECT_NEAR(s.initial_cost, 0.5 * (4.4 * 4.4 + 2.2 * 2.2), 1e-9);  // r = (−4.4, 2.2)
  EXPECT_GT(s.iterations, 1);
  EXPECT_LT(s.iterations, 200);
}

TEST(LmSolver, FitsAnExponentialToExactData) {
  // y = 2 e^{0.3 t} at t = 0..9, from a = 1, b = 0.
  Eigen::VectorXd start(2);
  start << 1.0, 0.0;
  Dense p(
      [](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
        r->resize(10);
        j->resize(10, 2);
        for (int t = 0; t < 10; ++t) {
          const double e = std::exp(x[1] * t);
          (*r)[t] = x[0] * e - 2.0 * std::exp(0.3 * t);
          (*j)(t, 0) = e;
          (*j)(t, 1) = x[0] * t * e;
        }
      },
      start);
  LmSolver lm(2);
  const LmSummary s = lm.solve(p, LmOptions(), 100);
  EXPECT_TRUE(s.ok);
  EXPECT_NEAR(p.x[0], 2.0, 1e-8);
  EXPECT_NEAR(p.x[1], 0.3, 1e-9);
}

TEST(LmSolver, SolvesALinearProblemInAFewSteps) {
  // r = A x − b (overdetermined): Gauss–Newton is exact, so each step leaves only the
  // damping's bias, which shrinks geometrically.
  Eigen::MatrixXd a(3, 2);
  a << 1, 2, 3, 4, 5, 7;
  Eigen::VectorXd b(3);
  b << 1, 2, 4;
  const Eigen::VectorXd exact = a.colPivHouseholderQr().solve(b);
  Dense p(
      [&](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
        *r = a * x - b;
        *j = a;
      },
      Eigen::VectorXd::Zero(2));
  LmSolver lm(2);
  const LmSummary s = lm.solve(p, LmOptions(), 50);
  EXPECT_TRUE(s.ok);
  EXPECT_LT((p.x - exact).norm(), 1e-8);
  EXPECT_LE(s.iterations, 6);
}

TEST(LmSolver, StopsAtTheIterationLimit) {
  Dense p = rosenbrock();
  LmSolver lm(2);
  const LmSummary s = lm.solve(p, LmOptions(), 1);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(s.iterations, 1);
  EXPECT_LT(s.final_cost, s.initial_cost);
}

TEST(LmSolver, ANonFiniteCostIsNotASolution) {
  Dense p(
      [](const Eigen::VectorXd&, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
        r->setConstant(1, std::numeric_limits<double>::quiet_NaN());
        j->setOnes(1, 1);
      },
      Eigen::VectorXd::Zero(1));
  LmSolver lm(1);
  const LmSummary s = lm.solve(p, LmOptions(), 10);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.iterations, 0);
}

TEST(LmSolver, AStepThatNeverLowersTheCostIsRefused) {
  // A Jacobian that points the wrong way: every step raises the cost, the damping grows over
  // max_attempts and the solver stops where it started.
  Dense p(
      [](const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
        r->setConstant(1, x[0] - 1.0);
        j->setConstant(1, 1, -1.0);
      },
      Eigen::VectorXd::Zero(1));
  LmSolver lm(1);
  LmOptions o;
  o.max_attempts = 5;
  const LmSummary s = lm.solve(p, o, 10);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_DOUBLE_EQ(p.x[0], 0.0);
  EXPECT_EQ(p.evaluations, 1 + 5);
}

}  // namespace
}  // namespace hoi::retarget
