#include "core/geometry/polygon_2d.h"

#include <algorithm>
#include <limits>

namespace hoi::geo {
namespace {
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

void convex_hull_2d(std::vector<Eigen::Vector2d>* points, std::vector<Eigen::Vector2d>* hull) {
  auto& p = *points;
  hull->clear();
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() <= 2) {
    hull->assign(p.begin(), p.end());
    return;
  }
  auto& h = *hull;
  for (const auto& q : p) {  // lower hull
    while (h.size() >= 2 && cross(h[h.size() - 2], h[h.size() - 1], q) <= 0) h.pop_back();
    h.push_back(q);
  }
  const std::size_t lower = h.size() + 1;
  for (auto it = p.rbegin() + 1; it != p.rend(); ++it) {  // upper hull
    while (h.size() >= lower && cross(h[h.size() - 2], h[h.size() - 1], *it) <= 0) h.pop_back();
    h.push_back(*it);
  }
  h.pop_back();
}

double signed_distance_to_convex(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p,
                                 Eigen::Vector2d* closest) {
  if (hull.empty()) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_q = hull[0];
  bool inside = hull.size() >= 3;
  const std::size_t n = hull.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % n];
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + t * ab;
    const double d = (p - q).norm();
    if (d < best) {
      best = d;
      best_q = q;
    }
    if (n >= 3 && cross(a, b, p) < 0) inside = false;
  }
  if (closest != nullptr) *closest = best_q;
  return inside ? -best : best;
}

}  // namespace hoi::geo
