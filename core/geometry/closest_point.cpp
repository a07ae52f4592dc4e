#include "core/geometry/closest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hoi::geo {

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

TriangleTree::TriangleTree(TriMesh mesh) : mesh_(std::move(mesh)) {
  std::vector<Eigen::AlignedBox3d> boxes(mesh_.triangles.size());
  for (std::size_t f = 0; f < boxes.size(); ++f) {
    for (std::int32_t v : mesh_.triangles[f])
      boxes[f].extend(mesh_.positions[static_cast<std::size_t>(v)]);
  }
  tree_ = AabbTree(boxes);
}

ClosestPoint TriangleTree::closest(const Vec3& p) const {
  ClosestPoint best;
  double d2 = 0.0;
  best.triangle = tree_.nearest(
      p,
      [&](std::int32_t f) {
        const auto& t = mesh_.triangles[static_cast<std::size_t>(f)];
        const Vec3 q = closest_point_on_triangle(p, mesh_.positions[static_cast<std::size_t>(t[0])],
                                                 mesh_.positions[static_cast<std::size_t>(t[1])],
                                                 mesh_.positions[static_cast<std::size_t>(t[2])]);
        return (q - p).squaredNorm();
      },
      &d2);
  // The winner's point, computed once more rather than cached per candidate.
  if (best.triangle >= 0) {
    const auto& t = mesh_.triangles[static_cast<std::size_t>(best.triangle)];
    best.point = closest_point_on_triangle(p, mesh_.positions[static_cast<std::size_t>(t[0])],
                                           mesh_.positions[static_cast<std::size_t>(t[1])],
                                           mesh_.positions[static_cast<std::size_t>(t[2])]);
  }
  best.distance = std::sqrt(d2);
  return best;
}

ClosestPoint TriangleTree::closest_facing(const Vec3& p, const Vec3& normal, double min_cos) const {
  ClosestPoint best;
  double d2 = 0.0;
  auto corners = [&](std::int32_t f, const Vec3** a, const Vec3** b, const Vec3** c) {
    const auto& t = mesh_.triangles[static_cast<std::size_t>(f)];
    *a = &mesh_.positions[static_cast<std::size_t>(t[0])];
    *b = &mesh_.positions[static_cast<std::size_t>(t[1])];
    *c = &mesh_.positions[static_cast<std::size_t>(t[2])];
  };
  best.triangle = tree_.nearest(
      p,
      [&](std::int32_t f) {
        const Vec3 *a, *b, *c;
        corners(f, &a, &b, &c);
        const Vec3 n = (*b - *a).cross(*c - *a);
        const double len = n.norm();
        if (!(len > 0.0) || n.dot(normal) < min_cos * len)
          return std::numeric_limits<double>::infinity();
        return (closest_point_on_triangle(p, *a, *b, *c) - p).squaredNorm();
      },
      &d2);
  if (best.triangle >= 0 && std::isfinite(d2)) {
    const Vec3 *a, *b, *c;
    corners(best.triangle, &a, &b, &c);
    best.point = closest_point_on_triangle(p, *a, *b, *c);
    best.distance = std::sqrt(d2);
  } else {
    best.triangle = -1;
    best.distance = std::numeric_limits<double>::infinity();
  }
  return best;
}

void vertex_distance_stats(const TriMesh& from, const TriangleTree& to, double* mean, double* max) {
  double s = 0, m = 0;
  for (const Vec3& p : from.positions) {
    const double d = to.closest(p).distance;
    s += d;
    m = std::max(m, d);
  }
  *mean = from.positions.empty() ? 0.0 : s / static_cast<double>(from.positions.size());
  *max = m;
}

}  // namespace hoi::geo
