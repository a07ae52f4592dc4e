#include "preprocess/genus0_surface.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <queue>
#include <thread>
#include <unordered_map>
#include <utility>

#include "core/geometry/closest_point.h"
#include "core/geometry/fast_winding_number.h"
#include "preprocess/kuhn_topology.h"
#include "preprocess/marching_tets.h"

namespace hoi::pre {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

// Runs body(z) for every z-slab 0..nz-1 over up to four threads; the calling thread takes a
// share and reports progress (callbacks run on the caller's thread only).
template <class Body>
void for_slabs(int nz, const ProgressFn& progress, double begin, double end, const char* what,
               Body body) {
  const unsigned threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  auto run = [&](unsigned t, bool report) {
    for (int k = static_cast<int>(t); k < nz; k += static_cast<int>(threads)) {
      body(k);
      if (report) report_progress(progress, begin + (end - begin) * (k + 1) / nz, what);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(run, t, false);
  run(0, true);
  for (auto& th : pool) th.join();
}

// Neighbour k of point s as a flat index step (the grid is x-fastest).
std::array<std::ptrdiff_t, kuhn::kNeighbours> neighbour_steps(const GridFrame& g) {
  std::array<std::ptrdiff_t, kuhn::kNeighbours> step{};
  const auto nx = static_cast<std::ptrdiff_t>(g.cells.x()),
             ny = static_cast<std::ptrdiff_t>(g.cells.y());
  for (int k = 0; k < kuhn::kNeighbours; ++k) {
    const Eigen::Vector3i& d = kuhn::neighbour_offsets()[static_cast<std::size_t>(k)];
    step[static_cast<std::size_t>(k)] = d.x() + nx * (d.y() + ny * d.z());
  }
  return step;
}

bool on_border(const GridFrame& g, std::size_t s) {
  const Eigen::Vector3i c = g.coords(s);
  return c.x() == 0 || c.y() == 0 || c.z() == 0 || c.x() + 1 == g.cells.x() ||
         c.y() + 1 == g.cells.y() || c.z() + 1 == g.cells.z();
}

// Connected components (Kuhn adjacency) of the points where `member` is true; -1 elsewhere.
int label_components(const GridFrame& g, const std::vector<char>& member, std::vector<int>* label) {
  const auto step = neighbour_steps(g);
  label->assign(g.size(), -1);
  std::vector<std::size_t> queue;
  int count = 0;
  for (std::size_t s = 0; s < g.size(); ++s) {
    if (!member[s] || (*label)[s] >= 0) continue;
    (*label)[s] = count;
    queue.assign(1, s);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t c = queue[q];
      const bool border = on_border(g, c);
      const Eigen::Vector3i cc = border ? g.coords(c) : Eigen::Vector3i::Zero();
      for (int k = 0; k < kuhn::kNeighbours; ++k) {
        if (border) {
          const Eigen::Vector3i w = cc + kuhn::neighbour_offsets()[static_cast<std::size_t>(k)];
          if ((w.array() < 0).any() || (w.array() >= g.cells.array()).any()) continue;
        }
        const auto u = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(c) +
                                                step[static_cast<std::size_t>(k)]);
        if (member[u] && (*label)[u] < 0) {
          (*label)[u] = count;
          queue.push_back(u);
        }
      }
    }
    ++count;
  }
  return count;
}

// Squared Euclidean distance transform, in grid units, to the nearest point where `feature`
// is set (Felzenszwalb & Huttenlocher 2012: the lower envelope of parabolas, one pass per
// axis). Points with no feature on the grid get a huge value.
std::vector<float> squared_distance_transform(const GridFrame& g,
                                              const std::vector<char>& feature) {
  constexpr float kFar = 1e20f;
  std::vector<float> f(g.size());
  for (std::size_t s = 0; s < g.size(); ++s) f[s] = feature[s] ? 0.0f : kFar;
  const int n_max = g.cells.maxCoeff();
  std::vector<float> line(static_cast<std::size_t>(n_max)), out(static_cast<std::size_t>(n_max)),
      z(static_cast<std::size_t>(n_max) + 1);
  std::vector<int> v(static_cast<std::size_t>(n_max));
  auto pass = [&](int n) {
    int k = 0;
    v[0] = 0;
    z[0] = -kFar;
    z[1] = kFar;
    for (int q = 1; q < n; ++q) {
      const float fq = line[static_cast<std::size_t>(q)];
      float sx = 0;
      while (true) {
        const int p = v[static_cast<std::size_t>(k)];
        sx = ((fq + static_cast<float>(q) * static_cast<float>(q)) -
              (line[static_cast<std::size_t>(p)] + static_cast<float>(p) * static_cast<float>(p))) /
             (2.0f * static_cast<float>(q - p));
        if (sx <= z[static_cast<std::size_t>(k)] && k > 0) {
          --k;
        } else {
          break;
        }
      }
      if (sx <= z[static_cast<std::size_t>(k)]) {  // k == 0: q's parabola dominates everywhere left
        v[0] = q;
        z[0] = -kFar;
        z[1] = kFar;
        continue;
      }
      ++k;
      v[static_cast<std::size_t>(k)] = q;
      z[static_cast<std::size_t>(k)] = sx;
      z[static_cast<std::size_t>(k) + 1] = kFar;
    }
    k = 0;
    for (int q = 0; q < n; ++q) {
      while (z[static_cast<std::size_t>(k) + 1] < static_cast<float>(q)) ++k;
      const int p = v[static_cast<std::size_t>(k)];
      const float d = static_cast<float>(q - p);
      out[static_cast<std::size_t>(q)] = std::min(kFar, d * d + line[static_cast<std::size_t>(p)]);
    }
  };
  const std::ptrdiff_t stride[3] = {1, g.cells.x(),
                                    static_cast<std::ptrdiff_t>(g.cells.x()) * g.cells.y()};
  for (int axis = 0; axis < 3; ++axis) {
    const int n = g.cells[axis];
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int u = 0; u < g.cells[a2]; ++u) {
      for (int w = 0; w < g.cells[a1]; ++w) {
        const std::ptrdiff_t base = stride[a1] * w + stride[a2] * u;
        for (int q = 0; q < n; ++q)
          line[static_cast<std::size_t>(q)] = f[static_cast<std::size_t>(base + stride[axis] * q)];
        pass(n);
        for (int q = 0; q < n; ++q)
          f[static_cast<std::size_t>(base + stride[axis] * q)] = out[static_cast<std::size_t>(q)];
      }
    }
  }
  return f;
}

}  // namespace

const char* to_string(TopologySite::Kind kind) {
  switch (kind) {
    case TopologySite::Kind::kCut:
      return "cut";
    case TopologySite::Kind::kFill:
      return "fill";
    case TopologySite::Kind::kDropped:
      return "dropped";
  }
  return "?";
}

Status Genus0Options::validate() const {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m))
    return invalid_argument("voxel_m must be positive");
  if (min_cells < 8 || max_cells > 512 || min_cells > max_cells) {
    return invalid_argument("need 8 <= min_cells <= max_cells <= 512");
  }
  if (cells != 0 && (cells < 8 || cells > 512))
    return invalid_argument("cells must be 0 (from voxel_m) or lie in [8, 512]");
  if (!(band_voxels >= 0.5 && band_voxels <= 4))
    return invalid_argument("band_voxels must lie in [0.5, 4]");
  if (!(fill_max_voxels >= 0 && fill_max_voxels <= 16))
    return invalid_argument("fill_max_voxels must lie in [0, 16]");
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

Result<geo::TriMesh> genus0_surface(const geo::TriMesh& raw, const Genus0Options& options,
                                    Genus0Summary* summary) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (raw.triangles.empty()) return invalid_argument("the mesh has no triangles");
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(raw));
  const Eigen::AlignedBox3d box = geo::bounding_box(raw);
  const double longest = box.sizes().maxCoeff();
  if (!(longest > 0)) return invalid_argument("the mesh is degenerate (zero extent)");
  if (geo::surface_area(raw) <= 1e-12 * longest * longest)
    return invalid_argument("the mesh has no area");
  const ProgressFn& progress = options.progress;
  Genus0Summary local;

  // --- The grid: voxel h, a margin that keeps every candidate point 3 cells off the border.
  const auto t_grid = Clock::now();
  const double h = options.cells > 0
                       ? longest / options.cells
                       : std::max(std::min(options.voxel_m, longest / options.min_cells),
                                  longest / options.max_cells);
  const double band = options.band_voxels * h;
  const double fill = options.fill_max_voxels * h;
  const double pad = band + fill + 3 * h;
  GridFrame g;
  g.voxel_m = h;
  // Half a voxel more: a face on the bounding box (and the band offset around it) then lies
  // midway between grid planes. On a grid plane, rounding alone would decide which of its
  // points are in S, and the surface would zigzag across the plane.
  g.origin_m = box.min() - Vec3::Constant(pad + 0.5 * h);
  g.cells = ((box.sizes() + Vec3::Constant(2 * pad + h)) / h).array().ceil().cast<int>() + 1;
  local.voxel_m = h;
  local.cells = g.cells;
  const std::size_t total = g.size();

  // --- Unsigned distance: exact on a coarse lattice (every 4th point), then exact only where
  // the coarse value's Lipschitz bound leaves the point within `near` of the surface; farther
  // points keep the coarse value (their φ only orders deep interior or is never a candidate).
  const geo::TriangleTree tree(raw);
  std::vector<double> dist(total, 0.0);
  constexpr int kCoarse = 4;
  const auto coarse_of = [&](int i, int n) {
    return std::min((i + kCoarse / 2) / kCoarse * kCoarse, (n - 1) / kCoarse * kCoarse);
  };
  for_slabs(g.cells.z(), progress, 0.0, 0.1, "coarse distance grid", [&](int k) {
    if (k % kCoarse != 0) return;
    for (int j = 0; j < g.cells.y(); j += kCoarse) {
      for (int i = 0; i < g.cells.x(); i += kCoarse) {
        const std::size_t s = g.index(i, j, k);
        dist[s] = tree.closest(g.point(s)).distance;
      }
    }
  });
  const double near = band + fill + 2 * h;
  for_slabs(g.cells.z(), progress, 0.1, 0.5, "distance grid", [&](int k) {
    const int ck = coarse_of(k, g.cells.z());
    for (int j = 0; j < g.cells.y(); ++j) {
      const int cj = coarse_of(j, g.cells.y());
      for (int i = 0; i < g.cells.x(); ++i) {
        const int ci = coarse_of(i, g.cells.x());
        const std::size_t s = g.index(i, j, k);
        if (i == ci && j == cj && k == ck) continue;
        const double coarse = dist[g.index(ci, cj, ck)];
        const double gap = h * Vec3(i - ci, j - cj, k - ck).norm();
        dist[s] = coarse - gap > near ? coarse : tree.closest(g.point(s)).distance;
      }
    }
  });

  // --- Inside or outside. Points farther than the band form regions (6-connected) where the
  // winding number cannot jump unless the raw mesh has a hole wider than the band; a region
  // is decided by a few evaluations when they agree, point by point when they do not. Band
  // points get their own evaluation (only their sign matters, for the depth order).
  const geo::FastWindingNumber winding(raw);
  std::vector<char> inside(total, 0);
  {
    std::vector<int> region(total, -1);
    std::vector<std::size_t> queue;
    const int nx = g.cells.x(), ny = g.cells.y(), nz = g.cells.z();
    for (std::size_t s0 = 0; s0 < total; ++s0) {
      if (dist[s0] <= band || region[s0] >= 0) continue;
      region[s0] = 0;
      queue.assign(1, s0);
      bool touches_border = false;  // the space around the object is one such region
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const Eigen::Vector3i c = g.coords(queue[q]);
        const int nb[6][3] = {{c.x() - 1, c.y(), c.z()}, {c.x() + 1, c.y(), c.z()},
                              {c.x(), c.y() - 1, c.z()}, {c.x(), c.y() + 1, c.z()},
                              {c.x(), c.y(), c.z() - 1}, {c.x(), c.y(), c.z() + 1}};
        for (const auto& v : nb) {
          if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= nx || v[1] >= ny || v[2] >= nz) {
            touches_border = true;
            continue;
          }
          const std::size_t w = g.index(v[0], v[1], v[2]);
          if (region[w] < 0 && dist[w] > band) {
            region[w] = 0;
            queue.push_back(w);
          }
        }
      }
      // Every region is sampled, the one around the object too: a hole in the raw mesh wider
      // than the band joins the inside to it, and then the samples disagree.
      const int kSamples = touches_border ? 17 : 9;
      int votes_in = 0, votes = 0;
      for (int m = 0; m < kSamples; ++m) {
        const std::size_t s = queue[queue.size() * static_cast<std::size_t>(m) / kSamples];
        ++votes;
        if (winding(g.point(s)) > 0.5) ++votes_in;
      }
      if (votes_in == votes || votes_in == 0) {
        if (votes_in != 0) {
          for (std::size_t s : queue) inside[s] = 1;
        }
      } else {
        for (std::size_t s : queue) inside[s] = winding(g.point(s)) > 0.5 ? 1 : 0;
      }
    }
    for_slabs(nz, progress, 0.5, 0.6, "inside/outside", [&](int k) {
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          const std::size_t s = g.index(i, j, k);
          if (dist[s] <= band) inside[s] = winding(g.point(s)) > 0.5 ? 1 : 0;
        }
      }
    });
  }
  // φ: distance to the band-offset surface, negative in S. Inside, depth is the larger of the
  // distance to the triangles and the distance to the nearest outside grid point (less half
  // a voxel): a soup of intersecting parts has faces inside the solid, which must not make a
  // thick junction look thin to the growth's depth order.
  std::vector<double> phi(total);
  std::vector<char> solid(total);
  {
    std::vector<char> outside(total);
    for (std::size_t s = 0; s < total; ++s) outside[s] = inside[s] ? 0 : 1;
    const std::vector<float> edt2 = squared_distance_transform(g, outside);
    for (std::size_t s = 0; s < total; ++s) {
      const double depth =
          inside[s] ? std::max(dist[s], h * (std::sqrt(static_cast<double>(edt2[s])) - 0.5)) : 0.0;
      phi[s] = inside[s] ? -(depth + band) : dist[s] - band;
      solid[s] = phi[s] <= 0 ? 1 : 0;
    }
  }
  std::vector<char>().swap(inside);
  // Cavities: parts of the complement that do not reach the border join S.
  std::vector<int> comp;
  {
    std::vector<char> empty(total);
    for (std::size_t s = 0; s < total; ++s) empty[s] = solid[s] ? 0 : 1;
    const int n_empty = label_components(g, empty, &comp);
    std::vector<char> outer(static_cast<std::size_t>(n_empty), 0);
    for (std::size_t s = 0; s < total; ++s) {
      if (comp[s] >= 0 && on_border(g, s)) outer[static_cast<std::size_t>(comp[s])] = 1;
    }
    for (std::size_t s = 0; s < total; ++s) {
      if (comp[s] >= 0 && !outer[static_cast<std::size_t>(comp[s])]) {
        solid[s] = 1;
        phi[s] = -0.5 * h;
      }
    }
  }
  const int n_parts = label_components(g, solid, &comp);
  if (n_parts == 0)
    return invalid_argument("the mesh encloses no volume on a " + std::to_string(h) + " m grid");
  local.solid_voxels = static_cast<int>(std::count(solid.begin(), solid.end(), 1));
  local.grid_s = seconds_since(t_grid);

  // --- Growth from the deepest point of the largest part.
  const auto t_grow = Clock::now();
  report_progress(progress, 0.6, "topology-controlled growth");
  std::size_t seed = 0;
  {
    std::vector<int> size(static_cast<std::size_t>(n_parts), 0);
    for (std::size_t s = 0; s < total; ++s) {
      if (comp[s] >= 0) ++size[static_cast<std::size_t>(comp[s])];
    }
    const int largest = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
    double deepest = 0;
    for (std::size_t s = 0; s < total; ++s) {
      if (comp[s] == largest && phi[s] <= deepest) {
        deepest = phi[s];
        seed = s;
      }
    }
  }
  const auto step = neighbour_steps(g);
  std::vector<char> region(total, 0), queued(total, 0);
  auto mask_of = [&](std::size_t s) {
    std::uint16_t m = 0;
    for (int k = 0; k < kuhn::kNeighbours; ++k) {
      const auto u = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(s) +
                                              step[static_cast<std::size_t>(k)]);
      if (region[u]) m = static_cast<std::uint16_t>(m | (1u << k));
    }
    return m;
  };
  using Entry = std::pair<double, std::size_t>;
  {
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> frontier;
    auto push_neighbours = [&](std::size_t s) {
      for (int k = 0; k < kuhn::kNeighbours; ++k) {
        const auto u = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(s) +
                                                step[static_cast<std::size_t>(k)]);
        if (!region[u] && !queued[u] && phi[u] <= fill) {
          queued[u] = 1;
          frontier.emplace(phi[u], u);
        }
      }
    };
    region[seed] = 1;
    push_neighbours(seed);
    while (!frontier.empty()) {
      const std::size_t s = frontier.top().second;
      frontier.pop();
      queued[s] = 0;
      if (region[s] || !kuhn::is_simple(mask_of(s))) continue;  // deferred until a neighbour joins
      region[s] = 1;
      push_neighbours(s);
    }
  }
  // --- Peel: points outside S leave, outermost first, whenever their removal is simple.
  {
    std::priority_queue<Entry> outer;
    for (std::size_t s = 0; s < total; ++s) {
      if (region[s] && phi[s] > 0) {
        queued[s] = 1;
        outer.emplace(phi[s], s);
      } else {
        queued[s] = 0;
      }
    }
    while (!outer.empty()) {
      const std::size_t s = outer.top().second;
      outer.pop();
      queued[s] = 0;
      if (!region[s] || !kuhn::is_simple(mask_of(s))) continue;
      region[s] = 0;
      for (int k = 0; k < kuhn::kNeighbours; ++k) {
        const auto u = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(s) +
                                                step[static_cast<std::size_t>(k)]);
        if (region[u] && !queued[u] && phi[u] > 0) {
          queued[u] = 1;
          outer.emplace(phi[u], u);
        }
      }
    }
  }
  local.grow_s = seconds_since(t_grow);

  // --- Sites: connected groups of cut, filled and never-reached points.
  {
    std::vector<char> changed(total);
    for (std::size_t s = 0; s < total; ++s)
      changed[s] = (region[s] != 0) != (solid[s] != 0) ? 1 : 0;
    std::vector<int> site_of;
    const int n_sites = label_components(g, changed, &site_of);
    std::vector<TopologySite> sites(static_cast<std::size_t>(n_sites));
    std::vector<char> touches_region(static_cast<std::size_t>(n_sites), 0);
    for (std::size_t s = 0; s < total; ++s) {
      if (site_of[s] < 0) continue;
      auto& site = sites[static_cast<std::size_t>(site_of[s])];
      site.kind = region[s] ? TopologySite::Kind::kFill : TopologySite::Kind::kCut;
      site.center_m += g.point(s);
      ++site.voxels;
      if (!region[s] && !touches_region[static_cast<std::size_t>(site_of[s])] && mask_of(s) != 0) {
        touches_region[static_cast<std::size_t>(site_of[s])] = 1;
      }
    }
    for (std::size_t i = 0; i < sites.size(); ++i) {
      auto& site = sites[i];
      site.center_m /= site.voxels;
      site.area_m2 = site.voxels * h * h;
      if (site.kind == TopologySite::Kind::kCut && !touches_region[i])
        site.kind = TopologySite::Kind::kDropped;
      switch (site.kind) {
        case TopologySite::Kind::kCut:
          local.cut_voxels += site.voxels;
          local.cut_area_m2 += site.area_m2;
          break;
        case TopologySite::Kind::kFill:
          local.filled_voxels += site.voxels;
          local.filled_area_m2 += site.area_m2;
          break;
        case TopologySite::Kind::kDropped:
          local.dropped_voxels += site.voxels;
          ++local.dropped_parts;
          break;
      }
    }
    std::sort(sites.begin(), sites.end(),
              [](const auto& a, const auto& b) { return a.voxels > b.voxels; });
    if (sites.size() > 64) sites.resize(64);
    local.sites = std::move(sites);
  }

  // --- Extraction: the region's points negative, all others positive; where the label
  // disagrees with φ (a cut or fill) the value is half a voxel on the label's side. No value
  // is within a fifth of a voxel of zero: a vertex on or next to a grid point makes zero-area
  // or needle triangles around it (a whole plane of them when a face lies a band width from
  // a grid plane), which the decimation's aspect-ratio guard then refuses to collapse. The
  // surface moves by at most that fifth of a voxel; the shrink follows the raw mesh anyway.
  const double min_abs = 0.2 * h;
  const auto t_extract = Clock::now();
  report_progress(progress, 0.9, "marching tetrahedra");
  std::vector<double> value(total);
  for (std::size_t s = 0; s < total; ++s) {
    if (region[s]) {
      value[s] = phi[s] < 0 ? std::min(phi[s], -min_abs) : -0.5 * h;
      ++local.region_voxels;
    } else {
      value[s] = phi[s] > 0 ? std::max(phi[s], min_abs) : 0.5 * h;
    }
  }
  geo::TriMesh surface = marching_tets(g, value);
  local.euler_characteristic = geo::euler_characteristic(surface);
  std::vector<int> tri_comp;
  const int n_comp = surface.triangles.empty() ? 0 : triangle_components(surface, &tri_comp);
  const Status manifold = geo::check_closed_oriented_manifold(surface);
  if (n_comp != 1 || local.euler_characteristic != 2 || !manifold.ok()) {
    return internal_error("topology-controlled growth gave " + std::to_string(n_comp) +
                          " surface components with Euler characteristic " +
                          std::to_string(local.euler_characteristic) + " (" + manifold.to_string() +
                          "); this is a bug, please report the mesh");
  }
  local.extract_s = seconds_since(t_extract);
  report_progress(progress, 1.0, "genus-0 surface");
  if (summary != nullptr) *summary = std::move(local);
  return surface;
}

}  // namespace hoi::pre
