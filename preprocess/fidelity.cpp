#include "preprocess/fidelity.h"

#include <algorithm>
#include <random>

#include "core/geometry/fast_winding_number.h"

namespace hoi::pre {

DistanceStats summarize_distances(std::vector<double> d) {
  DistanceStats s;
  s.samples = static_cast<int>(d.size());
  if (d.empty()) return s;
  double sum = 0;
  for (double x : d) sum += x;
  s.mean_m = sum / static_cast<double>(d.size());
  const auto k = static_cast<std::size_t>(0.95 * static_cast<double>(d.size() - 1) + 0.5);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  s.p95_m = d[k];
  s.max_m = *std::max_element(d.begin(), d.end());
  return s;
}

std::vector<Vec3> sample_surface(const geo::TriMesh& mesh, int count, std::uint32_t seed) {
  std::vector<Vec3> out;
  if (mesh.triangles.empty() || count <= 0) return out;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    const Vec3& a = mesh.positions[static_cast<std::size_t>(t[0])];
    total += 0.5 * (mesh.positions[static_cast<std::size_t>(t[1])] - a)
                       .cross(mesh.positions[static_cast<std::size_t>(t[2])] - a)
                       .norm();
    cumulative[f] = total;
  }
  if (!(total > 0)) return out;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double r = u(rng) * total;
    const auto f = static_cast<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin());
    const auto& t = mesh.triangles[std::min(f, mesh.triangles.size() - 1)];
    double a = u(rng), b = u(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    out.push_back((1 - a - b) * mesh.positions[static_cast<std::size_t>(t[0])] +
                  a * mesh.positions[static_cast<std::size_t>(t[1])] +
                  b * mesh.positions[static_cast<std::size_t>(t[2])]);
  }
  return out;
}

SurfaceDeviation surface_deviation(const geo::TriMesh& raw, const geo::TriMesh& surface,
                                   int samples) {
  SurfaceDeviation dev;
  const geo::TriangleTree raw_tree(raw), surface_tree(surface);
  std::vector<double> d;
  const geo::FastWindingNumber winding(raw);
  const double eps = 1e-3 * geo::bounding_box(raw).diagonal().norm();
  for (const Vec3& p : sample_surface(raw, samples, 1)) {
    const geo::ClosestPoint c = raw_tree.closest(p);
    const auto& t = raw.triangles[static_cast<std::size_t>(c.triangle)];
    const Vec3& a = raw.positions[static_cast<std::size_t>(t[0])];
    const Vec3 n = (raw.positions[static_cast<std::size_t>(t[1])] - a)
                       .cross(raw.positions[static_cast<std::size_t>(t[2])] - a);
    if (n.norm() > 0 && winding(p + eps * n.normalized()) > 0.4 &&
        winding(p - eps * n.normalized()) > 0.4) {
      ++dev.buried_raw_samples;
      continue;
    }
    d.push_back(surface_tree.closest(p).distance);
  }
  dev.raw_to_surface = summarize_distances(std::move(d));
  d.clear();
  for (const Vec3& p : sample_surface(surface, samples, 2))
    d.push_back(raw_tree.closest(p).distance);
  dev.surface_to_raw = summarize_distances(std::move(d));
  dev.extent_growth_m = geo::bounding_box(surface).sizes() - geo::bounding_box(raw).sizes();
  return dev;
}

}  // namespace hoi::pre
