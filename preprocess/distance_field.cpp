#include "preprocess/distance_field.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "core/geometry/closest_point.h"
#include "core/geometry/fast_winding_number.h"

namespace hoi::pre {

Status DistanceFieldOptions::validate() const {
  if (!std::isfinite(margin_m) || margin_m < 0)
    return invalid_argument("distance field margin_m must be >= 0");
  if (cells_longest < 2 || cells_longest > 1024)
    return invalid_argument("distance field cells_longest must be 2..1024");
  if (!(min_cell_m > 0) || !(max_cell_m >= min_cell_m) || !std::isfinite(max_cell_m)) {
    return invalid_argument("distance field cell bounds must satisfy 0 < min_cell_m <= max_cell_m");
  }
  return {};
}

Result<geo::DistanceGrid> make_distance_grid(const geo::TriMesh& mesh,
                                             const DistanceFieldOptions& options) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (mesh.triangles.empty()) return invalid_argument("distance field: the mesh has no triangles");
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(mesh));
  const Eigen::AlignedBox3d box = geo::bounding_box(mesh);
  const double longest = box.sizes().maxCoeff();
  if (!(longest > 0)) return invalid_argument("distance field: the mesh has zero extent");
  geo::DistanceGrid g;
  g.cell_m = std::clamp(longest / options.cells_longest, options.min_cell_m, options.max_cell_m);
  g.origin = box.min() - Vec3::Constant(options.margin_m);
  g.points =
      ((box.sizes() + Vec3::Constant(2 * options.margin_m)) / g.cell_m).array().ceil().cast<int>() +
      1;
  g.points = g.points.cwiseMax(2);
  const int nx = g.points.x(), ny = g.points.y(), nz = g.points.z();
  const std::size_t total =
      static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  if (total > (std::size_t{1} << 26))
    return invalid_argument("distance field: more than 64M grid points");
  auto index = [&](int i, int j, int k) {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
  };
  auto point = [&](std::size_t s) {
    const int i = static_cast<int>(s % static_cast<std::size_t>(nx));
    const int j =
        static_cast<int>((s / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny));
    const int k =
        static_cast<int>(s / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
    return Vec3(g.origin + g.cell_m * Vec3(i, j, k));
  };
  // Unsigned distances, slabs over the machine's threads (at most four).
  const geo::TriangleTree tree(mesh);
  std::vector<double> dist(total);
  {
    const int threads =
        static_cast<int>(std::max(1u, std::min(4u, std::thread::hardware_concurrency())));
    auto run = [&](int t) {
      for (int k = t; k < nz; k += threads) {
        for (int j = 0; j < ny; ++j) {
          for (int i = 0; i < nx; ++i) {
            const std::size_t s = index(i, j, k);
            dist[s] = tree.closest(point(s)).distance;
          }
        }
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(run, t);
    run(0);
    for (auto& th : pool) th.join();
  }
  // Signs.
  const double band = 0.87 * g.cell_m;
  const geo::FastWindingNumber winding(mesh);
  std::vector<char> inside(total, 0);
  std::vector<char> seen(total, 0);
  std::vector<std::size_t> queue;
  for (std::size_t s0 = 0; s0 < total; ++s0) {
    if (dist[s0] <= band || seen[s0]) continue;
    seen[s0] = 1;
    queue.assign(1, s0);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t s = queue[q];
      const int i = static_cast<int>(s % static_cast<std::size_t>(nx));
      const int j =
          static_cast<int>((s / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny));
      const int k =
          static_cast<int>(s / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
      const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                            {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
      for (const auto& v : nb) {
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= nx || v[1] >= ny || v[2] >= nz) continue;
        const std::size_t w = index(v[0], v[1], v[2]);
        if (!seen[w] && dist[w] > band) {
          seen[w] = 1;
          queue.push_back(w);
        }
      }
    }
    constexpr int kSamples = 9;
    int votes_in = 0;
    for (int m = 0; m < kSamples; ++m) {
      if (winding(point(queue[queue.size() * static_cast<std::size_t>(m) / kSamples])) > 0.5)
        ++votes_in;
    }
    if (votes_in == kSamples) {
      for (std::size_t s : queue) inside[s] = 1;
    } else if (votes_in > 0) {
      for (std::size_t s : queue) inside[s] = winding(point(s)) > 0.5 ? 1 : 0;
    }
  }
  for (std::size_t s = 0; s < total; ++s) {
    if (dist[s] <= band) inside[s] = winding(point(s)) > 0.5 ? 1 : 0;
  }
  g.values.resize(total);
  for (std::size_t s = 0; s < total; ++s)
    g.values[s] = static_cast<float>(inside[s] ? -dist[s] : dist[s]);
  return g;
}

}  // namespace hoi::pre
