#include "core/geometry/tri_mesh.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

namespace hoi::geo {
namespace {

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

}  // namespace

Eigen::AlignedBox3d bounding_box(const TriMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : mesh.positions) box.extend(p);
  return box;
}

int euler_characteristic(const TriMesh& mesh) {
  std::vector<char> used(mesh.positions.size(), 0);
  std::unordered_map<std::uint64_t, int> edges;
  edges.reserve(mesh.triangles.size() * 2);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      used[static_cast<std::size_t>(t[k])] = 1;
      const std::int32_t a = t[k];
      const std::int32_t b = t[(k + 1) % 3];
      edges[edge_key(std::min(a, b), std::max(a, b))] = 1;
    }
  }
  const int v = static_cast<int>(std::count(used.begin(), used.end(), 1));
  return v - static_cast<int>(edges.size()) + static_cast<int>(mesh.triangles.size());
}

Status check_indices_and_finite(const TriMesh& mesh) {
  const auto n = static_cast<std::int64_t>(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!mesh.positions[i].allFinite()) {
      return invalid_argument("vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    for (std::int32_t idx : mesh.triangles[f]) {
      if (idx < 0 || idx >= n) {
        return invalid_argument("triangle " + std::to_string(f) + " references vertex " +
                                std::to_string(idx) + " of " + std::to_string(n));
      }
    }
  }
  return {};
}

Status check_closed_oriented_manifold(const TriMesh& mesh) {
  if (mesh.triangles.empty()) return invalid_argument("mesh has no triangles");
  HOI_RETURN_IF_ERROR(check_indices_and_finite(mesh));
  const double scale = bounding_box(mesh).diagonal().norm();
  std::unordered_map<std::uint64_t, std::int32_t> directed;
  directed.reserve(mesh.triangles.size() * 3);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      return invalid_argument("triangle " + std::to_string(f) + " repeats a vertex");
    }
    const Vec3& a = mesh.positions[static_cast<std::size_t>(t[0])];
    const Vec3& b = mesh.positions[static_cast<std::size_t>(t[1])];
    const Vec3& c = mesh.positions[static_cast<std::size_t>(t[2])];
    if ((b - a).cross(c - a).norm() <= 1e-14 * scale * scale) {
      return invalid_argument("triangle " + std::to_string(f) + " has zero area");
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = edge_key(t[k], t[(k + 1) % 3]);
      if (!directed.emplace(key, static_cast<std::int32_t>(f)).second) {
        return invalid_argument(
            "edge " + std::to_string(t[k]) + "-" + std::to_string(t[(k + 1) % 3]) +
            " is used twice in the same direction (triangles " + std::to_string(directed[key]) +
            " and " + std::to_string(f) + "): non-manifold or inconsistently oriented");
      }
    }
  }
  for (const auto& [key, f] : directed) {
    const auto a = static_cast<std::int32_t>(key >> 32);
    const auto b = static_cast<std::int32_t>(key & 0xffffffffu);
    if (directed.find(edge_key(b, a)) == directed.end()) {
      return invalid_argument("edge " + std::to_string(a) + "-" + std::to_string(b) +
                              " of triangle " + std::to_string(f) +
                              " has no opposite half: the mesh has a hole");
    }
  }
  return {};
}

bool same_connectivity(const TriMesh& a, const TriMesh& b) {
  return a.positions.size() == b.positions.size() && a.triangles == b.triangles;
}

double surface_area(const TriMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.positions[static_cast<std::size_t>(t[0])];
    const Vec3& b = mesh.positions[static_cast<std::size_t>(t[1])];
    const Vec3& c = mesh.positions[static_cast<std::size_t>(t[2])];
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double signed_volume(const TriMesh& mesh) {
  double vol = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.positions[static_cast<std::size_t>(t[0])];
    const Vec3& b = mesh.positions[static_cast<std::size_t>(t[1])];
    const Vec3& c = mesh.positions[static_cast<std::size_t>(t[2])];
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

double mean_edge_length(const TriMesh& mesh) {
  if (mesh.triangles.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      sum += (mesh.positions[static_cast<std::size_t>(t[k])] -
              mesh.positions[static_cast<std::size_t>(t[(k + 1) % 3])])
                 .norm();
    }
  }
  return sum / (3.0 * static_cast<double>(mesh.triangles.size()));
}

int count_flipped(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                  const std::vector<std::array<std::int32_t, 3>>& triangles,
                  bool count_degenerate) {
  int n = 0;
  for (const auto& t : triangles) {
    auto normal = [&](const std::vector<Vec3>& p) {
      const Vec3& a = p[static_cast<std::size_t>(t[0])];
      return Vec3(
          (p[static_cast<std::size_t>(t[1])] - a).cross(p[static_cast<std::size_t>(t[2])] - a));
    };
    const double d = normal(from).dot(normal(to));
    n += (count_degenerate ? d <= 0.0 : d < 0.0) ? 1 : 0;
  }
  return n;
}

}  // namespace hoi::geo
