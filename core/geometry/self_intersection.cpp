#include "core/geometry/self_intersection.h"

#include <algorithm>

#include "core/geometry/aabb_tree.h"

namespace hoi::geo {

namespace {

// Two triangles in one plane (normal n) overlap: an edge of one crosses an edge of the other,
// or a vertex of one lies inside the other. Tested in the coordinate plane most orthogonal
// to n.
bool coplanar_overlap(const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& b, const Vec3& n,
                      double tol) {
  int drop = 0;
  n.cwiseAbs().maxCoeff(&drop);
  const int u = (drop + 1) % 3;
  const int v = (drop + 2) % 3;
  auto p2 = [&](const Vec3& p) { return Eigen::Vector2d(p[u], p[v]); };
  auto orient = [](const Eigen::Vector2d& o, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return (p.x() - o.x()) * (q.y() - o.y()) - (p.y() - o.y()) * (q.x() - o.x());
  };
  const double eps = tol * tol;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const auto p = p2(a[static_cast<std::size_t>(i)]),
                 q = p2(a[static_cast<std::size_t>((i + 1) % 3)]);
      const auto r = p2(b[static_cast<std::size_t>(j)]),
                 s = p2(b[static_cast<std::size_t>((j + 1) % 3)]);
      const double d1 = orient(p, q, r), d2 = orient(p, q, s), d3 = orient(r, s, p),
                   d4 = orient(r, s, q);
      if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) &&
          ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))) {
        return true;
      }
    }
  }
  auto inside = [&](const std::array<Vec3, 3>& t, const Vec3& x) {
    const auto p = p2(x);
    const double o0 = orient(p2(t[0]), p2(t[1]), p), o1 = orient(p2(t[1]), p2(t[2]), p),
                 o2 = orient(p2(t[2]), p2(t[0]), p);
    return (o0 > eps && o1 > eps && o2 > eps) || (o0 < -eps && o1 < -eps && o2 < -eps);
  };
  return inside(a, b[0]) || inside(b, a[0]);
}

}  // namespace

bool segment_intersects_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                                 const Vec3& c, double tolerance) {
  const Vec3 n = (b - a).cross(c - a);
  const double area2 = n.norm();
  if (area2 == 0.0) return false;
  const Vec3 unit_n = n / area2;
  const double dp = unit_n.dot(p - a);
  const double dq = unit_n.dot(q - a);
  // Both ends on one side (or both in the plane: coplanar, not handled here).
  if ((dp > tolerance && dq > tolerance) || (dp < -tolerance && dq < -tolerance)) return false;
  if (std::abs(dp) <= tolerance && std::abs(dq) <= tolerance) return false;
  // Opposite sides: the crossing point; an end within tolerance of the plane: that end.
  Vec3 x;
  if (std::abs(dp) <= tolerance) {
    x = p;
  } else if (std::abs(dq) <= tolerance) {
    x = q;
  } else {
    x = p + (dp / (dp - dq)) * (q - p);
  }
  // Barycentric test with an inward tolerance scaled to the triangle.
  const double lb = (c - b).cross(x - b).dot(unit_n) / area2;
  const double lc = (a - c).cross(x - c).dot(unit_n) / area2;
  const double la = 1.0 - lb - lc;
  const double rel = tolerance / std::sqrt(area2);
  return la >= -rel && lb >= -rel && lc >= -rel;
}

bool triangles_cross(const std::array<std::int32_t, 3>& ia, const std::array<Vec3, 3>& a,
                     const std::array<std::int32_t, 3>& ib, const std::array<Vec3, 3>& b,
                     double tol) {
  int shared = 0;
  for (std::int32_t v : ia) {
    if (std::find(ib.begin(), ib.end(), v) != ib.end()) ++shared;
  }
  if (shared >= 2) return false;  // neighbours across an edge: only coplanar folds, skipped
  // Fast rejection: the other triangle's vertices (but shared ones, which lie on the plane)
  // all farther than tol on one side of this one's plane.
  auto one_side = [&](const std::array<std::int32_t, 3>& ip, const std::array<Vec3, 3>& p,
                      const std::array<std::int32_t, 3>& iq, const std::array<Vec3, 3>& q) {
    const Vec3 n = (p[1] - p[0]).cross(p[2] - p[0]);
    const double len = n.norm();
    if (!(len > 0)) return false;
    int above = 0, below = 0, counted = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      if (std::find(ip.begin(), ip.end(), iq[k]) != ip.end()) continue;
      const double d = n.dot(q[k] - p[0]) / len;
      ++counted;
      above += d > tol ? 1 : 0;
      below += d < -tol ? 1 : 0;
    }
    return counted > 0 && (above == counted || below == counted);
  };
  if (one_side(ia, a, ib, b) || one_side(ib, b, ia, a)) return false;
  bool hit = false;
  // Test the edges of each triangle against the other; with one shared vertex only the edge
  // opposite it can cross (the others meet the other triangle at that vertex).
  auto test_edges = [&](const std::array<std::int32_t, 3>& ie, const std::array<Vec3, 3>& e,
                        const std::array<std::int32_t, 3>& it, const std::array<Vec3, 3>& t) {
    for (std::size_t k = 0; k < 3 && !hit; ++k) {
      const std::size_t k1 = (k + 1) % 3;
      if (shared == 1 && (std::find(it.begin(), it.end(), ie[k]) != it.end() ||
                          std::find(it.begin(), it.end(), ie[k1]) != it.end())) {
        continue;
      }
      const double edge_tol = shared == 1 ? -tol : tol;  // strict when a vertex is shared
      hit = segment_intersects_triangle(e[k], e[k1], t[0], t[1], t[2], std::max(edge_tol, 0.0));
    }
  };
  test_edges(ia, a, ib, b);
  test_edges(ib, b, ia, a);
  if (!hit && shared == 0) {
    // Coplanar triangles never cross each other's plane; test their overlap in 2-D.
    const Vec3 n = (a[1] - a[0]).cross(a[2] - a[0]);
    const double len = n.norm();
    if (len > 0) {
      const Vec3 un = n / len;
      bool coplanar = true;
      for (const Vec3& q : b) coplanar &= std::abs(un.dot(q - a[0])) <= tol;
      if (coplanar) hit = coplanar_overlap(a, b, un, tol);
    }
  }
  return hit;
}

std::vector<std::pair<std::int32_t, std::int32_t>> find_self_intersections(
    const TriMesh& mesh, const SelfIntersectionOptions& options) {
  std::vector<std::pair<std::int32_t, std::int32_t>> out;
  const double tol = options.relative_tolerance * bounding_box(mesh).diagonal().norm();
  std::vector<Eigen::AlignedBox3d> boxes(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    for (std::int32_t v : mesh.triangles[f])
      boxes[f].extend(mesh.positions[static_cast<std::size_t>(v)]);
    boxes[f].min().array() -= tol;
    boxes[f].max().array() += tol;
  }
  const AabbTree tree(boxes);
  auto pos = [&](std::int32_t v) -> const Vec3& {
    return mesh.positions[static_cast<std::size_t>(v)];
  };
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& ti = mesh.triangles[i];
    tree.visit_overlapping(boxes[i], [&](std::int32_t j) {
      if (static_cast<std::size_t>(j) <= i) return false;
      const auto& tj = mesh.triangles[static_cast<std::size_t>(j)];
      const bool hit = triangles_cross(ti, {pos(ti[0]), pos(ti[1]), pos(ti[2])}, tj,
                                       {pos(tj[0]), pos(tj[1]), pos(tj[2])}, tol);
      if (hit) {
        out.emplace_back(static_cast<std::int32_t>(i), j);
        if (static_cast<int>(out.size()) >= options.max_reported) return true;
      }
      return false;
    });
    if (static_cast<int>(out.size()) >= options.max_reported) break;
  }
  return out;
}

}  // namespace hoi::geo
