#include "core/geometry/winding_number.h"

#include <cmath>
#include <numbers>

namespace hoi::geo {

double solid_angle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = a - p;
  const Vec3 v = b - p;
  const Vec3 w = c - p;
  const double lu = u.norm();
  const double lv = v.norm();
  const double lw = w.norm();
  const double numerator = u.dot(v.cross(w));
  const double denominator = lu * lv * lw + u.dot(v) * lw + v.dot(w) * lu + w.dot(u) * lv;
  // In the triangle's plane and inside it (denominator < 0) the one-sided limits are ±2π and
  // atan2 picks one by the sign of a rounding error in the numerator; the winding number on
  // the surface is their mean, so the principal value 0 is returned there.
  if (denominator < 0.0 && std::abs(numerator) <= 1e-12 * lu * lv * lw) return 0.0;
  return 2.0 * std::atan2(numerator, denominator);
}

double winding_number(const TriMesh& mesh, const Vec3& p) {
  double sum = 0.0;
  for (const auto& t : mesh.triangles) {
    sum += solid_angle(p, mesh.positions[static_cast<std::size_t>(t[0])],
                       mesh.positions[static_cast<std::size_t>(t[1])],
                       mesh.positions[static_cast<std::size_t>(t[2])]);
  }
  return sum / (4.0 * std::numbers::pi);
}

}  // namespace hoi::geo
