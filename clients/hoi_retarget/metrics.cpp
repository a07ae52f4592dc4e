#include "clients/hoi_retarget/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/geometry/winding_number.h"

namespace hoi::cli {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}
double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double maxv(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

}  // namespace

Metrics::Metrics(const body::Skeleton& skeleton, const retarget::RoleSet& roles,
                 const geo::TriMesh* source_surface, const geo::TriMesh* target_surface,
                 double contact_distance_m, double frame_time_s)
    : skeleton_(skeleton), roles_(roles), contact_distance_m_(contact_distance_m), dt_(frame_time_s) {
  if (source_surface != nullptr) source_tree_ = geo::TriangleTree(*source_surface);
  if (target_surface != nullptr) {
    target_tree_ = geo::TriangleTree(*target_surface);
    target_mesh_ = *target_surface;
  }
  fp_.resize(skeleton.num_joints());
  fa_.resize(skeleton.num_joints());
  last_foot_.assign(roles.joint.size(), Vec3::Zero());
  last_foot_contact_.assign(roles.joint.size(), false);
}

void Metrics::add_frame(const body::Pose& person, const body::Pose& avatar, const std::vector<Vec3>& targets,
                        const retarget::FrameStats& stats) {
  ++frames_;
  if (!stats.solved) ++failed_;
  solve_ms_.push_back(stats.solve_us / 1000.0);
  iterations_ += stats.iterations;
  if (stats.person_balanced) {
    ++balanced_source_;
    if (stats.avatar_balanced) ++balanced_both_;
  }
  body::forward_kinematics(skeleton_, person, &fp_);
  body::forward_kinematics(skeleton_, avatar, &fa_);
  for (int j = 1; j < skeleton_.num_joints(); ++j) {
    const double l = (fa_.positions[static_cast<std::size_t>(j)] - fa_.positions[static_cast<std::size_t>(skeleton_.parent(j))]).norm();
    bone_error_m_ = std::max(bone_error_m_, std::abs(l - skeleton_.offset(j).norm()));
  }
  for (std::size_t r = 0; r < roles_.joint.size(); ++r) {
    const int k = roles_.joint[r];
    if (k < 0) continue;
    const Vec3& pp = fp_.positions[static_cast<std::size_t>(k)];
    const Vec3& pa = fa_.positions[static_cast<std::size_t>(k)];
    const bool contact = (stats.contacts >> r) & 1u;
    const double ep = 100.0 * (pa - targets[r]).norm();
    (roles_.end_effector[r] ? ep_end_cm_ : contact ? ep_contact_cm_ : ep_other_cm_).push_back(ep);
    if (!source_tree_.empty() && !target_tree_.empty()) {
      const double d1 = source_tree_.closest(pp).distance;
      if (d1 < contact_distance_m_) {
        contact_err_cm_.push_back(100.0 * std::abs(target_tree_.closest(pa).distance - d1));
      }
    }
    if (!target_mesh_.triangles.empty() && geo::winding_number(target_mesh_, pa) > 0.5) {
      penetration_cm_.push_back(100.0 * target_tree_.closest(pa).distance);
    }
    const int pr = roles_.parent_role[r];
    if (pr >= 0 && roles_.joint[static_cast<std::size_t>(pr)] >= 0 &&
        (pp - fp_.positions[static_cast<std::size_t>(roles_.joint[static_cast<std::size_t>(pr)])]).norm() > 1e-6) {
      const int pk = roles_.joint[static_cast<std::size_t>(pr)];
      const Vec3 da = (pa - fa_.positions[static_cast<std::size_t>(pk)]).normalized();
      const Vec3 dp = (pp - fp_.positions[static_cast<std::size_t>(pk)]).normalized();
      dir_err_deg_.push_back(std::acos(std::clamp(da.dot(dp), -1.0, 1.0)) * 180.0 / std::numbers::pi);
    }
    // Foot sliding: horizontal motion of an avatar foot joint between consecutive frames in
    // which the person's foot is on the floor.
    if (roles_.smpl) {
      const auto role = static_cast<body::Smpl>(r);
      const bool foot = role == body::Smpl::kLeftAnkle || role == body::Smpl::kRightAnkle ||
                        role == body::Smpl::kLeftFoot || role == body::Smpl::kRightFoot;
      if (foot) {
        const bool on_floor = pp.y() < contact_distance_m_;
        if (on_floor && last_foot_contact_[r]) {
          slide_cm_.push_back(100.0 * Eigen::Vector2d(pa.x() - last_foot_[r].x(), pa.z() - last_foot_[r].z()).norm());
        }
        last_foot_[r] = pa;
        last_foot_contact_[r] = on_floor;
      }
    }
  }
  // Jitter: mean joint acceleration (second differences), avatar and person.
  avatar_history_.push_back(fa_.positions);
  person_history_.push_back(fp_.positions);
  if (avatar_history_.size() > 3) {
    avatar_history_.erase(avatar_history_.begin());
    person_history_.erase(person_history_.begin());
  }
  if (avatar_history_.size() == 3) {
    double sa = 0, sp = 0;
    for (std::size_t j = 0; j < fa_.positions.size(); ++j) {
      sa += (avatar_history_[2][j] - 2 * avatar_history_[1][j] + avatar_history_[0][j]).norm() / (dt_ * dt_);
      sp += (person_history_[2][j] - 2 * person_history_[1][j] + person_history_[0][j]).norm() / (dt_ * dt_);
    }
    accel_avatar_.push_back(sa / static_cast<double>(fa_.positions.size()));
    accel_person_.push_back(sp / static_cast<double>(fa_.positions.size()));
  }
}

std::string Metrics::json() const {
  char buf[4096];
  std::snprintf(
      buf, sizeof buf,
      "{\n"
      "  \"frames\": %ld,\n  \"failed_solves\": %ld,\n"
      "  \"solve_time\": {\"median_ms\": %.4f, \"p99_ms\": %.4f, \"max_ms\": %.4f, \"mean_iterations\": %.2f},\n"
      "  \"contact_distance_error_cm\": {\"count\": %zu, \"mean\": %.3f, \"p95\": %.3f},\n"
      "  \"ep_residual_cm\": {\"end_effectors\": %.3f, \"contacts\": %.3f, \"others\": %.3f},\n"
      "  \"direction_error_deg\": {\"mean\": %.3f, \"p95\": %.3f},\n"
      "  \"penetration_cm\": {\"max\": %.3f, \"mean\": %.3f, \"joint_frames\": %zu},\n"
      "  \"balance_agreement\": %.4f,\n  \"balanced_source_frames\": %ld,\n"
      "  \"jitter_m_per_s2\": {\"avatar\": %.4f, \"source\": %.4f},\n"
      "  \"bone_length_error_m\": %.3g,\n"
      "  \"foot_sliding_cm_per_contact_frame\": %.4f\n"
      "}\n",
      frames_, failed_, percentile(solve_ms_, 0.5), percentile(solve_ms_, 0.99), maxv(solve_ms_),
      frames_ > 0 ? iterations_ / static_cast<double>(frames_) : 0.0, contact_err_cm_.size(), mean(contact_err_cm_),
      percentile(contact_err_cm_, 0.95), mean(ep_end_cm_), mean(ep_contact_cm_), mean(ep_other_cm_),
      mean(dir_err_deg_), percentile(dir_err_deg_, 0.95), maxv(penetration_cm_), mean(penetration_cm_),
      penetration_cm_.size(), balanced_source_ > 0 ? static_cast<double>(balanced_both_) / static_cast<double>(balanced_source_) : 1.0,
      balanced_source_, mean(accel_avatar_), mean(accel_person_), bone_error_m_, mean(slide_cm_));
  return buf;
}

}  // namespace hoi::cli
