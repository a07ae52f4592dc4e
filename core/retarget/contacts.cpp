#include "core/retarget/contacts.h"

#include <algorithm>
#include <cmath>

namespace hoi::retarget {

double raw_contact_trust(double apart_m) { return std::clamp(2.0 - apart_m / 0.02, 0.0, 1.0); }

std::optional<Vec3> object_contact_target(const ContactSurfaces& s, const geo::ClosestPoint& hit,
                                          const Vec3& p) {
  const auto& t = s.target->triangles[static_cast<std::size_t>(hit.triangle)];
  const Vec3& a1 = s.source->positions[static_cast<std::size_t>(t[0])];
  const Vec3& b1 = s.source->positions[static_cast<std::size_t>(t[1])];
  const Vec3& c1 = s.source->positions[static_cast<std::size_t>(t[2])];
  const Vec3& a2 = s.target->positions[static_cast<std::size_t>(t[0])];
  const Vec3& b2 = s.target->positions[static_cast<std::size_t>(t[1])];
  const Vec3& c2 = s.target->positions[static_cast<std::size_t>(t[2])];
  const Vec3 n1 = (b1 - a1).cross(c1 - a1);
  const Vec3 n2 = (b2 - a2).cross(c2 - a2);
  const double area1 = n1.squaredNorm();
  if (!(area1 > 0) || !(n2.squaredNorm() > 0)) return std::nullopt;
  // Barycentrics of the closest point on I1, the same point of I2, the offset turned.
  const Vec3& x = hit.point;
  const double wb = n1.dot((x - a1).cross(c1 - a1)) / area1;
  const double wc = n1.dot((b1 - a1).cross(x - a1)) / area1;
  const Vec3 x2 = (1.0 - wb - wc) * a2 + wb * b2 + wc * c2;
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(n1, n2);
  Vec3 target = x2 + turn * (p - x);
  if (s.raw_contacts && s.source_field != nullptr && s.target_field != nullptr &&
      !s.source_field->empty() && !s.target_field->empty()) {
    Vec3 g;
    const double d_source = s.source_field->value(x);
    const double d_target = s.target_field->value(x2, &g);
    const double gn = g.norm();
    const double trust = raw_contact_trust(std::max(std::abs(d_source), std::abs(d_target)));
    if (gn > 0.5 && trust > 0) target += trust * (d_source - d_target) * (g / gn);
  }
  return target;
}

}  // namespace hoi::retarget
