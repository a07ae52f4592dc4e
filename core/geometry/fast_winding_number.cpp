#include "core/geometry/fast_winding_number.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/geometry/winding_number.h"

namespace hoi::geo {

FastWindingNumber::FastWindingNumber(const TriMesh& mesh, double beta) : mesh_(mesh), beta_(beta) {
  const std::size_t n = mesh.triangles.size();
  order_.resize(n);
  centroids_.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    order_[f] = static_cast<std::int32_t>(f);
    const auto& t = mesh.triangles[f];
    centroids_[f] = (mesh.positions[static_cast<std::size_t>(t[0])] +
                     mesh.positions[static_cast<std::size_t>(t[1])] +
                     mesh.positions[static_cast<std::size_t>(t[2])]) /
                    3.0;
  }
  nodes_.reserve(2 * n / 4 + 2);
  if (n > 0) build(0, static_cast<std::int32_t>(n), 0);
}

std::int32_t FastWindingNumber::build(std::int32_t begin, std::int32_t end, int depth) {
  const auto self = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Node node;
  double area_sum = 0.0;
  Eigen::AlignedBox3d cbox;
  for (std::int32_t i = begin; i < end; ++i) {
    const auto f = static_cast<std::size_t>(order_[static_cast<std::size_t>(i)]);
    const auto& t = mesh_.triangles[f];
    const Vec3& a = mesh_.positions[static_cast<std::size_t>(t[0])];
    const Vec3 cr = (mesh_.positions[static_cast<std::size_t>(t[1])] - a)
                        .cross(mesh_.positions[static_cast<std::size_t>(t[2])] - a);
    const double area = 0.5 * cr.norm();
    node.normal_sum += 0.5 * cr;
    node.center += area * centroids_[f];
    area_sum += area;
    cbox.extend(centroids_[f]);
  }
  node.center = area_sum > 0 ? Vec3(node.center / area_sum) : cbox.center();
  for (std::int32_t i = begin; i < end; ++i) {
    const auto& t = mesh_.triangles[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])];
    for (std::int32_t v : t)
      node.radius = std::max(node.radius,
                             (mesh_.positions[static_cast<std::size_t>(v)] - node.center).norm());
  }
  if (end - begin <= 8 || depth > 40) {
    node.first = begin;
    node.count = end - begin;
    nodes_[static_cast<std::size_t>(self)] = node;
    return self;
  }
  int axis = 0;
  cbox.diagonal().maxCoeff(&axis);
  const std::int32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::int32_t x, std::int32_t y) {
                     return centroids_[static_cast<std::size_t>(x)][axis] <
                            centroids_[static_cast<std::size_t>(y)][axis];
                   });
  node.left = build(begin, mid, depth + 1);
  node.right = build(mid, end, depth + 1);
  nodes_[static_cast<std::size_t>(self)] = node;
  return self;
}

double FastWindingNumber::operator()(const Vec3& p) const {
  if (nodes_.empty()) return 0.0;
  double sum = 0.0;
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    const Vec3 d = n.center - p;
    const double dist = d.norm();
    if (dist > beta_ * n.radius) {
      // Dipole term: the solid angle of a far patch ≈ (c - p)·N / |c - p|³.
      sum += d.dot(n.normal_sum) / (dist * dist * dist);
      continue;
    }
    if (n.left < 0) {
      for (std::int32_t i = n.first; i < n.first + n.count; ++i) {
        const auto& t =
            mesh_.triangles[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])];
        sum += solid_angle(p, mesh_.positions[static_cast<std::size_t>(t[0])],
                           mesh_.positions[static_cast<std::size_t>(t[1])],
                           mesh_.positions[static_cast<std::size_t>(t[2])]);
      }
    } else {
      HOI_CHECK(top + 2 <= 128);  // depth <= 41, so a depth-first stack never gets near this
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return sum / (4.0 * std::numbers::pi);
}

}  // namespace hoi::geo
