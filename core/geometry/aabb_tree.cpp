#include "core/geometry/aabb_tree.h"

#include <algorithm>

namespace hoi::geo {

AabbTree::AabbTree(const std::vector<Eigen::AlignedBox3d>& boxes, int leaf_size) {
  HOI_CHECK(leaf_size >= 1);
  if (boxes.empty()) return;
  boxes_ = boxes;
  items_.resize(boxes.size());
  std::vector<Eigen::Vector3d> centroids(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    items_[i] = static_cast<std::int32_t>(i);
    centroids[i] = boxes[i].center();
  }
  nodes_.reserve(2 * boxes.size() / static_cast<std::size_t>(leaf_size) + 2);
  build(centroids, boxes, 0, static_cast<std::int32_t>(boxes.size()), leaf_size, 0);
}

// Median split on the widest centroid axis keeps the depth near log2(n / leaf_size), far
// below kMaxDepth; the depth cap only guards degenerate input (all centroids equal).
std::int32_t AabbTree::build(const std::vector<Eigen::Vector3d>& centroids,
                             const std::vector<Eigen::AlignedBox3d>& boxes, std::int32_t begin,
                             std::int32_t end, int leaf_size, int depth) {
  const auto self = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box;
  Eigen::AlignedBox3d cbox;
  for (std::int32_t i = begin; i < end; ++i) {
    const auto item = static_cast<std::size_t>(items_[static_cast<std::size_t>(i)]);
    box.extend(boxes[item]);
    cbox.extend(centroids[item]);
  }
  nodes_[static_cast<std::size_t>(self)].box = box;
  if (end - begin <= leaf_size || depth >= kMaxDepth / 2 - 1) {
    nodes_[static_cast<std::size_t>(self)].first = begin;
    nodes_[static_cast<std::size_t>(self)].count = end - begin;
    return self;
  }
  int axis = 0;
  cbox.diagonal().maxCoeff(&axis);
  const std::int32_t mid = begin + (end - begin) / 2;
  std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                   [&](std::int32_t a, std::int32_t b) {
                     return centroids[static_cast<std::size_t>(a)][axis] <
                            centroids[static_cast<std::size_t>(b)][axis];
                   });
  const std::int32_t left = build(centroids, boxes, begin, mid, leaf_size, depth + 1);
  const std::int32_t right = build(centroids, boxes, mid, end, leaf_size, depth + 1);
  Node& n = nodes_[static_cast<std::size_t>(self)];
  n.first = left;
  n.second = right;
  n.count = 0;
  return self;
}

}  // namespace hoi::geo
