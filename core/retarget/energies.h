#pragma once
/// \file
/// The frame's energy (Eq. 3) as a list of residuals rᵢ, E = ½ Σ rᵢ², written once over the
/// scalar type T. The solver evaluates it with T = double and assembles the Jacobian of each
/// residual in closed form from the descriptor (Residual) that comes with it
/// (retargeter.cpp); the autodiff test evaluates this same code over ceres::Jet at a pose
/// parameterized like the solver's and compares the two. The terms, in order:
///
/// - Ep (Eq. 4): s·(p_k − target_r), s = √(λp·α_r) / unit, per role joint;
/// - Ed (Eq. 5): s·(d_r − d̂_r), d_r = (p_k − p_parent) / rest length, s = √(λd·w_r), per role
///   bone (w_r: posture.h's bridge weight);
/// - Eθ (Eq. 6, or the identity-preserving form; options.h): s·log(q_j·q̂_j⁻¹) per DoF joint
///   and s_t·(root − r̂oot) for the root translation;
/// - joint limits: s·(θ_k − max(limit, the person's own angle)) where positive;
/// - no penetration: s·(m − d(x)) where the raw target's signed distance d(x) at a sample x (every
///   joint; 1/3 and 2/3 along each role bone) is below its margin m (margin());
/// - Eb (Eq. 7): s·sd(c) where the CoM's ground projection c lies outside the support polygon
///   (sd > 0).
///
/// The field and the support polygon are not analytic in T: they are evaluated at the value
/// part of their argument and extended to first order (d(x₀) + ∇d(x₀)·(x − x₀)), which is the
/// exact value and derivative there. With T = double, x = x₀ and the extension adds nothing.
///
/// Thread safety: residuals() reads only; the per-frame constants are written by one
/// Retargeter's step().

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/body/mass_model.h"
#include "core/body/skeleton.h"
#include "core/body/so3.h"
#include "core/geometry/distance_grid.h"
#include "core/geometry/polygon_2d.h"
#include "core/retarget/options.h"
#include "core/retarget/roles.h"

namespace hoi::retarget {

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using QuatT = Eigen::Quaternion<T>;

/// The value part of a scalar: the scalar itself for double; an automatic-differentiation type
/// specializes it (the test does for ceres::Jet).
template <typename T>
struct ValuePart;
template <>
struct ValuePart<double> {
  static double of(double x) { return x; }
};

template <typename T>
Vec3 value_of(const Vec3T<T>& v) {
  return {ValuePart<T>::of(v.x()), ValuePart<T>::of(v.y()), ValuePart<T>::of(v.z())};
}

enum class Term : std::uint8_t {
  kPosition,     ///< Ep
  kDirection,    ///< Ed
  kRotation,     ///< Eθ, a joint's rotation
  kTranslation,  ///< Eθ, the root translation
  kLimit,        ///< joint limit
  kPenetration,  ///< no penetration
  kBalance,      ///< Eb
};

/// One residual's descriptor: what its closed-form Jacobian needs, at the value part.
struct Residual {
  Term term = Term::kPosition;
  int rows = 3;  ///< 3, or 1 (the residual is then its first component)
  /// kPosition: the joint; kDirection: the bone's end joint; kRotation, kLimit: the rotated
  /// joint; kPenetration: the joint the sample rides with (it moves with the joint's parent).
  int joint = 0;
  double scale = 0.0;        ///< s
  Vec3 vec = Vec3::Zero();   ///< kDirection: d; kRotation, kLimit: φ; kPenetration: x;
                             ///< kBalance: the outward normal (n_x, 0, n_z)
  Vec3 grad = Vec3::Zero();  ///< kPenetration: ∇d(x)
};

/// Eq. 3's constants for one frame and its residuals.
struct FrameEnergy {
  // Fixed at creation.
  const body::Skeleton* skeleton = nullptr;
  const RoleSet* roles = nullptr;
  const RetargetOptions* options = nullptr;
  const body::MassModel* mass = nullptr;
  const geo::DistanceGrid* target_field = nullptr;  ///< raw target, or null
  std::vector<int> dof_of_joint;                    ///< per joint: rotation DoF column, or -1
  std::vector<int> role_of_joint;                   ///< per joint: its role, or -1
  std::vector<double> bone_length;                  ///< per role: rest |p_r − p_parent role|

  // Set by each step().
  std::vector<Vec3> targets;                 ///< per role: Ep target
  std::vector<double> alpha;                 ///< per role: Ep weight α
  std::vector<Vec3> directions;              ///< per role: the person's bone direction (Ed)
  std::vector<double> dir_weight;            ///< per role: Ed weight factor
  bool smooth = false;                       ///< Eθ on (there is a previous frame)
  std::vector<Eigen::Quaterniond> expected;  ///< per joint: Eθ's expected rotation
  Vec3 expected_root = Vec3::Zero();
  std::vector<double> person_angle;  ///< per role: the person's joint angle (limits)
  std::vector<double> strength;      ///< per role: contact strength (posture.h)
  /// Per joint, and per role for its bone's two samples: the person's clearance from the raw
  /// source there, within [−penetration_radius_m, the capsule] (m); margin() makes the
  /// penetration margin of it.
  std::vector<double> joint_clearance;
  std::vector<std::array<double, 2>> bone_clearance;
  bool balance = false;        ///< Eb on
  double balance_scale = 0.0;  ///< Σ λp·α (options.h balance_stiffness)
  const std::vector<Eigen::Vector2d>* support = nullptr;  ///< Eb's polygon (x, z)

  /// The penetration margin of a sample with the person's clearance `c` and contact strength
  /// `s`: free (s = 0), the person's clearance but at least penetration_radius_m; in contact
  /// (s = 1), outside the surface, or as far inside as the person was (at most
  /// penetration_radius_m: a graze within the fields' resolution, which the contact rule then
  /// keeps instead of pushing the joint off its contact); linear between.
  double margin(double c, double s) const {
    const double floor = options->penetration_radius_m;
    return (1.0 - s) * std::max(c, floor) + s * std::min(c, 0.0);
  }

  /// Calls visit(const Residual&, const Vec3T<T>& r) for every nonzero residual at the pose
  /// with joint positions `p` (per skeleton joint), local rotations `q` and root position
  /// `root`. Allocates nothing.
  template <typename T, typename Visit>
  void residuals(const Vec3T<T>* p, const QuatT<T>* q, const Vec3T<T>& root, Visit&& visit) const;
};

template <typename T, typename Visit>
void FrameEnergy::residuals(const Vec3T<T>* p, const QuatT<T>* q, const Vec3T<T>& root,
                            Visit&& visit) const {
  const EnergyWeights& w = options->weights;
  const double unit = options->length_unit_m;
  const std::size_t nr = roles->joint.size();
  const int nj = skeleton->num_joints();
  Residual d;
  // Ep (Eq. 4).
  d.term = Term::kPosition;
  for (std::size_t r = 0; r < nr; ++r) {
    const int k = roles->joint[r];
    if (k < 0) continue;
    d.joint = k;
    d.scale = std::sqrt(w.position * alpha[r]) / unit;
    visit(d, Vec3T<T>(T(d.scale) * (p[k] - targets[r].cast<T>())));
  }
  // Ed (Eq. 5).
  if (w.direction > 0) {
    d.term = Term::kDirection;
    for (std::size_t r = 0; r < nr; ++r) {
      if (bone_length[r] <= 0) continue;
      const int k = roles->joint[r];
      const int pk = roles->joint[static_cast<std::size_t>(roles->parent_role[r])];
      const Vec3T<T> dir = (p[k] - p[pk]) / T(bone_length[r]);
      d.joint = k;
      d.scale = std::sqrt(w.direction * dir_weight[r]);
      d.vec = value_of(dir);
      visit(d, Vec3T<T>(T(d.scale) * (dir - directions[r].cast<T>())));
    }
  }
  // Eθ (Eq. 6).
  if (smooth && w.smoothness > 0) {
    const double s = std::sqrt(w.smoothness);
    d.term = Term::kRotation;
    d.scale = s;
    for (int j = 0; j < nj; ++j) {
      if (dof_of_joint[static_cast<std::size_t>(j)] < 0) continue;
      const Vec3T<T> phi =
          body::so3_log<T>(q[j] * expected[static_cast<std::size_t>(j)].cast<T>().conjugate());
      d.joint = j;
      d.vec = value_of(phi);
      visit(d, Vec3T<T>(T(s) * phi));
    }
    d.term = Term::kTranslation;
    d.scale = s * options->root_translation_smoothness / unit;
    visit(d, Vec3T<T>(T(d.scale) * (root - expected_root.cast<T>())));
  }
  // Joint limits: a soft barrier beyond max(limit, the person's own angle).
  if (options->limit_weight > 0) {
    d.term = Term::kLimit;
    d.rows = 1;
    d.scale = std::sqrt(options->limit_weight);
    for (std::size_t r = 0; r < nr; ++r) {
      const int k = roles->joint[r];
      if (k <= 0 || roles->limit_rad[r] >= std::numbers::pi) continue;
      const Vec3T<T> phi = body::so3_log<T>(q[k]);
      const T theta = phi.norm();
      const double bound = std::max(roles->limit_rad[r], person_angle[r]);
      if (!(ValuePart<T>::of(theta) > bound)) continue;
      d.joint = k;
      d.vec = value_of(phi);
      visit(d, Vec3T<T>(T(d.scale) * (theta - T(bound)), T(0), T(0)));
    }
    d.rows = 3;
  }
  // No penetration: every joint of the skeleton (fingers and toes too) and two points along
  // each role bone, against the raw target. Joints in contact keep the distance the contact
  // rule gives them (a fingertip 3 mm from the glass): the margin applies as far as a joint is
  // free.
  if (target_field != nullptr && options->penetration_weight > 0) {
    d.term = Term::kPenetration;
    d.rows = 1;
    d.scale = std::sqrt(options->penetration_weight) / unit;
    auto sample = [&](const Vec3T<T>& x, int k, double margin) {
      const Vec3 x0 = value_of(x);
      Vec3 g;
      const double d0 = target_field->value(x0, &g);
      if (!(d0 < margin)) return;
      const T dist = T(d0) + g.cast<T>().dot(x - x0.cast<T>());
      d.joint = k;
      d.vec = x0;
      d.grad = g;
      visit(d, Vec3T<T>(T(d.scale) * (T(margin) - dist), T(0), T(0)));
    };
    for (int k = 0; k < nj; ++k) {
      const int r = role_of_joint[static_cast<std::size_t>(k)];
      const double contact = r >= 0 ? strength[static_cast<std::size_t>(r)] : 0.0;
      sample(p[k], k, margin(joint_clearance[static_cast<std::size_t>(k)], contact));
    }
    for (std::size_t r = 0; r < nr; ++r) {
      if (bone_length[r] <= 0) continue;
      const int k = roles->joint[r];
      const std::size_t pr = static_cast<std::size_t>(roles->parent_role[r]);
      const Vec3T<T>& a = p[roles->joint[pr]];
      const Vec3T<T>& b = p[k];
      const double contact = std::max(strength[r], strength[pr]);
      sample(Vec3T<T>(a + (b - a) / T(3)), k, margin(bone_clearance[r][0], contact));
      sample(Vec3T<T>(a + T(2) * (b - a) / T(3)), k, margin(bone_clearance[r][1], contact));
    }
    d.rows = 3;
  }
  // Eb (Eq. 7): the CoM of the mass model's segments.
  if (balance && support != nullptr && w.balance > 0) {
    Vec3T<T> c = Vec3T<T>::Zero();
    for (const body::Segment& seg : mass->segments) {
      c += T(seg.mass_fraction) *
           (T(1.0 - seg.com_fraction) * p[seg.joint] + T(seg.com_fraction) * p[seg.end_joint]);
    }
    if (mass->total_fraction > 0) c /= T(mass->total_fraction);
    const Vec3 c0 = value_of(c);
    Eigen::Vector2d closest;
    const double sd0 =
        geo::signed_distance_to_convex(*support, Eigen::Vector2d(c0.x(), c0.z()), &closest);
    if (sd0 > 0 && std::isfinite(sd0)) {
      const Eigen::Vector2d n = (Eigen::Vector2d(c0.x(), c0.z()) - closest) / sd0;
      const T sd = T(sd0) + T(n.x()) * (c.x() - T(c0.x())) + T(n.y()) * (c.z() - T(c0.z()));
      d.term = Term::kBalance;
      d.rows = 1;
      d.scale = std::sqrt(w.balance * options->balance_stiffness * balance_scale) / unit;
      d.vec = Vec3(n.x(), 0.0, n.y());
      visit(d, Vec3T<T>(T(d.scale) * sd, T(0), T(0)));
      d.rows = 3;
    }
  }
}

}  // namespace hoi::retarget
