#pragma once
/// \file
/// Small hand-built meshes shared by the core tests. Each is built from first principles (not
/// with the code under test) so the tests that use them can fail.

#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <utility>
#include <vector>

#include "core/common/conventions.h"
#include "core/geometry/tet_mesh.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::test {

/// Axis-aligned cube [lo, lo + size]^3: 8 vertices (index = x + 2y + 4z bits), 12 triangles,
/// counter-clockwise seen from outside.
inline geo::TriMesh cube(const Vec3& lo = Vec3::Zero(), double size = 1.0) {
  geo::TriMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.positions.push_back(lo + size * Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  }
  // Each face as a quad, listed counter-clockwise seen from outside (checked by hand: the
  // right-hand normal of (a, b, c) is the outward axis).
  const std::array<std::array<std::int32_t, 4>, 6> quads = {{
      {0, 4, 6, 2},  // x = 0, normal -x
      {1, 3, 7, 5},  // x = 1, normal +x
      {0, 1, 5, 4},  // y = 0, normal -y
      {2, 6, 7, 3},  // y = 1, normal +y
      {0, 2, 3, 1},  // z = 0, normal -z
      {4, 5, 7, 6},  // z = 1, normal +z
  }};
  for (const auto& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  return mesh;
}

/// The canonical tet (0, e1, e2, e3) as a closed surface, faces from kTetFaces.
inline geo::TriMesh tetrahedron() {
  geo::TriMesh mesh;
  mesh.positions = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  for (const auto& f : geo::kTetFaces) mesh.triangles.push_back({f[0], f[1], f[2]});
  return mesh;
}

/// Appends `b` to `a` (vertex indices of b shifted).
inline geo::TriMesh merge(const geo::TriMesh& a, const geo::TriMesh& b) {
  geo::TriMesh out = a;
  const auto offset = static_cast<std::int32_t>(a.positions.size());
  out.positions.insert(out.positions.end(), b.positions.begin(), b.positions.end());
  for (const auto& t : b.triangles)
    out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return out;
}

/// Applies p -> A p + b to every vertex.
inline geo::TriMesh transformed(const geo::TriMesh& mesh, const Mat3& a, const Vec3& b) {
  geo::TriMesh out = mesh;
  for (Vec3& p : out.positions) p = a * p + b;
  return out;
}

/// A random rotation (uniform enough for tests) from a seeded generator.
inline Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

/// Grid of nx × ny × nz cubes of edge `h` starting at `lo`, each split into the 6 tets of the
/// Kuhn (Freudenthal) subdivision along its (0,0,0)-(1,1,1) diagonal, which is conforming
/// across cells. Every tet is positively oriented. Cells for which `keep(i, j, k)` is false
/// are left out (their vertices stay, unreferenced). Vertex (i, j, k) has index
/// i + (nx + 1) * (j + (ny + 1) * k).
inline geo::TetMesh kuhn_grid(int nx, int ny, int nz, const Vec3& lo, double h,
                              const std::function<bool(int, int, int)>& keep = {}) {
  geo::TetMesh mesh;
  auto index = [&](int i, int j, int k) {
    return static_cast<std::int32_t>(i + (nx + 1) * (j + (ny + 1) * k));
  };
  for (int k = 0; k <= nz; ++k) {
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) mesh.positions.push_back(lo + h * Vec3(i, j, k));
    }
  }
  const std::array<std::array<int, 3>, 6> perms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        if (keep && !keep(i, j, k)) continue;
        for (const auto& perm : perms) {
          std::array<int, 3> c = {i, j, k};
          geo::Tet tet{};
          tet[0] = index(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[static_cast<std::size_t>(perm[static_cast<std::size_t>(s)])];
            tet[static_cast<std::size_t>(s) + 1] = index(c[0], c[1], c[2]);
          }
          const auto p = [&](int v) -> const Vec3& {
            return mesh.positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(v)])];
          };
          if (geo::signed_tet_volume(p(0), p(1), p(2), p(3)) < 0) std::swap(tet[2], tet[3]);
          mesh.tets.push_back(tet);
        }
      }
    }
  }
  return mesh;
}

}  // namespace hoi::test
