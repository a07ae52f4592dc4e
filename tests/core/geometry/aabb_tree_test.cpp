#include "core/geometry/aabb_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "tests/core/known_bug.h"

namespace hoi::geo {
namespace {

std::vector<Eigen::AlignedBox3d> random_boxes(std::mt19937& rng, int n, double max_extent) {
  std::uniform_real_distribution<double> pos(-1.0, 1.0);
  std::uniform_real_distribution<double> ext(0.0, max_extent);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d lo(pos(rng), pos(rng), pos(rng));
    const Eigen::Vector3d size(ext(rng), ext(rng), ext(rng));
    boxes.emplace_back(lo, lo + size);
  }
  return boxes;
}

std::vector<std::int32_t> containing(const AabbTree& tree, const Eigen::Vector3d& p) {
  std::vector<std::int32_t> out;
  EXPECT_FALSE(tree.visit_containing(p, [&](std::int32_t i) {
    out.push_back(i);
    return false;
  }));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::int32_t> overlapping(const AabbTree& tree, const Eigen::AlignedBox3d& box) {
  std::vector<std::int32_t> out;
  EXPECT_FALSE(tree.visit_overlapping(box, [&](std::int32_t i) {
    out.push_back(i);
    return false;
  }));
  std::sort(out.begin(), out.end());
  return out;
}

TEST(AabbTree, EmptyTreeVisitsNothing) {
  const AabbTree none;
  EXPECT_TRUE(none.empty());
  const AabbTree built(std::vector<Eigen::AlignedBox3d>{});
  EXPECT_TRUE(built.empty());
  int visits = 0;
  EXPECT_FALSE(built.visit_containing(Eigen::Vector3d::Zero(), [&](std::int32_t) {
    ++visits;
    return true;
  }));
  EXPECT_FALSE(none.visit_overlapping(
      Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1)),
      [&](std::int32_t) {
        ++visits;
        return true;
      }));
  EXPECT_EQ(visits, 0);
}

// What callers (the tet locator, the self-intersection test) rely on: every item whose box
// passes the test is visited, exactly once, for several leaf sizes.
TEST(AabbTree, VisitContainingFindsEveryContainingBox) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> q(-1.3, 2.3);
  for (int leaf_size : {1, 2, 4, 16}) {
    for (int n : {1, 7, 100, 1000}) {
      const auto boxes = random_boxes(rng, n, 0.5);
      const AabbTree tree(boxes, leaf_size);
      ASSERT_FALSE(tree.empty());
      for (int i = 0; i < 300; ++i) {
        const Eigen::Vector3d p(q(rng), q(rng), q(rng));
        const std::vector<std::int32_t> got = containing(tree, p);
        ASSERT_TRUE(std::adjacent_find(got.begin(), got.end()) == got.end()) << "visited twice";
        for (int b = 0; b < n; ++b) {
          if (boxes[static_cast<std::size_t>(b)].contains(p)) {
            ASSERT_TRUE(std::binary_search(got.begin(), got.end(), b))
                << "leaf " << leaf_size << " n " << n << " missed box " << b;
          }
        }
        if (leaf_size == 1) {  // with one item per leaf the leaf box is the item's box
          for (std::int32_t b : got) EXPECT_TRUE(boxes[static_cast<std::size_t>(b)].contains(p));
        }
      }
      // Box corners are contained (closed boxes).
      for (int b = 0; b < std::min(n, 50); ++b) {
        const auto hits = containing(tree, boxes[static_cast<std::size_t>(b)].max());
        EXPECT_TRUE(std::binary_search(hits.begin(), hits.end(), b));
      }
    }
  }
}

TEST(AabbTree, VisitOverlappingFindsEveryOverlappingBox) {
  std::mt19937 rng(43);
  for (int leaf_size : {1, 4, 9}) {
    const auto boxes = random_boxes(rng, 500, 0.3);
    const AabbTree tree(boxes, leaf_size);
    const auto queries = random_boxes(rng, 300, 0.6);
    for (const auto& query : queries) {
      const std::vector<std::int32_t> got = overlapping(tree, query);
      ASSERT_TRUE(std::adjacent_find(got.begin(), got.end()) == got.end());
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        if (boxes[b].intersects(query)) {
          ASSERT_TRUE(std::binary_search(got.begin(), got.end(), static_cast<std::int32_t>(b)));
        }
      }
    }
  }
}

// The header promises visits for items "whose box contains p", nothing more.
TEST(AabbTree, VisitsOnlyItemsWhoseBoxPasses) {
  std::mt19937 rng(45);
  std::uniform_real_distribution<double> q(-1.3, 2.3);
  for (int leaf_size : {2, 4, 16}) {
    const auto boxes = random_boxes(rng, 300, 0.5);
    const AabbTree tree(boxes, leaf_size);
    for (int i = 0; i < 300; ++i) {
      const Eigen::Vector3d p(q(rng), q(rng), q(rng));
      std::vector<std::int32_t> expected;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        if (boxes[b].contains(p)) expected.push_back(static_cast<std::int32_t>(b));
      }
      ASSERT_EQ(containing(tree, p), expected) << "leaf size " << leaf_size;
    }
    const auto queries = random_boxes(rng, 100, 0.6);
    for (const auto& query : queries) {
      std::vector<std::int32_t> expected;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        if (boxes[b].intersects(query)) expected.push_back(static_cast<std::int32_t>(b));
      }
      ASSERT_EQ(overlapping(tree, query), expected) << "leaf size " << leaf_size;
    }
  }
}

TEST(AabbTree, FlatAndPointBoxes) {
  // Zero-extent boxes (points on a 4x4x4 lattice) are still found; with one item per leaf,
  // only the right one is.
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < 64; ++i) {
    const Eigen::Vector3d p(i % 4, (i / 4) % 4, i / 16);
    boxes.emplace_back(p, p);
  }
  for (int leaf_size : {1, 3}) {
    const AabbTree tree(boxes, leaf_size);
    for (int i = 0; i < 64; ++i) {
      const auto hits = containing(tree, boxes[static_cast<std::size_t>(i)].min());
      EXPECT_TRUE(std::binary_search(hits.begin(), hits.end(), i));
      if (leaf_size == 1) {
        EXPECT_EQ(hits, std::vector<std::int32_t>{i});
      }
    }
    EXPECT_TRUE(containing(tree, Eigen::Vector3d(-0.5, 0.0, 0.0)).empty());
    EXPECT_TRUE(containing(tree, Eigen::Vector3d(0.0, 0.0, 3.5)).empty());
  }
}

TEST(AabbTree, IdenticalBoxesDoNotBreakTheBuild) {
  // All centroids equal: the median split cannot separate them; every item must still be
  // reported exactly once.
  const Eigen::AlignedBox3d unit(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  const std::vector<Eigen::AlignedBox3d> boxes(5000, unit);
  const AabbTree tree(boxes, 2);
  const auto hits = containing(tree, Eigen::Vector3d::Constant(0.5));
  ASSERT_EQ(hits.size(), boxes.size());
  for (std::size_t i = 0; i < hits.size(); ++i) EXPECT_EQ(hits[i], static_cast<std::int32_t>(i));
  EXPECT_TRUE(containing(tree, Eigen::Vector3d::Constant(1.5)).empty());
}

TEST(AabbTree, StopsAtFirstAcceptedVisit) {
  std::mt19937 rng(44);
  const auto boxes = random_boxes(rng, 200, 2.0);  // large boxes: many contain the origin
  const AabbTree tree(boxes, 4);
  const Eigen::Vector3d p = Eigen::Vector3d::Constant(0.5);
  const auto all = containing(tree, p);
  ASSERT_GE(all.size(), 3u);
  int visits = 0;
  std::int32_t accepted = -1;
  EXPECT_TRUE(tree.visit_containing(p, [&](std::int32_t i) {
    ++visits;
    if (visits == 3) {
      accepted = i;
      return true;
    }
    return false;
  }));
  EXPECT_EQ(visits, 3);
  EXPECT_TRUE(std::binary_search(all.begin(), all.end(), accepted));
  // Accepting nothing visits everything once and reports false.
  std::multiset<std::int32_t> seen;
  EXPECT_FALSE(tree.visit_containing(p, [&](std::int32_t i) {
    seen.insert(i);
    return false;
  }));
  EXPECT_EQ(seen.size(), all.size());
  EXPECT_EQ(std::set<std::int32_t>(seen.begin(), seen.end()).size(), all.size());
}

}  // namespace
}  // namespace hoi::geo
