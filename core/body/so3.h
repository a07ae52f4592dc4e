#pragma once
/// \file
/// Rotations as the solver needs them: exponential and logarithm maps between rotation
/// vectors (axis × angle, radians) and unit quaternions, and the left Jacobian of SO(3).
/// Quaternions are Hamilton, unit, Eigen's (x, y, z, w) storage (core/common/conventions.h).

#include <Eigen/Geometry>
#include <cmath>

namespace hoi::body {

/// exp: rotation vector (radians) -> unit quaternion.
inline Eigen::Quaterniond so3_exp(const Eigen::Vector3d& v) {
  const double theta = v.norm();
  if (theta < 1e-12)
    return Eigen::Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  const Eigen::Vector3d axis = v / theta;
  return Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
}

/// log: unit quaternion -> rotation vector with angle in [0, π]. Written over the scalar type
/// so that the energy (core/retarget/energies.h) can be differentiated automatically in tests.
template <typename T>
Eigen::Matrix<T, 3, 1> so3_log(const Eigen::Quaternion<T>& q_in) {
  using std::atan2;
  Eigen::Quaternion<T> q = q_in;
  if (q.w() < T(0)) q.coeffs() = -q.coeffs();  // the shorter way round
  const T s = q.vec().norm();
  if (s < T(1e-12)) return T(2) * q.vec();
  const T theta = T(2) * atan2(s, q.w());
  return q.vec() * (theta / s);
}
inline Eigen::Vector3d so3_log(const Eigen::Quaterniond& q) { return so3_log<double>(q); }

/// Left Jacobian J_l(v): exp(v + dv) ≈ exp(J_l(v) dv) exp(v) to first order.
inline Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& v) {
  const double theta = v.norm();
  Eigen::Matrix3d k;
  k << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * k + k * k / 6.0;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(theta)) / t2 * k +
         (theta - std::sin(theta)) / (t2 * theta) * k * k;
}

/// [v]×, the cross-product matrix.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d k;
  k << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return k;
}

}  // namespace hoi::body
