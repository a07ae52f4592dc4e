#include "preprocess/interaction_space.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <queue>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "core/geometry/self_intersection.h"
#include "preprocess/tetgen_mesher.h"

namespace hoi::pre {
namespace {

using Triangle = std::array<std::int32_t, 3>;

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

Status check_surface(const geo::TriMesh& mesh, const char* name) {
  Status s = geo::check_closed_oriented_manifold(mesh);
  if (!s.ok()) return s.with_context(std::string(name) + " is not a closed oriented surface");
  const auto hits = geo::find_self_intersections(mesh, {.max_reported = 1});
  if (!hits.empty()) {
    const bool source = std::string_view(name) == "source surface";
    return failed_precondition(
        std::string(name) + " intersects itself (triangles " + std::to_string(hits[0].first) +
        " and " + std::to_string(hits[0].second) + "); " +
        (source ? "TetGen cannot mesh a self-intersecting surface"
                : "no fold-free map reaches it unless I2 may give way, which `hoi-preprocess "
                  "pair` allows when correspond.alignment: revolution starts the map (with "
                  "map.surface_slack)"));
  }
  return {};
}

// A closed ring of vertex indices at polar angle theta on E.
struct Ring {
  std::vector<std::int32_t> vertices;
  double offset = 0.0;  // angle of the first vertex
};

// Triangulates the band between two rings by zipping along the azimuth.
void zip_rings(const Ring& a, const Ring& b, std::vector<Triangle>* out) {
  const auto na = static_cast<std::int32_t>(a.vertices.size());
  const auto nb = static_cast<std::int32_t>(b.vertices.size());
  auto angle = [](const Ring& r, std::int32_t i) {
    return r.offset + 2.0 * std::numbers::pi * i / static_cast<double>(r.vertices.size());
  };
  std::int32_t i = 0;
  std::int32_t j = 0;
  while (i < na || j < nb) {
    const bool advance_a = j >= nb || (i < na && angle(a, i + 1) <= angle(b, j + 1));
    const std::int32_t ai = a.vertices[static_cast<std::size_t>(i % na)];
    const std::int32_t bj = b.vertices[static_cast<std::size_t>(j % nb)];
    if (advance_a) {
      out->push_back({ai, bj, a.vertices[static_cast<std::size_t>((i + 1) % na)]});
      ++i;
    } else {
      out->push_back({ai, bj, b.vertices[static_cast<std::size_t>((j + 1) % nb)]});
      ++j;
    }
  }
  // Drop the degenerate triangles a pole (a one-vertex ring) produces.
  out->erase(std::remove_if(
                 out->begin(), out->end(),
                 [](const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }),
             out->end());
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

Status InteractionSpaceOptions::validate() const {
  if (!std::isfinite(outer_radius_m) || outer_radius_m < 0) {
    return invalid_argument("outer radius must be >= 0 (0 = automatic)");
  }
  if (!std::isfinite(radius_factor) || radius_factor < 1.0) {
    return invalid_argument("radius_factor must be >= 1");
  }
  if (!std::isfinite(radius_margin_m) || radius_margin_m < 0) {
    return invalid_argument("radius_margin_m must be >= 0");
  }
  if (!std::isfinite(outer_edge_m) || outer_edge_m < 0) {
    return invalid_argument("outer edge length must be >= 0 (0 = automatic)");
  }
  if (!std::isfinite(floor_snap_m) || floor_snap_m < 0) {
    return invalid_argument("floor_snap_m must be >= 0");
  }
  TetgenOptions t;
  t.radius_edge_ratio = radius_edge_ratio;
  t.max_volume_m3 = max_tet_volume_m3;
  return t.validate();
}

Result<FloorCut> cut_at_floor(const geo::TriMesh& src, const geo::TriMesh& dst, double snap_m) {
  const double size =
      std::max(geo::bounding_box(src).diagonal().norm(), geo::bounding_box(dst).diagonal().norm());
  std::vector<Vec3> p1 = src.positions;
  std::vector<Vec3> p2 = dst.positions;
  for (Vec3& p : p1) {
    if (std::abs(p.y()) <= snap_m) p.y() = 0.0;
  }
  for (std::size_t i = 0; i < p2.size(); ++i) {
    if (std::abs(p2[i].y()) <= snap_m) p2[i].y() = 0.0;
    if (p1[i].y() == 0.0 && p2[i].y() != 0.0) {
      // The source touches the floor here: so must the target, or floor contacts would lift.
      if (std::abs(p2[i].y()) > 0.02 * size) {
        return invalid_argument("vertex " + std::to_string(i) +
                                " lies on the floor in the source but " +
                                std::to_string(p2[i].y()) + " m off it in the target");
      }
      p2[i].y() = 0.0;
    }
  }
  // New vertices where an edge crosses y = 0, shared between the two triangles of the edge.
  std::unordered_map<std::uint64_t, std::int32_t> crossing;
  auto crossing_vertex = [&](std::int32_t a, std::int32_t b) {
    const std::uint64_t key = edge_key(std::min(a, b), std::max(a, b));
    auto it = crossing.find(key);
    if (it != crossing.end()) return it->second;
    const Vec3& a1 = p1[static_cast<std::size_t>(a)];
    const Vec3& b1 = p1[static_cast<std::size_t>(b)];
    const double t = a1.y() / (a1.y() - b1.y());
    Vec3 x1 = a1 + t * (b1 - a1);
    Vec3 x2 = p2[static_cast<std::size_t>(a)] +
              t * (p2[static_cast<std::size_t>(b)] - p2[static_cast<std::size_t>(a)]);
    x1.y() = 0.0;
    x2.y() = 0.0;
    const auto idx = static_cast<std::int32_t>(p1.size());
    p1.push_back(x1);
    p2.push_back(x2);
    crossing.emplace(key, idx);
    return idx;
  };
  std::vector<Triangle> kept;
  kept.reserve(src.triangles.size());
  for (const Triangle& t : src.triangles) {
    int below = 0;
    int on = 0;
    for (std::int32_t v : t) {
      const double y = p1[static_cast<std::size_t>(v)].y();
      below += y < 0.0 ? 1 : 0;
      on += y == 0.0 ? 1 : 0;
    }
    if (on == 3) continue;  // lies on the floor: the floor facet replaces it
    if (below == 0) {
      kept.push_back(t);
      continue;
    }
    // Clip the triangle against y >= 0 (Sutherland–Hodgman with one plane).
    std::vector<std::int32_t> poly;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = t[static_cast<std::size_t>(k)];
      const std::int32_t b = t[static_cast<std::size_t>((k + 1) % 3)];
      const double ya = p1[static_cast<std::size_t>(a)].y();
      const double yb = p1[static_cast<std::size_t>(b)].y();
      if (ya >= 0.0) poly.push_back(a);
      if ((ya > 0.0 && yb < 0.0) || (ya < 0.0 && yb > 0.0)) poly.push_back(crossing_vertex(a, b));
    }
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      const Triangle tri = {poly[0], poly[k], poly[k + 1]};
      const Vec3 n =
          (p1[static_cast<std::size_t>(tri[1])] - p1[static_cast<std::size_t>(tri[0])])
              .cross(p1[static_cast<std::size_t>(tri[2])] - p1[static_cast<std::size_t>(tri[0])]);
      const bool flat = p1[static_cast<std::size_t>(tri[0])].y() == 0.0 &&
                        p1[static_cast<std::size_t>(tri[1])].y() == 0.0 &&
                        p1[static_cast<std::size_t>(tri[2])].y() == 0.0;
      if (!flat && n.norm() > 1e-14 * size * size) kept.push_back(tri);
    }
  }
  // Compact: keep vertices used by a kept triangle, or lying on the floor.
  std::vector<std::int32_t> remap(p1.size(), -1);
  std::vector<char> used(p1.size(), 0);
  for (const Triangle& t : kept) {
    for (std::int32_t v : t) used[static_cast<std::size_t>(v)] = 1;
  }
  FloorCut out;
  for (std::size_t i = 0; i < p1.size(); ++i) {
    if (used[i] || p1[i].y() == 0.0) {
      if (p2[i].y() < 0.0) {
        return invalid_argument("vertex " + std::to_string(i) +
                                " is above the floor in the source but below it in the target");
      }
      remap[i] = static_cast<std::int32_t>(out.source.positions.size());
      out.source.positions.push_back(p1[i]);
      out.target.positions.push_back(p2[i]);
    }
  }
  for (const Triangle& t : kept) {
    out.source.triangles.push_back({remap[static_cast<std::size_t>(t[0])],
                                    remap[static_cast<std::size_t>(t[1])],
                                    remap[static_cast<std::size_t>(t[2])]});
  }
  out.target.triangles = out.source.triangles;
  if (out.source.triangles.empty()) {
    return invalid_argument("nothing of the object is above the floor (y > 0)");
  }
  return out;
}

Result<InteractionSpace> build_interaction_space(const geo::TriMesh& inner_source,
                                                 const geo::TriMesh& inner_target,
                                                 const InteractionSpaceOptions& options) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (!geo::same_connectivity(inner_source, inner_target)) {
    return invalid_argument("source and target inner surfaces must share one connectivity (" +
                            std::to_string(inner_source.num_vertices()) + "/" +
                            std::to_string(inner_source.num_triangles()) + " vs " +
                            std::to_string(inner_target.num_vertices()) + "/" +
                            std::to_string(inner_target.num_triangles()) + " vertices/triangles)");
  }
  HOI_RETURN_IF_ERROR(check_surface(inner_source, "source surface"));
  if (options.target_may_intersect) {
    HOI_RETURN_IF_ERROR(geo::check_closed_oriented_manifold(inner_target)
                            .with_context("target surface is not a closed oriented surface"));
  } else {
    HOI_RETURN_IF_ERROR(check_surface(inner_target, "target surface"));
  }

  geo::TriMesh src = inner_source;
  geo::TriMesh dst = inner_target;
  if (options.floor_mode) {
    HOI_ASSIGN_OR_RETURN(FloorCut cut,
                         cut_at_floor(inner_source, inner_target, options.floor_snap_m));
    src = std::move(cut.source);
    dst = std::move(cut.target);
  }
  const auto ni = static_cast<std::int32_t>(src.positions.size());

  InteractionSpace space;
  Eigen::AlignedBox3d box = geo::bounding_box(src);
  box.extend(geo::bounding_box(dst));
  space.center = box.center();
  if (options.floor_mode) space.center.y() = 0.0;
  double r_obj = 0.0;
  for (std::int32_t i = 0; i < ni; ++i) {
    r_obj = std::max(r_obj, (src.positions[static_cast<std::size_t>(i)] - space.center).norm());
    r_obj = std::max(r_obj, (dst.positions[static_cast<std::size_t>(i)] - space.center).norm());
  }
  const double radius = options.outer_radius_m > 0
                            ? options.outer_radius_m
                            : options.radius_factor * r_obj + options.radius_margin_m;
  if (radius <= 1.05 * r_obj) {
    return invalid_argument("outer radius " + std::to_string(radius) +
                            " m does not clear the objects (they reach " + std::to_string(r_obj) +
                            " m from the centre)");
  }
  space.outer_radius_m = radius;
  const double h_outer = options.outer_edge_m > 0 ? options.outer_edge_m : radius / 3.0;
  space.outer_edge_m = h_outer;

  Plc plc;
  plc.points = src.positions;
  for (const Triangle& t : src.triangles) plc.facets.push_back({{t[0], t[1], t[2]}});

  // E: rings of constant polar angle from the top pole down to the bottom pole (full ball)
  // or to the equator on the floor (floor mode).
  const double theta_max = options.floor_mode ? std::numbers::pi / 2 : std::numbers::pi;
  const int n_rings = std::max(2, static_cast<int>(std::lround(theta_max * radius / h_outer)));
  std::vector<Ring> rings;
  for (int k = 0; k <= n_rings; ++k) {
    const double theta = theta_max * k / n_rings;
    const double ring_r = radius * std::sin(theta);
    const bool pole = k == 0 || (!options.floor_mode && k == n_rings);
    const int m =
        pole ? 1
             : std::max(3, static_cast<int>(std::lround(2 * std::numbers::pi * ring_r / h_outer)));
    Ring ring;
    ring.offset = (k % 2) * std::numbers::pi / m;
    for (int s = 0; s < m; ++s) {
      const double phi = ring.offset + 2.0 * std::numbers::pi * s / m;
      Vec3 p = space.center +
               Vec3(ring_r * std::cos(phi), radius * std::cos(theta), ring_r * std::sin(phi));
      if (options.floor_mode && k == n_rings) p.y() = 0.0;
      if (pole) p = space.center + Vec3(0.0, k == 0 ? radius : -radius, 0.0);
      ring.vertices.push_back(static_cast<std::int32_t>(plc.points.size()));
      plc.points.push_back(p);
    }
    rings.push_back(std::move(ring));
  }
  const auto outer_begin = ni;
  const auto outer_end = static_cast<std::int32_t>(plc.points.size());
  std::vector<Triangle> sphere_tris;
  for (std::size_t k = 0; k + 1 < rings.size(); ++k)
    zip_rings(rings[k], rings[k + 1], &sphere_tris);
  for (const Triangle& t : sphere_tris) plc.facets.push_back({{t[0], t[1], t[2]}});

  std::int32_t floor_begin = outer_end;
  if (options.floor_mode) {
    std::vector<std::vector<std::int32_t>> floor_facet;
    floor_facet.push_back(rings.back().vertices);  // the equator bounds the floor disk
    // The cut loops: boundary edges of the cut surface (all at y = 0).
    std::unordered_set<std::uint64_t> directed;
    for (const Triangle& t : src.triangles) {
      for (int k = 0; k < 3; ++k)
        directed.insert(
            edge_key(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]));
    }
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segments;
    std::vector<Eigen::Vector2d> fixed_points;
    for (const Triangle& t : src.triangles) {
      for (int k = 0; k < 3; ++k) {
        const std::int32_t a = t[static_cast<std::size_t>(k)];
        const std::int32_t b = t[static_cast<std::size_t>((k + 1) % 3)];
        if (directed.count(edge_key(b, a))) continue;
        const Vec3& pa = src.positions[static_cast<std::size_t>(a)];
        const Vec3& pb = src.positions[static_cast<std::size_t>(b)];
        if (pa.y() != 0.0 || pb.y() != 0.0) {
          return invalid_argument("the source surface has an opening above the floor at edge " +
                                  std::to_string(a) + "-" + std::to_string(b));
        }
        floor_facet.push_back({a, b});
        segments.emplace_back(Eigen::Vector2d(pa.x(), pa.z()), Eigen::Vector2d(pb.x(), pb.z()));
      }
    }
    // Inner vertices on the floor that no triangle uses (inside footprints): fixed points.
    std::vector<char> on_surface(static_cast<std::size_t>(ni), 0);
    for (const Triangle& t : src.triangles) {
      for (std::int32_t v : t) on_surface[static_cast<std::size_t>(v)] = 1;
    }
    double footprint_r = 0.0;
    for (std::int32_t i = 0; i < ni; ++i) {
      const Vec3& p = src.positions[static_cast<std::size_t>(i)];
      if (p.y() != 0.0) continue;
      footprint_r = std::max(
          footprint_r, Eigen::Vector2d(p.x() - space.center.x(), p.z() - space.center.z()).norm());
      if (!on_surface[static_cast<std::size_t>(i)]) {
        floor_facet.push_back({i});
        fixed_points.emplace_back(p.x(), p.z());
      }
    }
    // Steiner points on the floor so its triangles grade from the object's edge length
    // near the footprints to E's edge length at the rim.
    double near_h = 0.0;
    for (const auto& [a, b] : segments) near_h += (b - a).norm();
    near_h = segments.empty() ? geo::mean_edge_length(src)
                              : 1.5 * near_h / static_cast<double>(segments.size());
    near_h = std::clamp(near_h, 1e-3 * radius, h_outer);
    auto spacing = [&](double r) {
      const double s =
          std::clamp((r - footprint_r) / std::max(radius - footprint_r, 1e-9), 0.0, 1.0);
      return near_h + (h_outer - near_h) * s;
    };
    floor_begin = static_cast<std::int32_t>(plc.points.size());
    double r = 0.0;
    int ring_index = 0;
    while (r < radius - 0.6 * h_outer) {
      const double h = spacing(r);
      const int m =
          r == 0.0 ? 1 : std::max(3, static_cast<int>(std::lround(2 * std::numbers::pi * r / h)));
      const double offset = (ring_index % 2) * std::numbers::pi / m;
      for (int s = 0; s < m; ++s) {
        const double phi = offset + 2.0 * std::numbers::pi * s / m;
        const Eigen::Vector2d q(space.center.x() + r * std::cos(phi),
                                space.center.z() + r * std::sin(phi));
        bool clear = true;
        for (const auto& [a, b] : segments) {
          if (point_segment_distance(q, a, b) < 0.6 * h) {
            clear = false;
            break;
          }
        }
        for (const Eigen::Vector2d& f : fixed_points) {
          if (clear && (q - f).norm() < 0.6 * h) clear = false;
        }
        if (!clear) continue;
        floor_facet.push_back({static_cast<std::int32_t>(plc.points.size())});
        plc.points.emplace_back(q.x(), 0.0, q.y());
      }
      r += h;
      ++ring_index;
    }
    plc.facets.push_back(std::move(floor_facet));
  }
  const auto num_input = static_cast<std::int32_t>(plc.points.size());

  TetgenOptions tetgen;
  tetgen.radius_edge_ratio = options.radius_edge_ratio;
  tetgen.max_volume_m3 = options.max_tet_volume_m3;
  const auto t0 = std::chrono::steady_clock::now();
  HOI_ASSIGN_OR_RETURN(TetgenResult meshed, tetrahedralize(plc, tetgen));
  space.tetgen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  space.tetgen_switches = meshed.switches;
  space.mesh = std::move(meshed.mesh);

  const std::size_t nv = space.mesh.positions.size();
  space.vertex_flags.assign(nv, 0);
  for (std::int32_t i = 0; i < ni; ++i) {
    space.vertex_flags[static_cast<std::size_t>(i)] = map::kVertexInner;
    if (options.floor_mode && src.positions[static_cast<std::size_t>(i)].y() == 0.0) {
      space.vertex_flags[static_cast<std::size_t>(i)] |= map::kVertexFloor;
    }
  }
  for (std::int32_t i = outer_begin; i < outer_end; ++i) {
    space.vertex_flags[static_cast<std::size_t>(i)] = map::kVertexOuter;
    if (options.floor_mode && plc.points[static_cast<std::size_t>(i)].y() == 0.0) {
      space.vertex_flags[static_cast<std::size_t>(i)] |= map::kVertexFloor;
    }
  }
  for (std::int32_t i = floor_begin; i < num_input; ++i) {
    space.vertex_flags[static_cast<std::size_t>(i)] = map::kVertexFloor;
  }

  // With Y, TetGen must not put a Steiner point on the boundary; check rather than trust.
  const auto nbrs = geo::tet_face_neighbors(space.mesh.tets);
  for (const geo::BoundaryFace& bf : geo::boundary_faces(nbrs)) {
    const geo::Tet& t = space.mesh.tets[static_cast<std::size_t>(bf.tet)];
    for (int k : geo::kTetFaces[static_cast<std::size_t>(bf.local_face)]) {
      if (t[static_cast<std::size_t>(k)] >= num_input) {
        return internal_error("TetGen inserted a Steiner point on the boundary");
      }
    }
  }
  // Every inner triangle must be a face of the tet mesh (the surface was preserved).
  std::unordered_map<std::uint64_t, std::pair<std::int32_t, std::int8_t>> faces;
  faces.reserve(space.mesh.tets.size() * 2);
  for (std::size_t t = 0; t < space.mesh.tets.size(); ++t) {
    const geo::Tet& tet = space.mesh.tets[t];
    for (int f = 0; f < 4; ++f) {
      const auto& lf = geo::kTetFaces[static_cast<std::size_t>(f)];
      faces.emplace(geo::sorted_face_key(tet[static_cast<std::size_t>(lf[0])],
                                         tet[static_cast<std::size_t>(lf[1])],
                                         tet[static_cast<std::size_t>(lf[2])]),
                    std::pair<std::int32_t, std::int8_t>{static_cast<std::int32_t>(t),
                                                         static_cast<std::int8_t>(f)});
    }
  }
  std::unordered_set<std::uint64_t> inner_faces;
  for (const Triangle& t : src.triangles) {
    const std::uint64_t key = geo::sorted_face_key(t[0], t[1], t[2]);
    if (!faces.count(key)) {
      const Vec3& a = src.positions[static_cast<std::size_t>(t[0])];
      const Vec3& b = src.positions[static_cast<std::size_t>(t[1])];
      const Vec3& c = src.positions[static_cast<std::size_t>(t[2])];
      char detail[200];
      std::snprintf(detail, sizeof detail,
                    " (vertices %d %d %d, area %.3g m², edges %.3g %.3g %.3g m)", t[0], t[1], t[2],
                    0.5 * (b - a).cross(c - a).norm(), (b - a).norm(), (c - b).norm(),
                    (a - c).norm());
      return internal_error(std::string("TetGen did not preserve an inner-surface triangle") +
                            detail);
    }
    inner_faces.insert(key);
  }
  // Regions: flood from the tets touching E across faces that are not on I.
  space.tet_regions.assign(space.mesh.tets.size(), map::Region::kInterior);
  std::vector<char> seen(space.mesh.tets.size(), 0);
  std::queue<std::int32_t> queue;
  for (const geo::BoundaryFace& bf : geo::boundary_faces(nbrs)) {
    const geo::Tet& t = space.mesh.tets[static_cast<std::size_t>(bf.tet)];
    bool touches_outer = false;
    for (int k : geo::kTetFaces[static_cast<std::size_t>(bf.local_face)]) {
      touches_outer |=
          (space.vertex_flags[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] &
           map::kVertexOuter) != 0;
    }
    if (touches_outer && !seen[static_cast<std::size_t>(bf.tet)]) {
      seen[static_cast<std::size_t>(bf.tet)] = 1;
      queue.push(bf.tet);
    }
  }
  while (!queue.empty()) {
    const std::int32_t t = queue.front();
    queue.pop();
    space.tet_regions[static_cast<std::size_t>(t)] = map::Region::kInteractionSpace;
    const geo::Tet& tet = space.mesh.tets[static_cast<std::size_t>(t)];
    for (int f = 0; f < 4; ++f) {
      const std::int32_t n = nbrs[static_cast<std::size_t>(t)][static_cast<std::size_t>(f)];
      if (n < 0 || seen[static_cast<std::size_t>(n)]) continue;
      const auto& lf = geo::kTetFaces[static_cast<std::size_t>(f)];
      if (inner_faces.count(geo::sorted_face_key(tet[static_cast<std::size_t>(lf[0])],
                                                 tet[static_cast<std::size_t>(lf[1])],
                                                 tet[static_cast<std::size_t>(lf[2])])))
        continue;
      seen[static_cast<std::size_t>(n)] = 1;
      queue.push(n);
    }
  }
  space.inner_target = dst.positions;
  space.inner_triangles = src.triangles;
  return space;
}

}  // namespace hoi::pre
