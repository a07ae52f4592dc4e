#pragma once
/// \file
/// A bounding-volume hierarchy over axis-aligned boxes (tets, triangles, anything with a box).
/// Built once, queried many times; queries allocate nothing (fixed-depth stack).

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/common/check.h"

namespace hoi::geo {

class AabbTree {
 public:
  AabbTree() = default;
  /// Builds over `boxes` (item i has box i); leaves hold at most `leaf_size` items.
  explicit AabbTree(const std::vector<Eigen::AlignedBox3d>& boxes, int leaf_size = 4);

  bool empty() const { return nodes_.empty(); }

  /// Calls `visit(item)` for every item whose box contains `p`; stops early when visit
  /// returns true. Returns whether some visit returned true.
  template <typename Visit>
  bool visit_containing(const Eigen::Vector3d& p, Visit&& visit) const {
    return traverse([&](const Eigen::AlignedBox3d& b) { return b.contains(p); }, visit);
  }

  /// The item nearest to `p` by `item_distance2(item)` (squared distance; must be no less
  /// than the squared distance from p to the item's box), visiting nearer nodes first and
  /// pruning by box distance. Returns -1 for an empty tree; `*best_distance2` receives the
  /// distance.
  template <typename ItemDistance2>
  std::int32_t nearest(const Eigen::Vector3d& p, ItemDistance2&& item_distance2,
                       double* best_distance2) const {
    double best = std::numeric_limits<double>::infinity();
    std::int32_t best_item = -1;
    if (!nodes_.empty()) {
      std::int32_t stack[kMaxDepth];
      int top = 0;
      stack[top++] = 0;
      while (top > 0) {
        const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
        if (n.box.squaredExteriorDistance(p) >= best) continue;
        if (n.count > 0) {
          for (std::int32_t i = n.first; i < n.first + n.count; ++i) {
            const std::int32_t item = items_[static_cast<std::size_t>(i)];
            if (boxes_[static_cast<std::size_t>(item)].squaredExteriorDistance(p) >= best) continue;
            const double d2 = item_distance2(item);
            if (d2 < best) {
              best = d2;
              best_item = item;
            }
          }
        } else {
          HOI_CHECK(top + 2 <= kMaxDepth);
          const double dl =
              nodes_[static_cast<std::size_t>(n.first)].box.squaredExteriorDistance(p);
          const double dr =
              nodes_[static_cast<std::size_t>(n.second)].box.squaredExteriorDistance(p);
          // Push the farther child first so the nearer one is visited next.
          stack[top++] = dl < dr ? n.second : n.first;
          stack[top++] = dl < dr ? n.first : n.second;
        }
      }
    }
    if (best_distance2 != nullptr) *best_distance2 = best;
    return best_item;
  }

  /// Same for every item whose box intersects `box`.
  template <typename Visit>
  bool visit_overlapping(const Eigen::AlignedBox3d& box, Visit&& visit) const {
    return traverse([&](const Eigen::AlignedBox3d& b) { return b.intersects(box); }, visit);
  }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    // Inner node (count == 0): children `first` and `second`. Leaf: items_[first,
    // first + count).
    std::int32_t first = 0;
    std::int32_t second = 0;
    std::int32_t count = 0;
  };
  static constexpr int kMaxDepth = 64;

  template <typename Test, typename Visit>
  bool traverse(Test&& test, Visit&& visit) const {
    if (nodes_.empty()) return false;
    std::int32_t stack[kMaxDepth];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
      if (!test(n.box)) continue;
      if (n.count > 0) {
        for (std::int32_t i = n.first; i < n.first + n.count; ++i) {
          const std::int32_t item = items_[static_cast<std::size_t>(i)];
          if (test(boxes_[static_cast<std::size_t>(item)]) && visit(item)) return true;
        }
      } else {
        HOI_CHECK(top + 2 <= kMaxDepth);
        stack[top++] = n.second;
        stack[top++] = n.first;
      }
    }
    return false;
  }

  std::int32_t build(const std::vector<Eigen::Vector3d>& centroids,
                     const std::vector<Eigen::AlignedBox3d>& boxes, std::int32_t begin,
                     std::int32_t end, int leaf_size, int depth);

  std::vector<Node> nodes_;
  std::vector<std::int32_t> items_;
  std::vector<Eigen::AlignedBox3d> boxes_;  // item boxes, tested in leaves
};

}  // namespace hoi::geo
