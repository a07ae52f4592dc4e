#include "clients/hoi_retarget/motion_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/common/check.h"
#include "core/common/utf8.h"
#include "core/geometry/polygon_2d.h"
#include "core/geometry/winding_number.h"
#include "hoi/v1/retarget.pb.h"
#include "proto/json_text.h"

namespace hoi::quality {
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
double maxv(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}
double ratio(long a, long b) {
  return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 1.0;
}

}  // namespace

MotionQuality::MotionQuality(const body::Skeleton& skeleton, const retarget::RoleSet& roles,
                             const body::MassModel* mass, const geo::TriMesh* source_surface,
                             const geo::TriMesh* target_surface, double contact_distance_m,
                             double frame_time_s, bool floor_contacts)
    : skeleton_(skeleton),
      roles_(roles),
      mass_(mass),
      contact_distance_m_(contact_distance_m),
      dt_(frame_time_s),
      floor_contacts_(floor_contacts) {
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

bool MotionQuality::statically_balanced(const body::MassModel& mass, const retarget::RoleSet& roles,
                                        const std::vector<Vec3>& positions,
                                        const geo::TriangleTree* surface, bool floor,
                                        double contact_distance_m) {
  if (mass.segments.empty()) return false;
  std::vector<Eigen::Vector2d> points, hull;
  for (const int k : roles.joint) {
    if (k < 0) continue;
    const Vec3& p = positions[static_cast<std::size_t>(k)];
    const bool on_floor = floor && p.y() < contact_distance_m;
    const bool on_object = surface != nullptr && !surface->empty() &&
                           surface->closest(p).distance < contact_distance_m;
    if (on_floor || on_object) points.emplace_back(p.x(), p.z());
  }
  if (points.empty()) return false;
  hull.reserve(points.size() + 1);
  geo::convex_hull_2d(&points, &hull);
  const Vec3 c = body::center_of_mass(mass, positions);
  return geo::signed_distance_to_convex(hull, Eigen::Vector2d(c.x(), c.z())) <= 1e-3;
}

void MotionQuality::add_frame(const body::Pose& person, const body::Pose& avatar,
                              const std::vector<Vec3>& targets, const retarget::FrameStats& stats) {
  body::forward_kinematics(skeleton_, person, &fp_);
  body::forward_kinematics(skeleton_, avatar, &fa_);
  // The positions overload reads fp_ and fa_ only through these references.
  add_frame(fp_.positions, fa_.positions, &targets, stats, stats.solve_us / 1000.0);
}

void MotionQuality::add_frame(const std::vector<Vec3>& person, const std::vector<Vec3>& avatar,
                              const std::vector<Vec3>* targets, const retarget::FrameStats& stats,
                              double method_ms) {
  HOI_CHECK(person.size() == static_cast<std::size_t>(skeleton_.num_joints()) &&
            avatar.size() == person.size());
  ++frames_;
  FrameRecord rec;
  rec.solved = stats.solved;
  rec.solve_ms = method_ms;
  rec.iterations = stats.iterations;
  if (!stats.solved) ++failed_;
  solve_ms_.push_back(method_ms);
  if (raw_target_ != nullptr && !raw_target_->empty()) {
    for (const Vec3& pa : avatar) {
      const double d = raw_target_->value(pa);
      if (d >= 0) continue;
      raw_penetration_cm_.push_back(-100.0 * d);
      rec.raw_penetration_cm = std::max(rec.raw_penetration_cm, -100.0 * d);
    }
  }
  iterations_ += stats.iterations;
  if (stats.person_balanced) {
    ++solver_balanced_source_;
    if (stats.avatar_balanced) ++solver_balanced_both_;
  }
  for (int j = 1; j < skeleton_.num_joints(); ++j) {
    const auto jj = static_cast<std::size_t>(j);
    const double l = (avatar[jj] - avatar[static_cast<std::size_t>(skeleton_.parent(j))]).norm();
    rec.bone_error_m = std::max(rec.bone_error_m, std::abs(l - skeleton_.offset(j).norm()));
  }
  bone_error_m_ = std::max(bone_error_m_, rec.bone_error_m);
  bone_err_frame_m_.push_back(rec.bone_error_m);
  double contact_sum = 0;
  for (std::size_t r = 0; r < roles_.joint.size(); ++r) {
    const int k = roles_.joint[r];
    if (k < 0) continue;
    const Vec3& pp = person[static_cast<std::size_t>(k)];
    const Vec3& pa = avatar[static_cast<std::size_t>(k)];
    if (r == 0) {
      rec.pelvis_y_person_m = pp.y();
      rec.pelvis_y_avatar_m = pa.y();
    }
    if (targets != nullptr) {
      const bool contact = (stats.contacts >> r) & 1u;
      const double ep = 100.0 * (pa - (*targets)[r]).norm();
      (roles_.end_effector[r] ? ep_end_cm_ : contact ? ep_contact_cm_ : ep_other_cm_).push_back(ep);
    }
    if (!source_tree_.empty() && !target_tree_.empty()) {
      const double d1 = source_tree_.closest(pp).distance;
      if (d1 < contact_distance_m_) {
        const double e = 100.0 * std::abs(target_tree_.closest(pa).distance - d1);
        contact_err_cm_.push_back(e);
        contact_sum += e;
        ++rec.contact_joints;
      }
    }
    if (!target_mesh_.triangles.empty() && geo::winding_number(target_mesh_, pa) > 0.5) {
      const double depth = 100.0 * target_tree_.closest(pa).distance;
      penetration_cm_.push_back(depth);
      rec.penetration_cm = std::max(rec.penetration_cm, depth);
    }
    const int pr = roles_.parent_role[r];
    if (pr >= 0 && roles_.joint[static_cast<std::size_t>(pr)] >= 0 &&
        (pp - person[static_cast<std::size_t>(roles_.joint[static_cast<std::size_t>(pr)])]).norm() >
            1e-6) {
      const auto pk = static_cast<std::size_t>(roles_.joint[static_cast<std::size_t>(pr)]);
      const Vec3 da = (pa - avatar[pk]).normalized();
      const Vec3 dp = (pp - person[pk]).normalized();
      dir_err_deg_.push_back(std::acos(std::clamp(da.dot(dp), -1.0, 1.0)) * 180.0 /
                             std::numbers::pi);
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
          slide_cm_.push_back(
              100.0 *
              Eigen::Vector2d(pa.x() - last_foot_[r].x(), pa.z() - last_foot_[r].z()).norm());
        }
        last_foot_[r] = pa;
        last_foot_contact_[r] = on_floor;
      }
    }
  }
  if (rec.contact_joints > 0) rec.contact_error_cm = contact_sum / rec.contact_joints;
  if (mass_ != nullptr && roles_.smpl) {
    rec.person_balanced =
        statically_balanced(*mass_, roles_, person, source_tree_.empty() ? nullptr : &source_tree_,
                            floor_contacts_, contact_distance_m_);
    rec.avatar_balanced =
        statically_balanced(*mass_, roles_, avatar, target_tree_.empty() ? nullptr : &target_tree_,
                            floor_contacts_, contact_distance_m_);
    if (rec.person_balanced) {
      ++balanced_source_;
      if (rec.avatar_balanced) ++balanced_both_;
    }
  }
  // Jitter: mean joint acceleration (second differences), avatar and person.
  avatar_history_.push_back(avatar);
  person_history_.push_back(person);
  if (avatar_history_.size() > 3) {
    avatar_history_.erase(avatar_history_.begin());
    person_history_.erase(person_history_.begin());
  }
  if (avatar_history_.size() == 3) {
    double sa = 0, sp = 0;
    for (std::size_t j = 0; j < avatar.size(); ++j) {
      sa += (avatar_history_[2][j] - 2 * avatar_history_[1][j] + avatar_history_[0][j]).norm() /
            (dt_ * dt_);
      sp += (person_history_[2][j] - 2 * person_history_[1][j] + person_history_[0][j]).norm() /
            (dt_ * dt_);
    }
    accel_avatar_.push_back(sa / static_cast<double>(avatar.size()));
    accel_person_.push_back(sp / static_cast<double>(avatar.size()));
  }
  records_.push_back(rec);
}

std::string MotionQuality::json(const std::string& method) const {
  hoi::v1::RetargetMetrics m;
  m.set_method(utf8_sanitized(method));
  m.set_frames(static_cast<std::uint32_t>(frames_));
  m.set_failed_solves(static_cast<std::uint32_t>(failed_));
  auto* t = m.mutable_solve_time();
  t->set_median_ms(percentile(solve_ms_, 0.5));
  t->set_p99_ms(percentile(solve_ms_, 0.99));
  t->set_max_ms(maxv(solve_ms_));
  t->set_mean_iterations(frames_ > 0 ? iterations_ / static_cast<double>(frames_) : 0.0);
  auto* c = m.mutable_contact_distance_error_cm();
  c->set_count(static_cast<std::uint32_t>(contact_err_cm_.size()));
  c->set_mean(mean(contact_err_cm_));
  c->set_p95(percentile(contact_err_cm_, 0.95));
  c->set_max(maxv(contact_err_cm_));
  auto* ep = m.mutable_ep_residual_cm();
  ep->set_end_effectors(mean(ep_end_cm_));
  ep->set_contacts(mean(ep_contact_cm_));
  ep->set_others(mean(ep_other_cm_));
  m.mutable_direction_error_deg()->set_mean(mean(dir_err_deg_));
  m.mutable_direction_error_deg()->set_p95(percentile(dir_err_deg_, 0.95));
  auto penetration = [](const std::vector<double>& v, bool measured,
                        hoi::v1::RetargetMetrics::Penetration* p) {
    p->set_max(maxv(v));
    p->set_mean(mean(v));
    p->set_joint_frames(static_cast<std::uint32_t>(v.size()));
    p->set_measured(measured);
  };
  penetration(penetration_cm_, !target_mesh_.triangles.empty(), m.mutable_penetration_cm());
  penetration(raw_penetration_cm_, raw_target_ != nullptr && !raw_target_->empty(),
              m.mutable_raw_penetration_cm());
  m.set_balance_agreement(ratio(balanced_both_, balanced_source_));
  m.set_balanced_source_frames(static_cast<std::uint32_t>(balanced_source_));
  if (method == "ours")
    m.set_solver_balance_agreement(ratio(solver_balanced_both_, solver_balanced_source_));
  m.mutable_jitter_m_per_s2()->set_avatar(mean(accel_avatar_));
  m.mutable_jitter_m_per_s2()->set_source(mean(accel_person_));
  m.set_bone_length_error_m(bone_error_m_);
  m.set_bone_length_error_mean_m(mean(bone_err_frame_m_));
  m.set_foot_sliding_cm_per_contact_frame(mean(slide_cm_));
  return proto::report_json(m);
}

std::string MotionQuality::frames_csv() const {
  std::string out =
      "frame,solved,solve_ms,iterations,contact_error_cm,contact_joints,pelvis_y_person_m,pelvis_y_"
      "avatar_m,"
      "bone_error_m,penetration_cm,person_balanced,avatar_balanced,raw_penetration_cm\n";
  char line[512];
  for (std::size_t f = 0; f < records_.size(); ++f) {
    const FrameRecord& r = records_[f];
    char ce[32] = "nan";
    if (!std::isnan(r.contact_error_cm)) std::snprintf(ce, sizeof ce, "%.4f", r.contact_error_cm);
    std::snprintf(line, sizeof line, "%zu,%d,%.5f,%d,%s,%d,%.5f,%.5f,%.3e,%.4f,%d,%d,%.4f\n", f,
                  r.solved ? 1 : 0, r.solve_ms, r.iterations, ce, r.contact_joints,
                  r.pelvis_y_person_m, r.pelvis_y_avatar_m, r.bone_error_m, r.penetration_cm,
                  r.person_balanced ? 1 : 0, r.avatar_balanced ? 1 : 0, r.raw_penetration_cm);
    out += line;
  }
  return out;
}

}  // namespace hoi::quality
