#include "preprocess/untangle.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <thread>

namespace hoi::pre {
namespace {

// χ(D, ε) = (D + sqrt(ε² + D²)) / 2 given root = sqrt(ε² + D²), in the form without
// cancellation for D < 0 (there the sum of two nearly opposite numbers loses every digit once
// |D| >> ε).
double regularized_det(double det, double eps, double root) {
  return det >= 0.0 ? 0.5 * (det + root) : 0.5 * eps * eps / (root - det);
}

// Cofactor matrix: ∂det(J)/∂J.
Eigen::Matrix3d cofactor(const Eigen::Matrix3d& j) {
  Eigen::Matrix3d c;
  c.col(0) = j.col(1).cross(j.col(2));
  c.col(1) = j.col(2).cross(j.col(0));
  c.col(2) = j.col(0).cross(j.col(1));
  return c;
}

// The optimisation problem restricted to a set of free coordinates. Evaluation scatters the
// variables into a full position array, runs over the involved tets reading positions
// directly, and gathers the per-vertex gradient back into the variables.
class Problem {
 public:
  /// `anchor_weight` and `anchor_home` (optional, per vertex; the slack phase): a free vertex
  /// with weight w > 0 adds w ||p - home||² to the energy.
  Problem(const geo::TetMesh& reference, const std::vector<Vec3>& positions,
          const std::vector<std::array<std::int32_t, 3>>& dof_of_vertex,
          const std::vector<std::int32_t>& tets, double theta,
          const std::vector<double>* anchor_weight = nullptr,
          const std::vector<Vec3>* anchor_home = nullptr)
      : ref_(reference),
        dof_(dof_of_vertex),
        theta_(theta),
        work_(positions),
        grad_(positions.size(), Vec3::Zero()) {
    tets_.reserve(tets.size());
    inverse_.reserve(tets.size());
    for (std::int32_t ti : tets) {
      const geo::Tet& t = ref_.tets[static_cast<std::size_t>(ti)];
      Eigen::Matrix3d d;
      for (int k = 0; k < 3; ++k) {
        d.col(k) = ref_.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k) + 1])] -
                   ref_.positions[static_cast<std::size_t>(t[0])];
      }
      tets_.push_back(t);
      inverse_.push_back(d.inverse());
    }
    // Threads pay off on large regions only (a thread start costs tens of microseconds).
    const std::size_t hw = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t threads = tets_.size() >= 8192 ? std::min<std::size_t>(hw, 4) : 1;
    extra_grad_.assign(threads - 1, std::vector<Vec3>(positions.size(), Vec3::Zero()));
    partial_.assign(threads, 0.0);
    for (std::size_t v = 0; v < dof_.size(); ++v) {
      const auto& d = dof_[v];
      if (d[0] >= 0 || d[1] >= 0 || d[2] >= 0) {
        free_vertices_.push_back(static_cast<std::int32_t>(v));
        if (anchor_weight != nullptr && (*anchor_weight)[v] > 0.0) {
          anchors_.push_back(
              {static_cast<std::int32_t>(v), (*anchor_weight)[v], (*anchor_home)[v]});
        }
      }
    }
  }

  Vec3 position(const Eigen::VectorXd& x, std::int32_t v) const {
    Vec3 p = work_[static_cast<std::size_t>(v)];
    for (int c = 0; c < 3; ++c) {
      const std::int32_t d = dof_[static_cast<std::size_t>(v)][static_cast<std::size_t>(c)];
      if (d >= 0) p[c] = x[d];
    }
    return p;
  }

  double min_det(const Eigen::VectorXd& x, int* inverted) {
    scatter(x);
    double m = std::numeric_limits<double>::infinity();
    int n = 0;
    for (std::size_t i = 0; i < tets_.size(); ++i) {
      const double det = jacobian(i).determinant();
      m = std::min(m, det);
      n += det <= 0.0 ? 1 : 0;
    }
    if (inverted != nullptr) *inverted = n;
    return m;
  }

  double energy(const Eigen::VectorXd& x, double eps, Eigen::VectorXd* grad) {
    scatter(x);
    double e = 0.0;
    for (const Anchor& a : anchors_)
      e += a.weight * (work_[static_cast<std::size_t>(a.vertex)] - a.home).squaredNorm();
    // The tets in `threads_` contiguous ranges, each with its own gradient buffer; the sum
    // order is fixed, so the result does not depend on scheduling.
    const std::size_t nthreads = extra_grad_.size() + 1;
    auto range = [&](std::size_t k) {
      std::vector<Vec3>& g = k == 0 ? grad_ : extra_grad_[k - 1];
      if (grad != nullptr) {
        for (std::int32_t v : free_vertices_) g[static_cast<std::size_t>(v)].setZero();
      }
      double sum = 0.0;
      const std::size_t begin = tets_.size() * k / nthreads,
                        end = tets_.size() * (k + 1) / nthreads;
      for (std::size_t i = begin; i < end; ++i) {
        if (grad == nullptr) {
          sum += untangle_tet_energy(jacobian(i), eps, theta_, nullptr);
          continue;
        }
        Eigen::Matrix3d de_dj;
        sum += untangle_tet_energy(jacobian(i), eps, theta_, &de_dj);
        // J = D2 A, so dE/dD2 = dE/dJ Aᵀ; column k is the gradient for vertex k+1, and vertex
        // 0 takes minus their sum. Fixed vertices accumulate too; they are never gathered.
        const Eigen::Matrix3d de_dd = de_dj * inverse_[i].transpose();
        const geo::Tet& t = tets_[i];
        g[static_cast<std::size_t>(t[0])] -= de_dd.rowwise().sum();
        for (int c = 0; c < 3; ++c)
          g[static_cast<std::size_t>(t[static_cast<std::size_t>(c) + 1])] += de_dd.col(c);
      }
      partial_[k] = sum;
    };
    if (nthreads > 1) {
      std::vector<std::thread> pool;
      pool.reserve(nthreads - 1);
      for (std::size_t k = 1; k < nthreads; ++k) pool.emplace_back(range, k);
      range(0);
      for (std::thread& t : pool) t.join();
    } else {
      range(0);
    }
    for (std::size_t k = 0; k < nthreads; ++k) e += partial_[k];
    if (grad == nullptr) return e;
    for (const std::vector<Vec3>& g : extra_grad_) {
      for (std::int32_t v : free_vertices_)
        grad_[static_cast<std::size_t>(v)] += g[static_cast<std::size_t>(v)];
    }
    for (const Anchor& a : anchors_) {
      grad_[static_cast<std::size_t>(a.vertex)] +=
          2.0 * a.weight * (work_[static_cast<std::size_t>(a.vertex)] - a.home);
    }
    grad->resize(x.size());
    for (std::int32_t v : free_vertices_) {
      const auto& d = dof_[static_cast<std::size_t>(v)];
      for (int c = 0; c < 3; ++c) {
        if (d[static_cast<std::size_t>(c)] >= 0)
          (*grad)[d[static_cast<std::size_t>(c)]] = grad_[static_cast<std::size_t>(v)][c];
      }
    }
    return e;
  }

 private:
  void scatter(const Eigen::VectorXd& x) {
    for (std::int32_t v : free_vertices_) work_[static_cast<std::size_t>(v)] = position(x, v);
  }

  Eigen::Matrix3d jacobian(std::size_t i) const {
    const geo::Tet& t = tets_[i];
    const Vec3& q0 = work_[static_cast<std::size_t>(t[0])];
    Eigen::Matrix3d d;
    for (int k = 0; k < 3; ++k)
      d.col(k) = work_[static_cast<std::size_t>(t[static_cast<std::size_t>(k) + 1])] - q0;
    return d * inverse_[i];
  }

  struct Anchor {
    std::int32_t vertex;
    double weight;
    Vec3 home;
  };
  const geo::TetMesh& ref_;
  std::vector<Anchor> anchors_;
  const std::vector<std::array<std::int32_t, 3>>& dof_;
  double theta_;
  std::vector<geo::Tet> tets_;            // the tets touching a free coordinate
  std::vector<Eigen::Matrix3d> inverse_;  // inverse of each tet's M1 edge matrix
  std::vector<std::int32_t> free_vertices_;
  std::vector<Vec3> work_;  // current positions of all vertices, stored here to avoid
                            // allocating in every evaluation
  std::vector<Vec3> grad_;  // per-vertex gradient accumulator, likewise
  std::vector<std::vector<Vec3>> extra_grad_;  // one more per extra thread
  std::vector<double> partial_;
};

// Limited-memory BFGS (Nocedal & Wright, Alg. 7.4) with a backtracking Armijo line search.
// Returns the number of iterations.
int minimize_lbfgs(Problem& problem, double eps, Eigen::VectorXd* x, int max_iterations,
                   int history, double relative_tolerance, int* evaluations) {
  Eigen::VectorXd g;
  double f = problem.energy(*x, eps, &g);
  ++*evaluations;
  std::deque<Eigen::VectorXd> s_hist;
  std::deque<Eigen::VectorXd> y_hist;
  std::deque<double> rho_hist;
  Eigen::VectorXd x_new;
  Eigen::VectorXd g_new;
  int it = 0;
  for (; it < max_iterations; ++it) {
    // Two-loop recursion for d = -H g.
    Eigen::VectorXd q = g;
    std::vector<double> alpha(s_hist.size());
    for (int k = static_cast<int>(s_hist.size()) - 1; k >= 0; --k) {
      alpha[static_cast<std::size_t>(k)] =
          rho_hist[static_cast<std::size_t>(k)] * s_hist[static_cast<std::size_t>(k)].dot(q);
      q -= alpha[static_cast<std::size_t>(k)] * y_hist[static_cast<std::size_t>(k)];
    }
    double gamma = 1.0;
    if (!s_hist.empty()) {
      gamma = s_hist.back().dot(y_hist.back()) / y_hist.back().squaredNorm();
    } else {
      gamma = 1e-3 / std::max(g.lpNorm<Eigen::Infinity>(), 1e-12);
    }
    Eigen::VectorXd d = gamma * q;
    for (std::size_t k = 0; k < s_hist.size(); ++k) {
      const double beta = rho_hist[k] * y_hist[k].dot(d);
      d += (alpha[k] - beta) * s_hist[k];
    }
    d = -d;
    double slope = g.dot(d);
    if (slope >= 0.0) {  // not a descent direction: restart from steepest descent
      s_hist.clear();
      y_hist.clear();
      rho_hist.clear();
      d = -g * (1e-3 / std::max(g.lpNorm<Eigen::Infinity>(), 1e-12));
      slope = g.dot(d);
    }
    double step = 1.0;
    double f_new = 0.0;
    bool accepted = false;
    for (int ls = 0; ls < 40; ++ls) {
      x_new = *x + step * d;
      f_new = problem.energy(x_new, eps, &g_new);
      ++*evaluations;
      if (std::isfinite(f_new) && f_new <= f + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) break;
    const Eigen::VectorXd s = x_new - *x;
    const Eigen::VectorXd y = g_new - g;
    const double sy = s.dot(y);
    *x = x_new;
    const double f_old = f;
    f = f_new;
    g = g_new;
    if (sy > 1e-16) {
      s_hist.push_back(s);
      y_hist.push_back(y);
      rho_hist.push_back(1.0 / sy);
      if (static_cast<int>(s_hist.size()) > history) {
        s_hist.pop_front();
        y_hist.pop_front();
        rho_hist.pop_front();
      }
    }
    if (std::abs(f_old - f) <= relative_tolerance * std::max(1.0, std::abs(f))) break;
    if (g.lpNorm<Eigen::Infinity>() <= 1e-10) break;
  }
  return it;
}

}  // namespace

Status UntangleOptions::validate() const {
  if (!(theta > 0.0 && theta < 1.0)) return invalid_argument("theta must lie in (0, 1)");
  if (max_outer_iterations < 1 || attempt_outer_iterations < 1 || max_lbfgs_iterations < 1 ||
      lbfgs_history < 1 || !(slack_weight >= 0) || !(slack_after_s >= 0)) {
    return invalid_argument("iteration counts must be positive");
  }
  if (initial_rings < 1) return invalid_argument("initial_rings must be >= 1");
  return {};
}

double untangle_tet_energy(const Eigen::Matrix3d& j, double eps, double theta,
                           Eigen::Matrix3d* d_energy_d_j) {
  const double det = j.determinant();
  const double root = std::sqrt(eps * eps + det * det);
  const double chi = regularized_det(det, eps, root);
  const double chi_prime = 0.5 * (1.0 + det / root);  // dχ/d det
  const double tr = j.squaredNorm();
  const double cbrt_chi = std::cbrt(chi);
  const double chi_23 = cbrt_chi * cbrt_chi;
  const double f_shape = tr / chi_23;
  const double f_volume = (det * det + 1.0) / chi;
  if (d_energy_d_j != nullptr) {
    const Eigen::Matrix3d cof = cofactor(j);
    const Eigen::Matrix3d d_shape =
        2.0 * j / chi_23 - (2.0 / 3.0) * f_shape / chi * chi_prime * cof;
    const Eigen::Matrix3d d_volume = (2.0 * det / chi - f_volume / chi * chi_prime) * cof;
    *d_energy_d_j = (1.0 - theta) * d_shape + theta * d_volume;
  }
  return (1.0 - theta) * f_shape + theta * f_volume;
}

std::vector<double> jacobian_determinants(const geo::TetMesh& reference,
                                          const std::vector<Vec3>& positions) {
  std::vector<double> dets(reference.tets.size());
  for (std::size_t t = 0; t < reference.tets.size(); ++t) {
    const geo::Tet& tet = reference.tets[t];
    const double v1 = geo::signed_tet_volume(reference, t);
    const double v2 = geo::signed_tet_volume(
        positions[static_cast<std::size_t>(tet[0])], positions[static_cast<std::size_t>(tet[1])],
        positions[static_cast<std::size_t>(tet[2])], positions[static_cast<std::size_t>(tet[3])]);
    dets[t] = v2 / v1;
  }
  return dets;
}

UntangleSummary untangle(const geo::TetMesh& reference, const FixedMask& fixed,
                         std::vector<Vec3>* positions, const UntangleOptions& options,
                         const FixedMask* slack) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  UntangleSummary summary;
  const std::size_t nv = reference.positions.size();
  const std::size_t nt = reference.tets.size();
  std::vector<double> dets = jacobian_determinants(reference, *positions);
  summary.min_det_before = dets.empty() ? 0.0 : *std::min_element(dets.begin(), dets.end());
  summary.inverted_before =
      static_cast<int>(std::count_if(dets.begin(), dets.end(), [](double d) { return d <= 0.0; }));
  summary.inverted_after = summary.inverted_before;
  summary.min_det_after = summary.min_det_before;
  if (summary.inverted_before == 0) return summary;
  for (std::size_t t = 0; t < nt; ++t) {
    if (dets[t] > 0.0) continue;
    bool all_fixed = true;
    for (std::int32_t v : reference.tets[t]) {
      const auto w = static_cast<std::size_t>(v);
      all_fixed = all_fixed && fixed[0][w] && fixed[1][w] && fixed[2][w];
    }
    summary.unfixable += all_fixed ? 1 : 0;
  }
  const bool slack_enabled = slack != nullptr && options.slack_weight > 0.0;
  if (summary.unfixable > 0 && options.stop_if_unfixable && !slack_enabled) {
    summary.seconds = elapsed();
    return summary;
  }

  // Vertex -> tets, for growing the free region ring by ring.
  std::vector<std::vector<std::int32_t>> vertex_tets(nv);
  for (std::size_t t = 0; t < nt; ++t) {
    for (std::int32_t v : reference.tets[t])
      vertex_tets[static_cast<std::size_t>(v)].push_back(static_cast<std::int32_t>(t));
  }
  // Slack weights: w / l² with l the mean length of the M1 tet edges at the vertex, so that moving
  // a slack vertex by one edge length costs `slack_weight`, whatever the mesh's scale.
  std::vector<double> anchor_weight;
  if (slack_enabled) {
    anchor_weight.assign(nv, 0.0);
    std::vector<double> length_sum(nv, 0.0);
    std::vector<int> length_count(nv, 0);
    for (const geo::Tet& t : reference.tets) {
      for (int a = 0; a < 4; ++a) {
        for (int b = a + 1; b < 4; ++b) {
          const auto va = static_cast<std::size_t>(t[static_cast<std::size_t>(a)]);
          const auto vb = static_cast<std::size_t>(t[static_cast<std::size_t>(b)]);
          const double l = (reference.positions[va] - reference.positions[vb]).norm();
          length_sum[va] += l;
          length_sum[vb] += l;
          ++length_count[va];
          ++length_count[vb];
        }
      }
    }
    for (std::size_t v = 0; v < nv; ++v) {
      const bool soft = (*slack)[0][v] || (*slack)[1][v] || (*slack)[2][v];
      if (soft && length_count[v] > 0) {
        const double l = length_sum[v] / length_count[v];
        const double scale =
            v < options.slack_weight_scale.size() ? options.slack_weight_scale[v] : 1.0;
        anchor_weight[v] = scale * options.slack_weight / std::max(l * l, 1e-18);
      }
    }
  }
  const std::vector<Vec3> home = *positions;

  // One attempt: free the coordinates within `rings` rings of the inverted tets (every
  // coordinate when rings >= 1000), slack coordinates too when `with_slack`, minimise, and
  // keep the result if it has fewer inverted tets than before.
  auto attempt = [&](int rings, bool with_slack, double time_limit, int max_outer) {
    std::vector<char> in_region(nv, 0);
    std::vector<std::int32_t> frontier;
    for (std::size_t t = 0; t < nt; ++t) {
      if (dets[t] > 0.0) continue;
      for (std::int32_t v : reference.tets[t]) {
        if (!in_region[static_cast<std::size_t>(v)]) {
          in_region[static_cast<std::size_t>(v)] = 1;
          frontier.push_back(v);
        }
      }
    }
    const bool global = rings >= 1000;
    for (int r = 0; r < rings && !frontier.empty() && !global; ++r) {
      std::vector<std::int32_t> next;
      for (std::int32_t v : frontier) {
        for (std::int32_t t : vertex_tets[static_cast<std::size_t>(v)]) {
          for (std::int32_t w : reference.tets[static_cast<std::size_t>(t)]) {
            if (!in_region[static_cast<std::size_t>(w)]) {
              in_region[static_cast<std::size_t>(w)] = 1;
              next.push_back(w);
            }
          }
        }
      }
      frontier.swap(next);
    }
    if (global) std::fill(in_region.begin(), in_region.end(), 1);
    std::vector<std::array<std::int32_t, 3>> dof(nv, {-1, -1, -1});
    std::int32_t ndof = 0;
    int free_vertices = 0;
    for (std::size_t v = 0; v < nv; ++v) {
      if (!in_region[v]) continue;
      bool any = false;
      for (int c = 0; c < 3; ++c) {
        const auto cc = static_cast<std::size_t>(c);
        if (!fixed[cc][v] || (with_slack && (*slack)[cc][v])) {
          dof[v][cc] = ndof++;
          any = true;
        }
      }
      free_vertices += any ? 1 : 0;
    }
    std::vector<std::int32_t> tets;
    for (std::size_t t = 0; t < nt; ++t) {
      bool touches = false;
      for (std::int32_t v : reference.tets[t]) {
        const auto& d = dof[static_cast<std::size_t>(v)];
        touches |= d[0] >= 0 || d[1] >= 0 || d[2] >= 0;
      }
      if (touches) tets.push_back(static_cast<std::int32_t>(t));
    }
    summary.free_vertices = free_vertices;
    Eigen::VectorXd x(ndof);
    for (std::size_t v = 0; v < nv; ++v) {
      for (int c = 0; c < 3; ++c) {
        if (dof[v][static_cast<std::size_t>(c)] >= 0)
          x[dof[v][static_cast<std::size_t>(c)]] = (*positions)[v][c];
      }
    }
    // Slack vertices are anchored where f_I puts them (`home`), not where an earlier attempt
    // left them.
    Problem problem(reference, *positions, dof, tets, options.theta,
                    with_slack ? &anchor_weight : nullptr, &home);
    int inverted = 0;
    double detmin = problem.min_det(x, &inverted);
    double e_prev = std::numeric_limits<double>::infinity();
    const double t_begin = elapsed();
    for (int outer = 0; outer < max_outer; ++outer) {
      const double eps = std::sqrt(1e-12 + 0.04 * std::pow(std::min(detmin, 0.0), 2));
      minimize_lbfgs(problem, eps, &x, options.max_lbfgs_iterations, options.lbfgs_history,
                     options.lbfgs_relative_tolerance, &summary.energy_evaluations);
      ++summary.outer_iterations;
      detmin = problem.min_det(x, &inverted);
      const double e = problem.energy(x, eps, nullptr);
      const bool converged = options.polish ? std::abs(e_prev - e) <= 1e-4 * std::abs(e) : true;
      e_prev = e;
      report_progress(options.progress, std::min(elapsed() / options.time_limit_s, 0.99),
                      std::to_string(inverted) + " inverted tets, " +
                          std::to_string(free_vertices) + " free vertices" +
                          (with_slack ? ", surface slack" : ""));
      if (inverted == 0 && converged) break;
      if (elapsed() - t_begin > time_limit || elapsed() > options.time_limit_s) break;
    }
    std::vector<Vec3> candidate = *positions;
    for (std::size_t v = 0; v < nv; ++v)
      candidate[v] = problem.position(x, static_cast<std::int32_t>(v));
    std::vector<double> new_dets = jacobian_determinants(reference, candidate);
    const int after = static_cast<int>(
        std::count_if(new_dets.begin(), new_dets.end(), [](double d) { return d <= 0.0; }));
    if (after < summary.inverted_after) {
      *positions = std::move(candidate);
      dets = std::move(new_dets);
      summary.inverted_after = after;
      summary.min_det_after = *std::min_element(dets.begin(), dets.end());
    }
  };

  // Short attempts, each on the region around the tets still inverted, widened (1, 2, 4, 8,
  // ... rings, then everything) only when an attempt brings no improvement. Measured on a
  // template chair pair: one long attempt spent most of its time on its last few inverted
  // tets (a large, ill-conditioned region), which a fresh small region then fixed at once.
  auto phase = [&](bool with_slack, int first_rings, double until_s, bool allow_global) {
    int rings = first_rings;
    while (summary.inverted_after > 0 && elapsed() < until_s &&
           summary.outer_iterations < options.max_outer_iterations) {
      const int before = summary.inverted_after;
      attempt(rings, with_slack, until_s - elapsed(),
              std::min(options.attempt_outer_iterations,
                       options.max_outer_iterations - summary.outer_iterations));
      if (rings >= 1000) break;
      if (summary.inverted_after >= before) {
        rings = rings >= 12 ? 1000 : rings * 2;
        if (rings >= 1000 && !allow_global) break;
      }
    }
  };
  // Hard phase: the fixed coordinates stay exactly. With slack available it gets the first
  // slack_after_s seconds and no global attempt.
  if (summary.unfixable == 0 || !options.stop_if_unfixable) {
    phase(false, options.initial_rings,
          slack_enabled ? options.slack_after_s : options.time_limit_s, !slack_enabled);
  }
  // Slack phase: I's coordinates may move too, each held to where f_I puts it by its anchor,
  // so I2 gives way exactly where it admits no fold-free map (folds, near-touching parts).
  if (slack_enabled && summary.inverted_after > 0) {
    summary.slack_used = true;
    phase(true, 2, options.time_limit_s, true);
    double sum = 0.0;
    for (std::size_t v = 0; v < nv; ++v) {
      if (anchor_weight[v] <= 0.0) continue;
      const double d = ((*positions)[v] - home[v]).norm();
      if (d > 0.0) ++summary.slack_vertices;
      sum += d;
      summary.slack_max_m = std::max(summary.slack_max_m, d);
      ++summary.slack_candidates;
    }
    summary.slack_mean_m = summary.slack_candidates > 0 ? sum / summary.slack_candidates : 0.0;
  }
  summary.seconds = elapsed();
  report_progress(options.progress, 1.0,
                  std::to_string(summary.inverted_after) + " inverted tets left");
  return summary;
}

}  // namespace hoi::pre
