#include "core/geometry/closest_point.h"

#include <algorithm>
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
  const std::size_t n = mesh_.triangles.size();
  if (n == 0) return;
  boxes_.resize(n);
  order_.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    for (std::int32_t v : mesh_.triangles[f]) boxes_[f].extend(mesh_.positions[static_cast<std::size_t>(v)]);
    order_[f] = static_cast<std::int32_t>(f);
  }
  nodes_.reserve(2 * n);
  build(0, static_cast<std::int32_t>(n), 0);
}

std::int32_t TriangleTree::build(std::int32_t begin, std::int32_t end, int depth) {
  const auto self = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, cbox;
  for (std::int32_t i = begin; i < end; ++i) {
    const auto& b = boxes_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])];
    box.extend(b);
    cbox.extend(b.center());
  }
  nodes_[static_cast<std::size_t>(self)].box = box;
  if (end - begin <= 4 || depth > 40) {
    nodes_[static_cast<std::size_t>(self)].first = begin;
    nodes_[static_cast<std::size_t>(self)].count = end - begin;
    return self;
  }
  int axis = 0;
  cbox.diagonal().maxCoeff(&axis);
  const std::int32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::int32_t x, std::int32_t y) {
                     return boxes_[static_cast<std::size_t>(x)].center()[axis] <
                            boxes_[static_cast<std::size_t>(y)].center()[axis];
                   });
  const std::int32_t l = build(begin, mid, depth + 1);
  const std::int32_t r = build(mid, end, depth + 1);
  nodes_[static_cast<std::size_t>(self)].left = l;
  nodes_[static_cast<std::size_t>(self)].right = r;
  return self;
}

ClosestPoint TriangleTree::closest(const Vec3& p) const {
  ClosestPoint best;
  best.distance = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  double best_d2 = std::numeric_limits<double>::infinity();
  std::int32_t stack[96];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    if (n.box.squaredExteriorDistance(p) >= best_d2) continue;
    if (n.left < 0) {
      for (std::int32_t i = n.first; i < n.first + n.count; ++i) {
        const auto f = static_cast<std::size_t>(order_[static_cast<std::size_t>(i)]);
        const auto& t = mesh_.triangles[f];
        const Vec3 q = closest_point_on_triangle(p, mesh_.positions[static_cast<std::size_t>(t[0])],
                                                 mesh_.positions[static_cast<std::size_t>(t[1])],
                                                 mesh_.positions[static_cast<std::size_t>(t[2])]);
        const double d2 = (q - p).squaredNorm();
        if (d2 < best_d2) {
          best_d2 = d2;
          best.point = q;
          best.triangle = static_cast<std::int32_t>(f);
        }
      }
    } else if (top + 2 <= 96) {
      // Visit the nearer child first.
      const double dl = nodes_[static_cast<std::size_t>(n.left)].box.squaredExteriorDistance(p);
      const double dr = nodes_[static_cast<std::size_t>(n.right)].box.squaredExteriorDistance(p);
      if (dl < dr) {
        stack[top++] = n.right;
        stack[top++] = n.left;
      } else {
        stack[top++] = n.left;
        stack[top++] = n.right;
      }
    }
  }
  best.distance = std::sqrt(best_d2);
  return best;
}

}  // namespace hoi::geo
