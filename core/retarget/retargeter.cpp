#include "core/retarget/retargeter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/body/so3.h"
#include "core/retarget/follower.h"

namespace hoi::retarget {
namespace {

using body::skew;

// Inverse of the left Jacobian: log(exp(δ)·exp(φ)) ≈ φ + J_l⁻¹(φ)·δ.
Eigen::Matrix3d left_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d k = skew(phi);
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 12.0;
  const double coef =
      1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() - 0.5 * k + coef * k * k;
}

}  // namespace

Result<std::unique_ptr<Retargeter>> Retargeter::create(body::Skeleton skeleton, RoleSet roles,
                                                       std::shared_ptr<const map::SpatialMap> map,
                                                       RetargetOptions options) {
  return create(std::move(skeleton), std::move(roles), PairModel::create(std::move(map)), options);
}

Result<std::unique_ptr<Retargeter>> Retargeter::create(body::Skeleton skeleton, RoleSet roles,
                                                       std::shared_ptr<const PairModel> model,
                                                       RetargetOptions options) {
  if (!model) return invalid_argument("no pair model");
  HOI_RETURN_IF_ERROR(options.validate());
  const int nj = skeleton.num_joints();
  const std::size_t nr = roles.joint.size();
  if (nr == 0 || roles.parent_role.size() != nr || roles.end_effector.size() != nr ||
      roles.limit_rad.size() != nr) {
    return invalid_argument("role set sizes disagree");
  }
  if (nr > 32) return invalid_argument("at most 32 roles");
  for (std::size_t r = 0; r < nr; ++r) {
    if (roles.joint[r] >= nj) return invalid_argument("role joint out of range");
    if (roles.parent_role[r] >= static_cast<int>(nr))
      return invalid_argument("role parent out of range");
  }
  if (roles.joint[0] < 0) return invalid_argument("the first role (pelvis / wrist) must be mapped");
  std::unique_ptr<Retargeter> rt(new Retargeter());
  rt->skeleton_ = std::move(skeleton);
  rt->roles_ = std::move(roles);
  rt->model_ = std::move(model);
  rt->map_ = rt->model_->map.get();
  rt->source_surface_ = &rt->model_->source_surface;
  rt->target_surface_ = &rt->model_->target_surface;
  rt->source_field_ = rt->model_->source_field;
  rt->target_field_ = rt->model_->target_field;
  rt->contact_surfaces_ =
      ContactSurfaces{&rt->source_surface_->mesh(), rt->target_surface_, rt->source_field_,
                      rt->target_field_, options.raw_contacts};
  rt->options_ = options;
  const body::Skeleton& s = rt->skeleton_;

  // DoF layout: root translation 0..2, root rotation 3..5, then 3 per other role joint.
  rt->energy_.dof_of_joint.assign(static_cast<std::size_t>(nj), -1);
  rt->energy_.dof_of_joint[0] = 3;
  int col = 6;
  for (int j : rt->roles_.joint) {
    if (j > 0 && rt->energy_.dof_of_joint[static_cast<std::size_t>(j)] < 0) {
      rt->energy_.dof_of_joint[static_cast<std::size_t>(j)] = col;
      col += 3;
    }
  }
  rt->num_dof_ = col;
  rt->dof_ancestors_.resize(static_cast<std::size_t>(nj));
  for (int k = 0; k < nj; ++k) {
    for (int j = s.parent(k); j >= 0; j = s.parent(j)) {
      if (rt->energy_.dof_of_joint[static_cast<std::size_t>(j)] >= 0)
        rt->dof_ancestors_[static_cast<std::size_t>(k)].push_back(j);
    }
    if (rt->dof_ancestors_[static_cast<std::size_t>(k)].size() + 1 > rt->blocks_.size()) {
      return invalid_argument("the skeleton is too deep for the solver");
    }
  }
  // Rest bone lengths between role joints; no DoF joint may sit strictly between a role and
  // its parent role (their distance is then rigid, which Ed relies on).
  body::Pose rest = body::Pose::rest(s);
  body::FkState rest_fk;
  rest_fk.resize(nj);
  body::forward_kinematics(s, rest, &rest_fk);
  rt->energy_.bone_length.assign(nr, 0.0);
  for (std::size_t r = 0; r < nr; ++r) {
    const int k = rt->roles_.joint[r];
    const int pr = rt->roles_.parent_role[r];
    if (k < 0 || pr < 0 || rt->roles_.joint[static_cast<std::size_t>(pr)] < 0) continue;
    const int pk = rt->roles_.joint[static_cast<std::size_t>(pr)];
    if (!s.is_ancestor_or_self(pk, k) || pk == k)
      return invalid_argument("a role does not descend from its parent role");
    for (int j = s.parent(k); j != pk; j = s.parent(j)) {
      if (rt->energy_.dof_of_joint[static_cast<std::size_t>(j)] >= 0) {
        return invalid_argument("joint '" + s.name(j) +
                                "' lies between two roles and has one itself");
      }
    }
    rt->energy_.bone_length[r] = (rest_fk.positions[static_cast<std::size_t>(k)] -
                                  rest_fk.positions[static_cast<std::size_t>(pk)])
                                     .norm();
  }
  if (rt->roles_.smpl) {
    body::JointMap jm;
    jm.role_to_joint = rt->roles_.joint;
    rt->mass_ = body::smpl_mass_model(s, jm);
  }
  rt->surface_hits_.assign(nr, geo::ClosestPoint{});
  rt->energy_.role_of_joint.assign(static_cast<std::size_t>(nj), -1);
  for (std::size_t r = 0; r < nr; ++r) {
    if (rt->roles_.joint[r] >= 0)
      rt->energy_.role_of_joint[static_cast<std::size_t>(rt->roles_.joint[r])] =
          static_cast<int>(r);
  }
  rt->contact_kind_.assign(nr, 0);
  // Capsules: a fraction of each role bone's rest length, within [penetration_radius_m,
  // capsule_radius_max_m]; a role without a bone (the root) takes its children's largest.
  rt->bone_capsule_.assign(nr, options.penetration_radius_m);
  rt->joint_capsule_.assign(static_cast<std::size_t>(nj), options.penetration_radius_m);
  const double cap = std::max(options.capsule_radius_max_m, options.penetration_radius_m);
  for (std::size_t r = 0; r < nr; ++r) {
    rt->bone_capsule_[r] = std::clamp(options.capsule_radius_fraction * rt->energy_.bone_length[r],
                                      options.penetration_radius_m, cap);
  }
  for (std::size_t r = 0; r < nr; ++r) {
    const int k = rt->roles_.joint[r];
    if (k < 0) continue;
    double radius =
        rt->energy_.bone_length[r] > 0 ? rt->bone_capsule_[r] : options.penetration_radius_m;
    if (rt->energy_.bone_length[r] <= 0) {
      for (std::size_t c = 0; c < nr; ++c) {
        if (rt->roles_.parent_role[c] == static_cast<int>(r) && rt->energy_.bone_length[c] > 0) {
          radius = std::max(radius, rt->bone_capsule_[c]);
        }
      }
    }
    rt->joint_capsule_[static_cast<std::size_t>(k)] = radius;
  }
  rt->energy_.joint_clearance.assign(static_cast<std::size_t>(nj), options.penetration_radius_m);
  rt->energy_.bone_clearance.assign(nr,
                                    {options.penetration_radius_m, options.penetration_radius_m});

  for (body::FkState* f : {&rt->person_fk_, &rt->fk_, &rt->candidate_fk_}) f->resize(nj);
  for (body::Pose* p : {&rt->pose_, &rt->candidate_, &rt->reference_, &rt->person_prev_,
                        &rt->solved_prev_, &rt->output_prev_}) {
    *p = rest;
  }
  rt->energy_.targets.assign(nr, Vec3::Zero());
  rt->regions_.assign(nr, map::Region::kOutside);
  rt->hints_.assign(nr, -1);
  rt->energy_.alpha.assign(nr, options.other_weight);
  rt->energy_.directions.assign(nr, Vec3::Zero());
  std::vector<bool> present(nr);
  for (std::size_t r = 0; r < nr; ++r) present[r] = rt->roles_.joint[r] >= 0;
  rt->posture_ = PostureModel(rt->roles_.parent_role, present, rt->options_.posture);
  rt->energy_.strength.assign(nr, 0.0);
  rt->role_person_.assign(nr, Vec3::Zero());
  rt->near_.assign(nr, Vec3::Zero());
  rt->anchor_.assign(nr, 0.0);
  rt->energy_.dir_weight.assign(nr, 1.0);
  rt->energy_.expected.assign(static_cast<std::size_t>(nj), Eigen::Quaterniond::Identity());
  rt->energy_.person_angle.assign(nr, 0.0);
  rt->person_support_.reserve(nr);
  rt->avatar_support_.reserve(nr);
  FrameEnergy& e = rt->energy_;
  e.skeleton = &rt->skeleton_;
  e.roles = &rt->roles_;
  e.options = &rt->options_;
  e.mass = &rt->mass_;
  e.target_field = rt->target_field_;
  e.support = &rt->avatar_support_.hull();
  const int n = rt->num_dof_;
  rt->h_.setZero(n, n);
  rt->g_.setZero(n);
  rt->scaling_.setZero(n);
  rt->jcom_.setZero(3, n);
  rt->com_row_.setZero(n);
  rt->lm_solver_.resize(n);
  return rt;
}

void Retargeter::reset() {
  has_history_ = false;
  std::fill(hints_.begin(), hints_.end(), -1);
}

bool Retargeter::validate_input(const body::Pose& person) const {
  if (static_cast<int>(person.local_rotations.size()) != skeleton_.num_joints()) return false;
  if (!person.root_position.allFinite() || person.root_position.norm() > options_.max_distance_m)
    return false;
  for (const Eigen::Quaterniond& q : person.local_rotations) {
    const double n = q.norm();
    if (!std::isfinite(n) || n < 0.5 || n > 2.0) return false;
  }
  return true;
}

void Retargeter::position_blocks(const body::FkState& fk, int k, double s, int* nblocks) {
  int n = *nblocks;
  blocks_[static_cast<std::size_t>(n++)] = {0, s * Eigen::Matrix3d::Identity()};
  const Vec3& pk = fk.positions[static_cast<std::size_t>(k)];
  for (int j : dof_ancestors_[static_cast<std::size_t>(k)]) {
    const Vec3 arm = pk - fk.positions[static_cast<std::size_t>(j)];
    const int col = energy_.dof_of_joint[static_cast<std::size_t>(j)];
    if (j == 0) {
      blocks_[static_cast<std::size_t>(n++)] = {col, -s * skew(arm)};
    } else {
      blocks_[static_cast<std::size_t>(n++)] = {
          col, -s * skew(arm) * fk.rotations[static_cast<std::size_t>(skeleton_.parent(j))]};
    }
  }
  *nblocks = n;
}

void Retargeter::accumulate(const Eigen::Vector3d& r, int rows, int nblocks) {
  for (int a = 0; a < nblocks; ++a) {
    const Block& ba = blocks_[static_cast<std::size_t>(a)];
    const Eigen::Matrix3d ja =
        rows == 3 ? ba.j : Eigen::Matrix3d(ba.j.array().colwise() * Eigen::Array3d(1, 0, 0));
    g_.segment<3>(ba.col).noalias() += ja.transpose() * r;
    for (int b = 0; b < nblocks; ++b) {
      const Block& bb = blocks_[static_cast<std::size_t>(b)];
      h_.block<3, 3>(ba.col, bb.col).noalias() += ja.transpose() * bb.j;
    }
  }
}

double Retargeter::evaluate(const body::Pose& pose, body::FkState* fk, bool jac) {
  body::forward_kinematics(skeleton_, pose, fk);
  if (jac) {
    h_.setZero();
    g_.setZero();
  }
  double cost = 0.0;
  energy_.residuals<double>(fk->positions.data(), pose.local_rotations.data(), pose.root_position,
                            [&](const Residual& d, const Vec3& res) {
                              cost += 0.5 * res.squaredNorm();
                              if (jac) add_jacobian(*fk, d, res);
                            });
  return cost;
}

// Each residual's Jacobian with respect to the solver's DoF (root translation, then the rotation
// vector δ of each DoF joint, q ← exp(δ)·q), accumulated into JᵀJ and Jᵀr.
void Retargeter::add_jacobian(const body::FkState& fk, const Residual& d, const Vec3& res) {
  const double s = d.scale;
  int nb = 0;
  switch (d.term) {
    case Term::kPosition:  // ∂p_k/∂δ_j = −[p_k − p_j]× R_parent(j)
      position_blocks(fk, d.joint, s, &nb);
      break;
    case Term::kDirection:  // d = (p_k − p_parent) / L moves with every DoF joint above k
      for (int j : dof_ancestors_[static_cast<std::size_t>(d.joint)]) {
        const Eigen::Matrix3d a = j == 0
                                      ? Eigen::Matrix3d::Identity()
                                      : fk.rotations[static_cast<std::size_t>(skeleton_.parent(j))];
        blocks_[static_cast<std::size_t>(nb++)] = {
            energy_.dof_of_joint[static_cast<std::size_t>(j)], -s * skew(d.vec) * a};
      }
      break;
    case Term::kRotation:  // log(exp(δ)·c) ≈ log c + J_l⁻¹(log c)·δ
      blocks_[static_cast<std::size_t>(nb++)] = {
          energy_.dof_of_joint[static_cast<std::size_t>(d.joint)],
          s * left_jacobian_inverse(d.vec)};
      break;
    case Term::kTranslation:
      blocks_[static_cast<std::size_t>(nb++)] = {0, s * Eigen::Matrix3d::Identity()};
      break;
    case Term::kLimit: {  // ∂|φ|/∂δ = φᵀ/|φ| (to first order, as J_l⁻¹ keeps |φ|'s direction)
      Eigen::Matrix3d row = Eigen::Matrix3d::Zero();
      row.row(0) = s * d.vec.transpose() / d.vec.norm();
      blocks_[static_cast<std::size_t>(nb++)] = {
          energy_.dof_of_joint[static_cast<std::size_t>(d.joint)], row};
      break;
    }
    case Term::kPenetration: {
      // The sample x moves rigidly with k's parent: ∂x/∂δ_j = −[x − p_j]× R_parent(j) for every
      // DoF joint above k; the residual's row is −s ∇dᵀ ∂x.
      const Eigen::RowVector3d row = -s * d.grad.transpose();
      Eigen::Matrix3d jb = Eigen::Matrix3d::Zero();
      jb.row(0) = row;
      blocks_[static_cast<std::size_t>(nb++)] = {0, jb};
      for (int j : dof_ancestors_[static_cast<std::size_t>(d.joint)]) {
        const Vec3 arm = d.vec - fk.positions[static_cast<std::size_t>(j)];
        const Eigen::Matrix3d dx =
            j == 0 ? Eigen::Matrix3d(-skew(arm))
                   : Eigen::Matrix3d(-skew(arm) *
                                     fk.rotations[static_cast<std::size_t>(skeleton_.parent(j))]);
        jb.setZero();
        jb.row(0) = row * dx;
        blocks_[static_cast<std::size_t>(nb++)] = {
            energy_.dof_of_joint[static_cast<std::size_t>(j)], jb};
      }
      break;
    }
    case Term::kBalance: {
      // The CoM's Jacobian from the mass model's segment ends; the residual's row is s nᵀ ∂c.
      jcom_.setZero();
      for (const body::Segment& seg : mass_.segments) {
        for (int end = 0; end < 2; ++end) {
          const int k = end == 0 ? seg.joint : seg.end_joint;
          const double wk = seg.mass_fraction *
                            (end == 0 ? 1.0 - seg.com_fraction : seg.com_fraction) /
                            mass_.total_fraction;
          if (wk == 0.0) continue;
          int n = 0;
          position_blocks(fk, k, wk, &n);
          for (int b = 0; b < n; ++b)
            jcom_.middleCols<3>(blocks_[static_cast<std::size_t>(b)].col) +=
                blocks_[static_cast<std::size_t>(b)].j;
        }
      }
      com_row_.noalias() = s * (d.vec.x() * jcom_.row(0) + d.vec.z() * jcom_.row(2)).transpose();
      h_.noalias() += com_row_ * com_row_.transpose();
      g_.noalias() += res.x() * com_row_;
      return;
    }
  }
  accumulate(res, d.rows, nb);
}

double Retargeter::cost_and_gradient(const body::Pose& pose, Eigen::VectorXd* gradient) {
  const double c = evaluate(pose, &candidate_fk_, true);
  *gradient = g_;
  return c;
}

void Retargeter::apply_step(const Eigen::VectorXd& delta, const body::Pose& from,
                            body::Pose* to) const {
  to->root_position = from.root_position + delta.segment<3>(0);
  for (int j = 0; j < skeleton_.num_joints(); ++j) {
    const int col = energy_.dof_of_joint[static_cast<std::size_t>(j)];
    const auto i = static_cast<std::size_t>(j);
    if (col < 0) {
      to->local_rotations[i] = from.local_rotations[i];
    } else {
      to->local_rotations[i] =
          (body::so3_exp(delta.segment<3>(col)) * from.local_rotations[i]).normalized();
    }
  }
}

Status Retargeter::step(const body::Pose& person, body::Pose* avatar, FrameStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!validate_input(person)) {
    ++counters_.rejected_inputs;
    return invalid_argument(static_cast<int>(person.local_rotations.size()) !=
                                    skeleton_.num_joints()
                                ? "frame has the wrong number of joint rotations"
                                : "frame has a non-finite or out-of-range value");
  }
  ++counters_.frames;
  FrameStats local;
  const std::size_t nr = roles_.joint.size();
  pose_.root_position = person.root_position;
  for (std::size_t i = 0; i < person.local_rotations.size(); ++i) {
    pose_.local_rotations[i] = person.local_rotations[i].normalized();
  }
  body::forward_kinematics(skeleton_, pose_, &person_fk_);

  // Contacts of the person with the source object and the floor; Ep weights.
  person_support_.clear();
  for (std::size_t r = 0; r < nr; ++r) {
    const int k = roles_.joint[r];
    energy_.alpha[r] = options_.other_weight;
    if (k < 0) continue;
    const Vec3& p = person_fk_.positions[static_cast<std::size_t>(k)];
    double d_object = std::numeric_limits<double>::infinity();
    if (!source_surface_->empty()) {
      surface_hits_[r] = source_surface_->closest(p);
      d_object = surface_hits_[r].distance;
    }
    const double d_floor =
        options_.floor_contacts ? std::max(p.y(), 0.0) : std::numeric_limits<double>::infinity();
    const double d = std::min(d_object, d_floor);
    const bool contact = d < options_.contact_distance_m;
    // Contact strength: 1 in contact, falling to 0 over the posture band beyond it, so that
    // weights and targets hand over smoothly as a joint leaves the surface.
    energy_.strength[r] = options_.posture.enabled
                              ? posture_.strength(d, options_.contact_distance_m)
                              : (contact ? 1.0 : 0.0);
    // The floor wins over the object: a foot beside a chair leg stands on the floor (its
    // height kept), not at its offset from the leg, which the map stretches with the chair.
    contact_kind_[r] = energy_.strength[r] <= 0
                           ? 0
                           : (d_floor < options_.contact_distance_m || d_floor <= d_object ? 2 : 1);
    if (contact) local.contacts |= 1u << r;
    if (contact) person_support_.add(p);
  }
  // The person's clearance from the raw source at each penetration sample, within
  // [−penetration_radius_m, its capsule]; the energy makes the margins of it (energies.h).
  if (target_field_ != nullptr && options_.penetration_weight > 0) {
    const double floor_m = options_.penetration_radius_m;
    auto clearance = [&](const Vec3& x, double capsule) {
      if (source_field_ == nullptr) return floor_m;
      const double d = source_field_->value(x);
      return std::isfinite(d) ? std::clamp(d, -floor_m, std::max(capsule, floor_m)) : floor_m;
    };
    for (int k = 0; k < skeleton_.num_joints(); ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      energy_.joint_clearance[kk] = clearance(person_fk_.positions[kk], joint_capsule_[kk]);
    }
    for (std::size_t r = 0; r < nr; ++r) {
      if (energy_.bone_length[r] <= 0) continue;
      const std::size_t pr = static_cast<std::size_t>(roles_.parent_role[r]);
      const Vec3& pa = person_fk_.positions[static_cast<std::size_t>(roles_.joint[pr])];
      const Vec3& pb = person_fk_.positions[static_cast<std::size_t>(roles_.joint[r])];
      energy_.bone_clearance[r][0] = clearance(pa + (pb - pa) / 3.0, bone_capsule_[r]);
      energy_.bone_clearance[r][1] = clearance(pa + 2.0 * (pb - pa) / 3.0, bone_capsule_[r]);
    }
  }
  // Bridges (posture.h): interior joints of short chains between contacts are no anchors.
  posture_.bridges(energy_.strength, contact_kind_, &anchor_, &energy_.dir_weight);
  for (std::size_t r = 0; r < nr; ++r) {
    energy_.alpha[r] = roles_.end_effector[r]
                           ? options_.end_effector_weight
                           : options_.other_weight + anchor_[r] * (options_.end_effector_weight -
                                                                   options_.other_weight);
  }
  // Is the person statically balanced?
  energy_.balance = false;
  if (roles_.smpl && !person_support_.empty()) {
    person_support_.build();
    local.person_balanced =
        person_support_.supports(body::center_of_mass(mass_, person_fk_.positions));
  }
  // Map every role joint through f_M (identity without a map).
  for (std::size_t r = 0; r < nr; ++r) {
    const int k = roles_.joint[r];
    if (k < 0) continue;
    const Vec3& p = person_fk_.positions[static_cast<std::size_t>(k)];
    role_person_[r] = p;
    if (map_) {
      const map::MappedPoint m = map_->map_point(p, &hints_[r]);
      energy_.targets[r] = m.p_in_target;
      regions_[r] = m.region;
      const Vec3 mapped = energy_.targets[r];
      if (contact_kind_[r] == 1) {
        // The person's offset from the corresponding point of I2, on the raw target where the
        // map has its fields (contacts.h).
        if (auto t = object_contact_target(contact_surfaces_, surface_hits_[r], p))
          energy_.targets[r] = *t;
      } else if (contact_kind_[r] == 2) {
        energy_.targets[r].y() = p.y();  // keep the height above the floor
      }
      energy_.targets[r] = mapped + energy_.strength[r] * (energy_.targets[r] - mapped);
    } else {
      energy_.targets[r] = p;
    }
    near_[r] = energy_.targets[r];
    energy_.person_angle[r] =
        body::so3_log(pose_.local_rotations[static_cast<std::size_t>(k)]).norm();
    if (energy_.bone_length[r] > 0) {
      const int pk = roles_.joint[static_cast<std::size_t>(roles_.parent_role[r])];
      energy_.directions[r] =
          (p - person_fk_.positions[static_cast<std::size_t>(pk)]) / energy_.bone_length[r];
    }
  }
  // Posture: free joints ride with the contact-driven ones (posture.h).
  posture_.ride(role_person_, near_, anchor_, &energy_.targets);
  // The avatar's support polygon: the same contacts' targets (balance.h).
  avatar_support_.clear();
  for (std::size_t r = 0; r < nr; ++r) {
    if (roles_.joint[r] >= 0 && (local.contacts & (1u << r)))
      avatar_support_.add(energy_.targets[r]);
  }
  avatar_support_.build();
  if (local.person_balanced && options_.weights.balance > 0 && !avatar_support_.empty()) {
    energy_.balance = true;
    energy_.balance_scale = 0.0;
    for (std::size_t r = 0; r < nr; ++r) {
      if (roles_.joint[r] >= 0)
        energy_.balance_scale += options_.weights.position * energy_.alpha[r];
    }
  }
  // Eθ's expected rotations.
  energy_.smooth = has_history_;
  if (has_history_) {
    for (int j = 0; j < skeleton_.num_joints(); ++j) {
      const auto i = static_cast<std::size_t>(j);
      if (energy_.dof_of_joint[i] < 0) continue;
      energy_.expected[i] = options_.smoothness == SmoothnessForm::kPaper
                                ? solved_prev_.local_rotations[i]
                                : pose_.local_rotations[i] *
                                      person_prev_.local_rotations[i].conjugate() *
                                      solved_prev_.local_rotations[i];
    }
    energy_.expected_root =
        options_.smoothness == SmoothnessForm::kPaper
            ? solved_prev_.root_position
            : Vec3(solved_prev_.root_position + (pose_.root_position - person_prev_.root_position));
  }

  // Levenberg–Marquardt, warm-started from the expected pose (the last solution moved as the
  // person moved; the person's own pose on the first frame and wherever the map is the
  // identity), which is where the solution of a smooth motion lies.
  if (has_history_ && options_.smoothness == SmoothnessForm::kFollowPerson) {
    for (int j = 0; j < skeleton_.num_joints(); ++j) {
      const auto i = static_cast<std::size_t>(j);
      if (energy_.dof_of_joint[i] >= 0) pose_.local_rotations[i] = energy_.expected[i];
    }
    pose_.root_position = energy_.expected_root;
  }
  const LmSummary solve = lm_solver_.solve(*this, options_.lm, options_.max_iterations);
  local.initial_cost = solve.initial_cost;
  local.iterations = solve.iterations;
  local.final_cost = solve.final_cost;
  const bool ok = solve.ok;
  if (!ok) {
    ++counters_.failed_solves;
    if (has_history_) {
      *avatar = output_prev_;
    } else {
      *avatar = person;
    }
    local.solved = false;
  } else {
    local.solved = true;
    reference_ = pose_;
    // The follower (Eq. 2, follower.h).
    if (has_history_ && options_.follow < 1.0) {
      follow(output_prev_, reference_, options_.follow, avatar);
    } else {
      *avatar = reference_;
    }
    if (local.person_balanced && roles_.smpl && !avatar_support_.empty()) {
      local.avatar_balanced =
          avatar_support_.supports(body::center_of_mass(mass_, fk_.positions), 1e-3);
    }
    person_prev_ = person;
    for (auto& q : person_prev_.local_rotations) q.normalize();
    solved_prev_ = reference_;
    output_prev_ = *avatar;
    has_history_ = true;
  }
  local.solve_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  if (stats != nullptr) *stats = local;
  return {};
}

}  // namespace hoi::retarget
