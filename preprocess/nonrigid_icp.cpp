#include "preprocess/nonrigid_icp.h"

#include <chrono>
#include <cmath>
#include <numbers>
#include <set>

#include <Eigen/SparseCholesky>

#include "core/geometry/closest_point.h"
#include "core/geometry/self_intersection.h"

namespace hoi::pre {
namespace {

std::vector<Vec3> vertex_normals(const geo::TriMesh& m) {
  std::vector<Vec3> n(m.positions.size(), Vec3::Zero());
  for (const auto& t : m.triangles) {
    const Vec3& a = m.positions[static_cast<std::size_t>(t[0])];
    const Vec3 fn = (m.positions[static_cast<std::size_t>(t[1])] - a).cross(m.positions[static_cast<std::size_t>(t[2])] - a);
    for (std::int32_t v : t) n[static_cast<std::size_t>(v)] += fn;
  }
  for (Vec3& v : n) {
    const double l = v.norm();
    if (l > 0) v /= l;
  }
  return n;
}

int flipped(const geo::TriMesh& a, const geo::TriMesh& b) {
  int n = 0;
  for (const auto& t : a.triangles) {
    auto normal = [&](const geo::TriMesh& m) {
      const Vec3& p = m.positions[static_cast<std::size_t>(t[0])];
      return Vec3((m.positions[static_cast<std::size_t>(t[1])] - p).cross(m.positions[static_cast<std::size_t>(t[2])] - p));
    };
    n += normal(a).dot(normal(b)) <= 0.0 ? 1 : 0;
  }
  return n;
}

}  // namespace

Status NicpOptions::validate() const {
  if (stiffness.empty()) return invalid_argument("NICP needs at least one stiffness");
  for (double s : stiffness) {
    if (!(s > 0)) return invalid_argument("NICP stiffnesses must be positive");
  }
  if (iterations_per_stiffness < 1 || !(landmark_weight >= 0) || !(gamma > 0) || !(max_match_distance > 0)) {
    return invalid_argument("NICP options out of range");
  }
  return {};
}

geo::TriMesh initial_alignment(const geo::TriMesh& source, const geo::TriMesh& target,
                               const std::vector<Landmark>& landmarks) {
  geo::TriMesh out = source;
  if (landmarks.size() >= 3) {
    Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(landmarks.size())), b(3, static_cast<Eigen::Index>(landmarks.size()));
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
      a.col(static_cast<Eigen::Index>(i)) = landmarks[i].source;
      b.col(static_cast<Eigen::Index>(i)) = landmarks[i].target;
    }
    const Eigen::Matrix4d t = Eigen::umeyama(a, b, true);
    for (Vec3& p : out.positions) p = (t * p.homogeneous()).head<3>();
    return out;
  }
  const Eigen::AlignedBox3d sb = geo::bounding_box(source), tb = geo::bounding_box(target);
  const Vec3 scale = tb.sizes().cwiseQuotient(sb.sizes().cwiseMax(1e-12));
  for (Vec3& p : out.positions) p = tb.min() + (p - sb.min()).cwiseProduct(scale);
  return out;
}

Result<geo::TriMesh> nonrigid_icp(const geo::TriMesh& source, const geo::TriMesh& target,
                                  const std::vector<Landmark>& landmarks, const NicpOptions& options,
                                  NicpSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  HOI_RETURN_IF_ERROR(options.validate());
  HOI_RETURN_IF_ERROR(geo::check_closed_oriented_manifold(source).with_context("NICP source"));
  if (target.triangles.empty()) return invalid_argument("NICP target has no triangles");
  NicpSummary local;
  const geo::TriangleTree target_tree(target);
  const std::vector<Vec3> target_face_normals = [&] {
    std::vector<Vec3> n;
    for (const auto& t : target.triangles) {
      const Vec3& a = target.positions[static_cast<std::size_t>(t[0])];
      n.push_back((target.positions[static_cast<std::size_t>(t[1])] - a).cross(target.positions[static_cast<std::size_t>(t[2])] - a).normalized());
    }
    return n;
  }();
  const double max_distance = options.max_match_distance * geo::bounding_box(target).diagonal().norm();
  const double min_cos = std::cos(options.max_normal_angle_deg * std::numbers::pi / 180.0);
  const geo::TriMesh aligned = initial_alignment(source, target, landmarks);
  const auto n = static_cast<Eigen::Index>(source.positions.size());
  std::set<std::pair<int, int>> edge_set;
  for (const auto& t : source.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      edge_set.insert({std::min(a, b), std::max(a, b)});
    }
  }
  // Landmarks attach to their nearest vertex of the aligned source.
  std::vector<std::pair<Eigen::Index, Vec3>> marks;
  for (const Landmark& l : landmarks) {
    const Vec3& p = l.source;
    Eigen::Index best = 0;
    double bd = 1e300;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = (source.positions[static_cast<std::size_t>(i)] - p).squaredNorm();
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    marks.emplace_back(best, l.target);
  }
  // X: 4n × 3, one affine transform (transposed) per vertex, starting at the identity.
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(4 * n, 3);
  for (Eigen::Index i = 0; i < n; ++i) x.block<3, 3>(4 * i, 0).setIdentity();
  geo::TriMesh current = aligned;
  if (options.floor) {
    for (std::size_t i = 0; i < current.positions.size(); ++i) {
      Vec3& q = current.positions[i];
      if (q.y() < 0.0 || std::abs(source.positions[i].y()) <= 1e-9) q.y() = 0.0;
    }
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  for (double alpha : options.stiffness) {
    for (int it = 0; it < options.iterations_per_stiffness; ++it) {
      const std::vector<Vec3> normals = vertex_normals(current);
      std::vector<Eigen::Triplet<double>> trip;
      std::vector<Eigen::RowVector3d> rhs_rows;
      int row = 0;
      // Stiffness rows: α (X_i − X_j) G, four rows per edge.
      for (const auto& [a, b] : edge_set) {
        for (int k = 0; k < 4; ++k) {
          const double g = k == 3 ? options.gamma : 1.0;
          trip.emplace_back(row, 4 * a + k, alpha * g);
          trip.emplace_back(row, 4 * b + k, -alpha * g);
          rhs_rows.emplace_back(Eigen::RowVector3d::Zero());
          ++row;
        }
      }
      // Data rows: w_i (v_iᵀ X_i − u_i).
      for (Eigen::Index i = 0; i < n; ++i) {
        const Vec3& p = current.positions[static_cast<std::size_t>(i)];
        const geo::ClosestPoint c = target_tree.closest(p);
        const bool ok = c.distance <= max_distance &&
                        normals[static_cast<std::size_t>(i)].dot(target_face_normals[static_cast<std::size_t>(c.triangle)]) >= min_cos;
        if (!ok) continue;
        const Vec3& v = aligned.positions[static_cast<std::size_t>(i)];
        for (int k = 0; k < 4; ++k) trip.emplace_back(row, 4 * i + k, k < 3 ? v[k] : 1.0);
        rhs_rows.emplace_back(c.point.transpose());
        ++row;
      }
      for (const auto& [i, u] : marks) {
        const Vec3& v = aligned.positions[static_cast<std::size_t>(i)];
        for (int k = 0; k < 4; ++k) trip.emplace_back(row, 4 * i + k, options.landmark_weight * (k < 3 ? v[k] : 1.0));
        rhs_rows.emplace_back(options.landmark_weight * u.transpose());
        ++row;
      }
      Eigen::SparseMatrix<double> a(row, 4 * n);
      a.setFromTriplets(trip.begin(), trip.end());
      Eigen::MatrixXd b(row, 3);
      for (int r = 0; r < row; ++r) b.row(r) = rhs_rows[static_cast<std::size_t>(r)];
      const Eigen::SparseMatrix<double> ata = a.transpose() * a;
      solver.compute(ata);
      if (solver.info() != Eigen::Success) return internal_error("NICP: the normal equations could not be factored");
      const Eigen::MatrixXd x_new = solver.solve(a.transpose() * b);
      ++local.solves;
      geo::TriMesh next = current;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Vec3& v = aligned.positions[static_cast<std::size_t>(i)];
        Vec3& q = next.positions[static_cast<std::size_t>(i)];
        q = (v.homogeneous().transpose() * x_new.block<4, 3>(4 * i, 0)).transpose();
        if (options.floor && (q.y() < 0.0 || std::abs(source.positions[static_cast<std::size_t>(i)].y()) <= 1e-9)) q.y() = 0.0;
      }
      // The deformation must stay flip-free and free of self-intersections (O1'' is I2, which
      // TetGen meshes).
      if (!x_new.allFinite() || flipped(source, next) > 0 ||
          !geo::find_self_intersections(next, {.max_reported = 1}).empty()) {
        local.stopped_by_flip = true;
        break;
      }
      x = x_new;
      current = std::move(next);
    }
    if (local.stopped_by_flip) break;
  }
  local.flipped_triangles = flipped(source, current);
  geo::vertex_distance_stats(current, target_tree, &local.mean_residual_m, &local.max_residual_m);
  geo::vertex_distance_stats(target, geo::TriangleTree(current), &local.mean_back_residual_m, &local.max_back_residual_m);
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary != nullptr) *summary = local;
  return current;
}

}  // namespace hoi::pre
