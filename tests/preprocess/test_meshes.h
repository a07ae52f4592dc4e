#pragma once
// Small meshes with known properties for the preprocess tests.

#include <map>
#include <random>

#include "core/assets/chair_template.h"
#include "core/assets/glass_template.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::test {

/// Axis-aligned box [lo, hi], 12 outward triangles.
inline geo::TriMesh box_mesh(const Vec3& lo, const Vec3& hi) {
  geo::TriMesh m;
  for (int i = 0; i < 8; ++i) {
    m.positions.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                             (i & 4) ? hi.z() : lo.z());
  }
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

/// Box subdivided n times per face edge (a closed genus-0 grid mesh), outward.
inline geo::TriMesh subdivided_box(const Vec3& lo, const Vec3& hi, int n) {
  geo::TriMesh m;
  std::map<std::array<int, 3>, std::int32_t> index;
  auto vid = [&](int i, int j, int k) {
    auto [it, inserted] = index.try_emplace(std::array<int, 3>{i, j, k},
                                            static_cast<std::int32_t>(m.positions.size()));
    if (inserted) {
      m.positions.emplace_back(lo.x() + (hi.x() - lo.x()) * i / n,
                               lo.y() + (hi.y() - lo.y()) * j / n,
                               lo.z() + (hi.z() - lo.z()) * k / n);
    }
    return it->second;
  };
  auto quad = [&](std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d) {
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  };
  for (int u = 0; u < n; ++u) {
    for (int v = 0; v < n; ++v) {
      quad(vid(n, u, v), vid(n, u + 1, v), vid(n, u + 1, v + 1), vid(n, u, v + 1));  // +x
      quad(vid(0, u, v), vid(0, u, v + 1), vid(0, u + 1, v + 1), vid(0, u + 1, v));  // -x
      quad(vid(u, n, v), vid(u, n, v + 1), vid(u + 1, n, v + 1), vid(u + 1, n, v));  // +y
      quad(vid(u, 0, v), vid(u + 1, 0, v), vid(u + 1, 0, v + 1), vid(u, 0, v + 1));  // -y
      quad(vid(u, v, n), vid(u + 1, v, n), vid(u + 1, v + 1, n), vid(u, v + 1, n));  // +z
      quad(vid(u, v, 0), vid(u, v + 1, 0), vid(u + 1, v + 1, 0), vid(u + 1, v, 0));  // -z
    }
  }
  return m;
}

/// Same connectivity, positions moved by p -> a * p + b.
/// The two meshes as one (a soup: parts may touch or overlap).
inline geo::TriMesh merged(const geo::TriMesh& a, const geo::TriMesh& b) {
  geo::TriMesh out = a;
  const auto offset = static_cast<std::int32_t>(a.positions.size());
  out.positions.insert(out.positions.end(), b.positions.begin(), b.positions.end());
  for (auto t : b.triangles) {
    for (auto& v : t) v += offset;
    out.triangles.push_back(t);
  }
  return out;
}

inline geo::TriMesh transformed(const geo::TriMesh& m, const Mat3& a, const Vec3& b) {
  geo::TriMesh out = m;
  for (Vec3& p : out.positions) p = a * p + b;
  return out;
}

/// A random point on the mesh surface: triangle index and barycentric weights.
struct SurfacePoint {
  std::size_t triangle;
  Vec3 bary;
};
inline SurfacePoint random_surface_point(const geo::TriMesh& m, std::mt19937& rng) {
  std::uniform_int_distribution<std::size_t> tri(0, m.triangles.size() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double a = u(rng), b = u(rng);
  if (a + b > 1.0) {
    a = 1.0 - a;
    b = 1.0 - b;
  }
  return {tri(rng), Vec3(1.0 - a - b, a, b)};
}
inline Vec3 evaluate(const geo::TriMesh& m, const SurfacePoint& s) {
  const auto& t = m.triangles[s.triangle];
  return s.bary[0] * m.positions[static_cast<std::size_t>(t[0])] +
         s.bary[1] * m.positions[static_cast<std::size_t>(t[1])] +
         s.bary[2] * m.positions[static_cast<std::size_t>(t[2])];
}

inline geo::TriMesh chair(const assets::ChairParams& p, int resolution = 1) {
  return assets::make_chair(p, {.armrests = false, .resolution = resolution}).value();
}

}  // namespace hoi::test
