#include "preprocess/offset_surface.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <thread>
#include <unordered_map>

#include "core/geometry/closest_point.h"
#include "core/geometry/fast_winding_number.h"

namespace hoi::pre {
namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

// Six tets per cube along the diagonal 0–7 (corner bits: x = 1, y = 2, z = 4). Every tet
// has the diagonal as an edge, and neighbouring cubes split shared faces the same way, so the
// tets fill space conformingly and the extracted surface is closed.
constexpr int kCubeTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                                 {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};

}  // namespace

Status OffsetOptions::validate() const {
  if (resolution < 8 || resolution > 512) return invalid_argument("resolution must be 8..512");
  if (!(initial_offset_voxels > 0) || !(growth > 1.0) || max_attempts < 1) {
    return invalid_argument("offset schedule: initial offset > 0, growth > 1, attempts >= 1");
  }
  return {};
}

int triangle_components(const geo::TriMesh& mesh, std::vector<int>* comp) {
  std::vector<int> parent(mesh.positions.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : mesh.triangles) {
    const int a = find_root(parent, t[0]);
    for (int k = 1; k < 3; ++k) {
      const int b = find_root(parent, t[static_cast<std::size_t>(k)]);
      if (a != b) parent[static_cast<std::size_t>(b)] = a;
    }
  }
  std::unordered_map<int, int> label;
  comp->resize(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const int r = find_root(parent, mesh.triangles[f][0]);
    auto [it, inserted] = label.try_emplace(r, static_cast<int>(label.size()));
    (*comp)[f] = it->second;
  }
  return static_cast<int>(label.size());
}

// One grid with the given padding (a fraction of the longest side); tries growing offsets
// until the padding is used up. Fails when no offset that fits reached genus 0.
Result<geo::TriMesh> offset_on_grid(const geo::TriMesh& raw, const OffsetOptions& options, double longest,
                                    const Eigen::AlignedBox3d& box, double pad_fraction, OffsetSummary& local,
                                    const ProgressFn& progress) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const double h = longest / options.resolution;
  local.voxel_m = h;
  double max_offset = options.initial_offset_voxels * h;
  for (int a = 1; a < options.max_attempts; ++a) max_offset *= options.growth;
  // The grid covers the box plus the largest offset tried and a margin of two cells.
  const double pad = std::min(max_offset, pad_fraction * longest) + 2 * h;
  const Vec3 origin = box.min() - Vec3::Constant(pad);
  const Eigen::Vector3i n = ((box.sizes() + Vec3::Constant(2 * pad)) / h).array().ceil().cast<int>() + 1;
  const auto idx = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(n.y()) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(n.x()) + static_cast<std::size_t>(i);
  };
  const std::size_t total = static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y()) * static_cast<std::size_t>(n.z());
  std::vector<double> dist(total);
  const geo::TriangleTree tree(raw);
  {
    // Unsigned distances, split over the cores by z-slabs; the calling thread takes a share
    // and reports progress (callbacks run on the caller's thread only).
    const unsigned threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
    auto slabs = [&](unsigned t, bool report) {
      for (int k = static_cast<int>(t); k < n.z(); k += static_cast<int>(threads)) {
        for (int j = 0; j < n.y(); ++j) {
          for (int i = 0; i < n.x(); ++i) {
            dist[idx(i, j, k)] = tree.closest(origin + h * Vec3(i, j, k)).distance;
          }
        }
        if (report) report_progress(progress, 0.5 * (k + 1) / n.z(), "distance grid");
      }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(slabs, t, false);
    slabs(0, true);
    for (auto& th : pool) th.join();
  }
  const geo::FastWindingNumber winding(raw);
  local.grid_s = std::chrono::duration<double>(Clock::now() - t0).count();

  const auto t1 = Clock::now();
  double offset = options.initial_offset_voxels * h;
  std::vector<double> phi(total);
  std::vector<int> region(total);
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt, offset *= options.growth) {
    // The offset solid must stay inside the grid, or its surface would be cut open.
    if (offset > pad - 1.5 * h) break;
    local.attempts = attempt;
    report_progress(progress, 0.5 + 0.5 * (attempt - 1) / options.max_attempts,
                    "offset " + std::to_string(offset) + " m, attempt " + std::to_string(attempt));
    // Regions of grid points farther than the offset; one winding number per region.
    std::fill(region.begin(), region.end(), -1);
    std::vector<char> region_inside;
    std::vector<std::size_t> queue;
    for (std::size_t s = 0; s < total; ++s) {
      if (dist[s] <= offset || region[s] >= 0) continue;
      const int r = static_cast<int>(region_inside.size());
      region[s] = r;
      queue.assign(1, s);
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const std::size_t c = queue[q];
        const int i = static_cast<int>(c % static_cast<std::size_t>(n.x()));
        const int j = static_cast<int>((c / static_cast<std::size_t>(n.x())) % static_cast<std::size_t>(n.y()));
        const int k = static_cast<int>(c / (static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y())));
        const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
        for (const auto& v : nb) {
          if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= n.x() || v[1] >= n.y() || v[2] >= n.z()) continue;
          const std::size_t w = idx(v[0], v[1], v[2]);
          if (region[w] < 0 && dist[w] > offset) {
            region[w] = r;
            queue.push_back(w);
          }
        }
      }
      region_inside.push_back(winding(origin + h * Vec3(static_cast<double>(s % static_cast<std::size_t>(n.x())),
                                                        static_cast<double>((s / static_cast<std::size_t>(n.x())) % static_cast<std::size_t>(n.y())),
                                                        static_cast<double>(s / (static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y()))))) > 0.5);
    }
    for (std::size_t s = 0; s < total; ++s) {
      double v = dist[s] - offset;
      if (v > 0 && region_inside[static_cast<std::size_t>(region[s])]) v = -v;
      phi[s] = v == 0.0 ? 1e-12 * h : v;  // no grid value exactly on the level set
    }
    // Marching tetrahedra; vertices on grid edges shared through an edge key.
    geo::TriMesh surface;
    std::unordered_map<std::uint64_t, std::int32_t> edge_vertex;
    auto vertex_on = [&](std::size_t a, std::size_t b, const Vec3& pa, const Vec3& pb) {
      const std::uint64_t key = a < b ? (static_cast<std::uint64_t>(a) << 32) | b : (static_cast<std::uint64_t>(b) << 32) | a;
      auto [it, inserted] = edge_vertex.try_emplace(key, static_cast<std::int32_t>(surface.positions.size()));
      if (inserted) {
        const double t = phi[a] / (phi[a] - phi[b]);
        surface.positions.push_back(pa + t * (pb - pa));
      }
      return it->second;
    };
    for (int k = 0; k + 1 < n.z(); ++k) {
      for (int j = 0; j + 1 < n.y(); ++j) {
        for (int i = 0; i + 1 < n.x(); ++i) {
          std::size_t corner[8];
          Vec3 pos[8];
          bool any_in = false, any_out = false;
          for (int c = 0; c < 8; ++c) {
            const int ci = i + (c & 1), cj = j + ((c >> 1) & 1), ck = k + ((c >> 2) & 1);
            corner[c] = idx(ci, cj, ck);
            pos[c] = origin + h * Vec3(ci, cj, ck);
            (phi[corner[c]] < 0 ? any_in : any_out) = true;
          }
          if (!any_in || !any_out) continue;
          for (const auto& tet : kCubeTets) {
            int in[4], out[4], ni = 0, no = 0;
            for (int v : tet) (phi[corner[v]] < 0 ? in[ni++] : out[no++]) = v;
            if (ni == 0 || no == 0) continue;
            // Orientation: normals point from inside (phi < 0) to outside; fixed below by
            // the signed volume test per triangle against the tet's inside vertex.
            auto emit = [&](std::int32_t a, std::int32_t b, std::int32_t c, const Vec3& inside_point) {
              const Vec3& pa = surface.positions[static_cast<std::size_t>(a)];
              const Vec3 nrm = (surface.positions[static_cast<std::size_t>(b)] - pa).cross(surface.positions[static_cast<std::size_t>(c)] - pa);
              if (nrm.dot(inside_point - pa) > 0) std::swap(b, c);
              surface.triangles.push_back({a, b, c});
            };
            if (ni == 1 || no == 1) {
              const bool single_in = ni == 1;
              const int apex = single_in ? in[0] : out[0];
              const int* others = single_in ? out : in;
              std::int32_t v[3];
              for (int e = 0; e < 3; ++e) v[e] = vertex_on(corner[apex], corner[others[e]], pos[apex], pos[others[e]]);
              const Vec3 inside_point = single_in ? pos[apex] : (pos[others[0]] + pos[others[1]] + pos[others[2]]) / 3.0;
              emit(v[0], v[1], v[2], inside_point);
            } else {
              // Two in, two out: a quad across the four mixed edges.
              const std::int32_t a = vertex_on(corner[in[0]], corner[out[0]], pos[in[0]], pos[out[0]]);
              const std::int32_t b = vertex_on(corner[in[0]], corner[out[1]], pos[in[0]], pos[out[1]]);
              const std::int32_t c = vertex_on(corner[in[1]], corner[out[1]], pos[in[1]], pos[out[1]]);
              const std::int32_t d = vertex_on(corner[in[1]], corner[out[0]], pos[in[1]], pos[out[0]]);
              const Vec3 inside_point = 0.5 * (pos[in[0]] + pos[in[1]]);
              emit(a, b, c, inside_point);
              emit(a, c, d, inside_point);
            }
          }
        }
      }
    }
    if (surface.triangles.empty()) continue;
    // Keep the largest component; the rest (stray bits) is dropped and counted.
    std::vector<int> comp;
    const int ncomp = triangle_components(surface, &comp);
    std::vector<int> count(static_cast<std::size_t>(ncomp), 0);
    for (int c : comp) ++count[static_cast<std::size_t>(c)];
    const int keep = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
    geo::TriMesh kept;
    std::vector<std::int32_t> remap(surface.positions.size(), -1);
    for (std::size_t f = 0; f < surface.triangles.size(); ++f) {
      if (comp[f] != keep) continue;
      std::array<std::int32_t, 3> t{};
      for (int e = 0; e < 3; ++e) {
        const auto v = static_cast<std::size_t>(surface.triangles[f][static_cast<std::size_t>(e)]);
        if (remap[v] < 0) {
          remap[v] = static_cast<std::int32_t>(kept.positions.size());
          kept.positions.push_back(surface.positions[v]);
        }
        t[static_cast<std::size_t>(e)] = remap[v];
      }
      kept.triangles.push_back(t);
    }
    local.euler_characteristic = geo::euler_characteristic(kept);
    local.dropped_components = ncomp - 1;
    if (local.euler_characteristic == 2 && geo::check_closed_oriented_manifold(kept).ok()) {
      local.offset_m = offset;
      local.extract_s = std::chrono::duration<double>(Clock::now() - t1).count();
      return kept;
    }
  }
  return failed_precondition("no genus-0 offset surface up to an offset of " + std::to_string(offset / options.growth) +
                             " m (Euler characteristic " + std::to_string(local.euler_characteristic) +
                             "); raise the attempts or lower the resolution");
}

Result<geo::TriMesh> genus0_offset_surface(const geo::TriMesh& raw, const OffsetOptions& options,
                                           OffsetSummary* summary) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (raw.triangles.empty()) return invalid_argument("the mesh has no triangles");
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(raw));
  OffsetSummary local;
  const Eigen::AlignedBox3d box = geo::bounding_box(raw);
  const double longest = box.sizes().maxCoeff();
  if (!(longest > 0)) return invalid_argument("the mesh is degenerate (zero extent)");
  // A small margin first (fast: most objects need a voxel or two of offset), a wide one
  // when holes need a large offset to close (a torus needs its hole's radius).
  Result<geo::TriMesh> out = offset_on_grid(raw, options, longest, box, 0.25, local, sub_progress(options.progress, 0.0, 0.5));
  if (!out.ok()) out = offset_on_grid(raw, options, longest, box, 0.75, local, sub_progress(options.progress, 0.5, 1.0));
  if (out.ok()) report_progress(options.progress, 1.0, "genus-0 offset surface");
  if (out.ok() && summary != nullptr) *summary = local;
  return out;
}

}  // namespace hoi::pre
