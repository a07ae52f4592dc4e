#pragma once
/// \file
/// Levenberg–Marquardt for a least-squares problem that assembles its own Gauss–Newton
/// system (H = JᵀJ and g = Jᵀr; the Retargeter builds them block-sparsely from per-joint
/// blocks). The algorithm of ceres::TinySolver: damping scaled by H's clamped diagonal
/// (Marquardt), a step accepted when it lowers the cost and the gain ratio ρ > 0, Nielsen's
/// damping update (μ ← μ·max(⅓, 1 − (2ρ − 1)³) on success, μ ← μ·ν, ν ← 2ν on failure).
/// All storage is sized at construction: solve() never allocates.
///
/// A Problem provides, with cost = ½Σr²:
/// - `double linearize()`: the cost at the current point, after which `hessian()` and
///   `gradient()` (const Eigen::MatrixXd& / const Eigen::VectorXd&) hold H and g there;
/// - `double try_step(const Eigen::VectorXd& delta)`: the cost at current ⊕ delta (the
///   candidate);
/// - `void accept()`: the candidate becomes the current point.
/// After solve() the problem's current point is the solution and its last
/// linearize() was there.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/retarget/options.h"

namespace hoi::retarget {

struct LmSummary {
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  /// False when a cost or a step was not finite (the point is then not a solution).
  bool ok = false;
};

class LmSolver {
 public:
  explicit LmSolver(int num_parameters) { resize(num_parameters); }

  void resize(int n) {
    h_reg_.setZero(n, n);
    delta_.setZero(n);
    hd_.setZero(n);
    ldlt_.compute(Eigen::MatrixXd::Identity(n, n));  // sizes the factorization's storage
  }

  template <class Problem>
  LmSummary solve(Problem& problem, const LmOptions& o, int max_iterations) {
    LmSummary s;
    double cost = problem.linearize();
    s.initial_cost = cost;
    bool ok = std::isfinite(cost);
    double mu = o.initial_damping;
    double nu = 2.0;
    int it = 0;
    for (; ok && it < max_iterations; ++it) {
      const Eigen::MatrixXd& h = problem.hessian();
      const Eigen::VectorXd& g = problem.gradient();
      if (g.template lpNorm<Eigen::Infinity>() < o.gradient_tolerance || cost < o.cost_tolerance) {
        break;
      }
      bool accepted = false;
      double new_cost = cost;
      for (int attempt = 0; attempt < o.max_attempts && !accepted; ++attempt) {
        h_reg_ = h;
        for (Eigen::Index i = 0; i < h.rows(); ++i) {
          h_reg_(i, i) += mu * std::clamp(h(i, i), o.min_diagonal, o.max_diagonal);
        }
        ldlt_.compute(h_reg_);
        delta_ = ldlt_.solve(g);
        delta_ = -delta_;
        if (!delta_.allFinite()) {
          ok = false;
          break;
        }
        new_cost = problem.try_step(delta_);
        hd_.noalias() = h * delta_;  // into preallocated storage: no temporary
        const double model = -(g.dot(delta_) + 0.5 * delta_.dot(hd_));
        const double rho = (cost - new_cost) / std::max(model, 1e-300);
        if (std::isfinite(new_cost) && new_cost < cost && rho > 0) {
          accepted = true;
          mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
          nu = 2.0;
        } else {
          mu *= nu;
          nu *= 2.0;
        }
      }
      if (!accepted) break;
      problem.accept();
      const double change = cost - new_cost;
      cost = problem.linearize();
      if (change < o.relative_decrease_tolerance * cost || delta_.norm() < o.step_tolerance) {
        ++it;
        break;
      }
    }
    s.iterations = it;
    s.final_cost = cost;
    s.ok = ok && std::isfinite(cost);
    return s;
  }

 private:
  Eigen::MatrixXd h_reg_;
  Eigen::VectorXd delta_, hd_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace hoi::retarget
