#include "preprocess/rigid_icp.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/geometry/closest_point.h"

namespace hoi::pre {
namespace {

std::vector<Vec3> area_weighted_vertex_normals(
    const std::vector<Vec3>& positions, const std::vector<std::array<std::int32_t, 3>>& triangles) {
  std::vector<Vec3> n(positions.size(), Vec3::Zero());
  for (const auto& t : triangles) {
    const Vec3& a = positions[static_cast<std::size_t>(t[0])];
    const Vec3 fn = (positions[static_cast<std::size_t>(t[1])] - a)
                        .cross(positions[static_cast<std::size_t>(t[2])] - a);
    for (std::int32_t v : t) n[static_cast<std::size_t>(v)] += fn;
  }
  for (Vec3& v : n) {
    const double l = v.norm();
    if (l > 0) v /= l;
  }
  return n;
}

struct Match {
  Vec3 p;       // source vertex under the current motion
  Vec3 q;       // its closest target point
  Vec3 normal;  // target face normal at q (unit)
  double residual;
};

}  // namespace

Status RigidIcpOptions::validate() const {
  if (max_iterations < 1) return invalid_argument("rigid ICP: max_iterations must be >= 1");
  if (!(trim_fraction > 0.0 && trim_fraction <= 1.0))
    return invalid_argument("rigid ICP: trim_fraction must lie in (0, 1]");
  if (!(max_normal_angle_deg > 0.0 && max_normal_angle_deg <= 180.0)) {
    return invalid_argument("rigid ICP: max_normal_angle_deg must lie in (0, 180]");
  }
  if (!(converged_rad >= 0.0) || !(converged_m >= 0.0))
    return invalid_argument("rigid ICP: convergence bounds must be >= 0");
  if (!(max_angle_deg > 0.0)) return invalid_argument("rigid ICP: max_angle_deg must be positive");
  return {};
}

Result<Eigen::Isometry3d> rigid_icp(const geo::TriMesh& source, const geo::TriMesh& target,
                                    const RigidIcpOptions& options, RigidIcpSummary* summary) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (source.positions.empty() || source.triangles.empty())
    return invalid_argument("rigid ICP: the source mesh is empty");
  if (target.triangles.empty())
    return invalid_argument("rigid ICP: the target mesh has no triangles");
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(source).with_context("rigid ICP source"));
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(target).with_context("rigid ICP target"));
  const geo::TriangleTree tree(target);
  std::vector<Vec3> face_normal(target.triangles.size());
  for (std::size_t f = 0; f < target.triangles.size(); ++f) {
    const auto& t = target.triangles[f];
    const Vec3& a = target.positions[static_cast<std::size_t>(t[0])];
    const Vec3 c = (target.positions[static_cast<std::size_t>(t[1])] - a)
                       .cross(target.positions[static_cast<std::size_t>(t[2])] - a);
    const double l = c.norm();
    face_normal[f] = l > 0 ? Vec3(c / l) : Vec3::Zero();
  }
  const double min_cos = std::cos(options.max_normal_angle_deg * std::numbers::pi / 180.0);
  const int dof = options.yaw_only ? 3 : 6;

  RigidIcpSummary local;
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d best = motion;
  double best_rms = std::numeric_limits<double>::infinity();
  std::vector<Vec3> moved(source.positions.size());
  std::vector<Match> matches;
  matches.reserve(source.positions.size());
  bool converged = false;
  for (int it = 0; it <= options.max_iterations; ++it) {
    for (std::size_t i = 0; i < moved.size(); ++i) moved[i] = motion * source.positions[i];
    const std::vector<Vec3> normals = area_weighted_vertex_normals(moved, source.triangles);
    matches.clear();
    for (std::size_t i = 0; i < moved.size(); ++i) {
      const geo::ClosestPoint c = tree.closest(moved[i]);
      const Vec3& n = face_normal[static_cast<std::size_t>(c.triangle)];
      if (n.dot(normals[i]) < min_cos) continue;
      matches.push_back({moved[i], c.point, n, n.dot(moved[i] - c.point)});
    }
    if (matches.size() < static_cast<std::size_t>(dof)) {
      if (it == 0)
        return failed_precondition("rigid ICP: too few compatible matches between the surfaces");
      break;
    }
    // Trimming: keep the closest share of the matches.
    const auto keep = std::max<std::size_t>(
        static_cast<std::size_t>(dof),
        static_cast<std::size_t>(options.trim_fraction * static_cast<double>(matches.size())));
    if (keep < matches.size()) {
      std::nth_element(matches.begin(), matches.begin() + static_cast<std::ptrdiff_t>(keep),
                       matches.end(), [](const Match& a, const Match& b) {
                         return std::abs(a.residual) < std::abs(b.residual);
                       });
      matches.resize(keep);
    }
    double sq = 0.0;
    for (const Match& m : matches) sq += m.residual * m.residual;
    const double rms = std::sqrt(sq / static_cast<double>(matches.size()));
    if (it == 0) local.initial_rms_m = rms;
    if (rms < best_rms) {
      best_rms = rms;
      best = motion;
      local.matches = static_cast<int>(matches.size());
    }
    if (converged || it == options.max_iterations) break;
    // Linearised point-to-plane step about the matched points' centroid c:
    // p' = c + (I + [ω]×)(p − c) + t, so the residual is r + (p − c) × n · ω + n · t.
    Vec3 centroid = Vec3::Zero();
    for (const Match& m : matches) centroid += m.p;
    centroid /= static_cast<double>(matches.size());
    Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> jtr = Eigen::Matrix<double, 6, 1>::Zero();
    for (const Match& m : matches) {
      Eigen::Matrix<double, 6, 1> j;
      const Vec3 rot = (m.p - centroid).cross(m.normal);
      if (options.yaw_only) {
        j << rot.y(), m.normal.x(), m.normal.z(), 0, 0, 0;
      } else {
        j << rot, m.normal;
      }
      jtj.noalias() += j * j.transpose();
      jtr.noalias() += j * m.residual;
    }
    // A small damping keeps directions the surfaces do not constrain (a plane sliding on a
    // plane) from drifting.
    const double damping = 1e-9 * std::max(jtj.trace(), 1e-30);
    Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
    const Eigen::MatrixXd a =
        jtj.topLeftCorner(dof, dof) + damping * Eigen::MatrixXd::Identity(dof, dof);
    delta.head(dof) = a.ldlt().solve(-jtr.head(dof));
    if (!delta.allFinite()) break;
    Vec3 omega, shift;
    if (options.yaw_only) {
      omega = Vec3(0, delta[0], 0);
      shift = Vec3(delta[1], 0, delta[2]);
    } else {
      omega = delta.head<3>();
      shift = delta.tail<3>();
    }
    const double angle = omega.norm();
    const Mat3 r = angle > 0 ? Mat3(Eigen::AngleAxisd(angle, omega / angle)) : Mat3::Identity();
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = r;
    step.translation() = centroid - r * centroid + shift;
    motion = step * motion;
    ++local.iterations;
    // Converged: the next pass evaluates the final motion and stops.
    converged = angle < options.converged_rad && shift.norm() < options.converged_m;
  }
  local.final_rms_m = best_rms;
  local.angle_deg = Eigen::AngleAxisd(best.linear()).angle() * 180.0 / std::numbers::pi;
  local.translation_m = best.translation().norm();
  if (local.angle_deg > options.max_angle_deg) {
    local.rejected = true;
    local.final_rms_m = local.initial_rms_m;
    best = Eigen::Isometry3d::Identity();
  }
  if (summary != nullptr) *summary = local;
  return best;
}

}  // namespace hoi::pre
