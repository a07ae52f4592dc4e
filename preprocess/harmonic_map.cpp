#include "preprocess/harmonic_map.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <cmath>

namespace hoi::pre {

Eigen::SparseMatrix<double> stiffness_matrix(const geo::TetMesh& mesh) {
  const auto n = static_cast<Eigen::Index>(mesh.positions.size());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(mesh.tets.size() * 16);
  for (const geo::Tet& t : mesh.tets) {
    const Vec3& p0 = mesh.positions[static_cast<std::size_t>(t[0])];
    Eigen::Matrix3d d;
    for (int k = 0; k < 3; ++k)
      d.col(k) = mesh.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k) + 1])] - p0;
    const double vol = std::abs(d.determinant()) / 6.0;
    // Rows of inverse(d) are the gradients of barycentric functions 1..3; function 0's
    // gradient is minus their sum.
    const Eigen::Matrix3d inv = d.inverse();
    Eigen::Matrix<double, 4, 3> g;
    g.row(0) = -inv.colwise().sum();
    g.bottomRows<3>() = inv;
    const Eigen::Matrix4d local = vol * g * g.transpose();
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        triplets.emplace_back(t[static_cast<std::size_t>(a)], t[static_cast<std::size_t>(b)],
                              local(a, b));
      }
    }
  }
  Eigen::SparseMatrix<double> k(n, n);
  k.setFromTriplets(triplets.begin(), triplets.end());
  return k;
}

Eigen::Matrix4d cotangent_local_stiffness(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                          const Vec3& p3) {
  const std::array<Vec3, 4> p = {p0, p1, p2, p3};
  Eigen::Matrix4d k = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      // The opposite edge kl and the dihedral angle at it, between faces (k, l, i) and
      // (k, l, j).
      int kl[2];
      int m = 0;
      for (int v = 0; v < 4; ++v) {
        if (v != i && v != j) kl[m++] = v;
      }
      const Vec3& a = p[static_cast<std::size_t>(kl[0])];
      const Vec3& b = p[static_cast<std::size_t>(kl[1])];
      const Vec3 e = (b - a).normalized();
      Vec3 ui = p[static_cast<std::size_t>(i)] - a;
      Vec3 uj = p[static_cast<std::size_t>(j)] - a;
      ui -= ui.dot(e) * e;
      uj -= uj.dot(e) * e;
      const double cos_t = ui.dot(uj) / (ui.norm() * uj.norm());
      const double sin_t = ui.cross(uj).norm() / (ui.norm() * uj.norm());
      const double w = -(b - a).norm() * (cos_t / sin_t) / 6.0;
      k(i, j) = w;
      k(j, i) = w;
    }
  }
  for (int i = 0; i < 4; ++i) k(i, i) = -k.row(i).sum();
  return k;
}

Result<std::vector<Vec3>> solve_harmonic(const Eigen::SparseMatrix<double>& stiffness,
                                         const FixedMask& fixed, const std::vector<Vec3>& values,
                                         HarmonicSummary* summary) {
  const auto n = static_cast<std::size_t>(stiffness.rows());
  if (values.size() != n) return invalid_argument("one boundary value per vertex is required");
  for (const auto& m : fixed) {
    if (m.size() != n) return invalid_argument("one fixed flag per vertex and coordinate");
  }
  std::vector<Vec3> out = values;
  HarmonicSummary local;
  std::array<bool, 3> done = {false, false, false};
  for (int c = 0; c < 3; ++c) {
    if (done[static_cast<std::size_t>(c)]) continue;
    // Coordinates with the same mask share one factorization.
    std::vector<int> coords;
    for (int c2 = c; c2 < 3; ++c2) {
      if (fixed[static_cast<std::size_t>(c2)] == fixed[static_cast<std::size_t>(c)]) {
        coords.push_back(c2);
        done[static_cast<std::size_t>(c2)] = true;
      }
    }
    const std::vector<char>& mask = fixed[static_cast<std::size_t>(c)];
    std::vector<Eigen::Index> unknown(n, -1);
    Eigen::Index nf = 0;
    for (std::size_t v = 0; v < n; ++v) {
      if (!mask[v]) unknown[v] = nf++;
    }
    if (nf == 0) continue;
    // Every free vertex must connect to a fixed one, or K_ff is singular; checked by a
    // breadth-first search over K's pattern (cheaper and surer than trusting the
    // factorization to notice a rank deficiency through rounding).
    {
      std::vector<char> reached(n, 0);
      std::vector<std::size_t> queue;
      for (std::size_t v = 0; v < n; ++v) {
        if (mask[v]) {
          reached[v] = 1;
          queue.push_back(v);
        }
      }
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const auto col = static_cast<Eigen::Index>(queue[head]);
        for (Eigen::SparseMatrix<double>::InnerIterator it(stiffness, col); it; ++it) {
          const auto r = static_cast<std::size_t>(it.row());
          if (!reached[r] && it.value() != 0.0) {
            reached[r] = 1;
            queue.push_back(r);
          }
        }
      }
      if (queue.size() != n) {
        return failed_precondition(
            "the harmonic system is singular: " + std::to_string(n - queue.size()) +
            " vertices are not connected to any fixed vertex");
      }
    }
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nf, static_cast<Eigen::Index>(coords.size()));
    for (Eigen::Index col = 0; col < stiffness.outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(stiffness, col); it; ++it) {
        const auto r = static_cast<std::size_t>(it.row());
        const auto cc = static_cast<std::size_t>(it.col());
        if (unknown[r] < 0) continue;
        if (unknown[cc] >= 0) {
          trip.emplace_back(unknown[r], unknown[cc], it.value());
        } else {
          for (std::size_t k = 0; k < coords.size(); ++k) {
            rhs(unknown[r], static_cast<Eigen::Index>(k)) -= it.value() * values[cc][coords[k]];
          }
        }
      }
    }
    Eigen::SparseMatrix<double> kff(nf, nf);
    kff.setFromTriplets(trip.begin(), trip.end());
    // Supernodal Cholesky (CHOLMOD): K_ff is SPD whenever every connected part of the mesh
    // has a fixed vertex; a failed factorization means it has not. Measured on a 93K-tet
    // chair map: 1.37 s with Eigen's SimplicialLDLT, see README for CHOLMOD's figure.
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt(kff);
    if (llt.info() != Eigen::Success) {
      return failed_precondition(
          "the harmonic system is not positive definite: a part of "
          "the mesh has no fixed vertex");
    }
    const Eigen::MatrixXd x = llt.solve(rhs);
    if (llt.info() != Eigen::Success || !x.allFinite()) {
      return failed_precondition("the harmonic solve failed");
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (unknown[v] < 0) continue;
      for (std::size_t k = 0; k < coords.size(); ++k) {
        out[v][coords[k]] = x(unknown[v], static_cast<Eigen::Index>(k));
      }
    }
    ++local.factorizations;
    local.free_unknowns += static_cast<int>(nf * static_cast<Eigen::Index>(coords.size()));
  }
  if (summary != nullptr) *summary = local;
  return out;
}

}  // namespace hoi::pre
