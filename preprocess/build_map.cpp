#include "preprocess/build_map.h"

#include <algorithm>
#include <chrono>
#include <unordered_map>
#include <unordered_set>

#include "preprocess/harmonic_map.h"

namespace hoi::pre {

namespace {

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

}  // namespace

int split_fixed_edges(InteractionSpace* space, bool floor_mode) {
  std::vector<Vec3>& pos = space->mesh.positions;
  std::vector<geo::Tet>& tets = space->mesh.tets;
  std::vector<std::uint8_t>& flags = space->vertex_flags;
  std::unordered_set<std::uint64_t> surface_edges;
  for (const auto& t : space->inner_triangles) {
    for (int k = 0; k < 3; ++k)
      surface_edges.insert(
          edge_key(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]));
  }
  auto fully_fixed = [&](std::int32_t v) {
    return (flags[static_cast<std::size_t>(v)] & (map::kVertexInner | map::kVertexOuter)) != 0;
  };
  auto candidate = [&](std::int32_t a, std::int32_t b) {
    if (!fully_fixed(a) || !fully_fixed(b)) return false;
    // E's own edges stay: both ends keep the identity, and a midpoint would leave the sphere.
    if ((flags[static_cast<std::size_t>(a)] & map::kVertexOuter) &&
        (flags[static_cast<std::size_t>(b)] & map::kVertexOuter))
      return false;
    return surface_edges.count(edge_key(a, b)) == 0;
  };
  int splits = 0;
  for (int round = 0; round < 64; ++round) {
    // Each wholly fixed tet names its longest candidate edge (one split gives both halves a
    // free vertex; splitting every fixed-fixed edge instead doubled the mesh for nothing).
    // Then the tets around those edges, and a set of the edges no two of which share a tet,
    // so that one pass splits them all; the rest wait for the next round.
    std::unordered_map<std::uint64_t, std::vector<std::int32_t>> edge_tets;
    for (std::size_t t = 0; t < tets.size(); ++t) {
      const geo::Tet& tet = tets[t];
      if (!(fully_fixed(tet[0]) && fully_fixed(tet[1]) && fully_fixed(tet[2]) &&
            fully_fixed(tet[3])))
        continue;
      double best = -1.0;
      std::uint64_t best_key = 0;
      for (const auto& e : kTetEdges) {
        const std::int32_t a = tet[static_cast<std::size_t>(e[0])],
                           b = tet[static_cast<std::size_t>(e[1])];
        if (!candidate(a, b)) continue;
        const double l =
            (pos[static_cast<std::size_t>(a)] - pos[static_cast<std::size_t>(b)]).squaredNorm();
        if (l > best) {
          best = l;
          best_key = edge_key(a, b);
        }
      }
      if (best >= 0.0) edge_tets.emplace(best_key, std::vector<std::int32_t>{});
    }
    if (edge_tets.empty()) break;
    for (std::size_t t = 0; t < tets.size(); ++t) {
      const geo::Tet& tet = tets[t];
      for (const auto& e : kTetEdges) {
        const auto it = edge_tets.find(
            edge_key(tet[static_cast<std::size_t>(e[0])], tet[static_cast<std::size_t>(e[1])]));
        if (it != edge_tets.end()) it->second.push_back(static_cast<std::int32_t>(t));
      }
    }
    std::vector<std::uint64_t> keys;
    keys.reserve(edge_tets.size());
    for (const auto& [k, _] : edge_tets) keys.push_back(k);
    std::sort(keys.begin(), keys.end());  // deterministic output
    std::vector<char> used(tets.size(), 0);
    for (std::uint64_t k : keys) {
      const std::vector<std::int32_t>& around = edge_tets[k];
      if (std::any_of(around.begin(), around.end(),
                      [&](std::int32_t t) { return used[static_cast<std::size_t>(t)] != 0; }))
        continue;
      const auto a = static_cast<std::int32_t>(k >> 32),
                 b = static_cast<std::int32_t>(k & 0xffffffffu);
      const auto m = static_cast<std::int32_t>(pos.size());
      const Vec3 mid = 0.5 * (pos[static_cast<std::size_t>(a)] + pos[static_cast<std::size_t>(b)]);
      pos.push_back(mid);
      // On the floor disk (both ends at y = 0) the midpoint is a floor vertex: y stays 0.
      const bool on_floor = floor_mode && pos[static_cast<std::size_t>(a)].y() == 0.0 &&
                            pos[static_cast<std::size_t>(b)].y() == 0.0;
      flags.push_back(on_floor ? map::kVertexFloor : 0);
      if (on_floor) pos.back().y() = 0.0;
      for (std::int32_t t : around) {
        used[static_cast<std::size_t>(t)] = 1;
        geo::Tet first = tets[static_cast<std::size_t>(t)], second = first;
        for (std::size_t c = 0; c < 4; ++c) {
          if (first[c] == a) first[c] = m;
          if (second[c] == b) second[c] = m;
        }
        tets[static_cast<std::size_t>(t)] = first;
        tets.push_back(second);
        space->tet_regions.push_back(space->tet_regions[static_cast<std::size_t>(t)]);
        used.push_back(1);
      }
      ++splits;
    }
  }
  return splits;
}

Status BuildMapOptions::validate() const {
  HOI_RETURN_IF_ERROR(space.validate());
  HOI_RETURN_IF_ERROR(field.validate());
  if (!(contact_slack_factor > 0))
    return invalid_argument("build-map: contact_slack_factor must be positive");
  return untangle.validate();
}

Result<map::MapData> build_map(const geo::TriMesh& inner_source, const geo::TriMesh& inner_target,
                               const BuildMapOptions& options, UntangleSummary* untangle_summary) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  HOI_RETURN_IF_ERROR(options.validate());
  report_progress(options.progress, 0.0, "interaction space (TetGen)");
  InteractionSpaceOptions space_options = options.space;
  space_options.target_may_intersect =
      space_options.target_may_intersect ||
      (options.initial_warp && options.surface_slack && options.untangle_enabled);
  HOI_ASSIGN_OR_RETURN(InteractionSpace space,
                       build_interaction_space(inner_source, inner_target, space_options));

  // A tet whose four vertices are all on I or E has its image fixed by f_I and f_E: where
  // I2 folds it, no motion of the free vertices can help (the `unfixable` tets). Splitting
  // one volume-crossing edge of each such tet gives every tet a free vertex.
  int steiner_splits = 0;
  if (options.split_fixed_edges)
    steiner_splits = split_fixed_edges(&space, options.space.floor_mode);

  const std::size_t nv = space.mesh.positions.size();
  const std::size_t ni = space.inner_target.size();
  // Boundary values: I -> I2 (f_I), E -> itself (f_E = id), floor -> y = 0 with x, z free.
  FixedMask fixed;
  for (auto& m : fixed) m.assign(nv, 0);
  std::vector<Vec3> values = space.mesh.positions;
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint8_t f = space.vertex_flags[v];
    if (f & (map::kVertexInner | map::kVertexOuter)) {
      fixed[0][v] = fixed[1][v] = fixed[2][v] = 1;
    } else if (f & map::kVertexFloor) {
      fixed[1][v] = 1;
      values[v].y() = 0.0;
    }
  }
  for (std::size_t v = 0; v < ni; ++v) values[v] = space.inner_target[v];
  // With an initial warp W the unknown is the displacement from W: values - W(x) on the fixed
  // coordinates, harmonic elsewhere; the map is W(x) plus it.
  std::vector<Vec3> warped, displacement;
  if (options.initial_warp) {
    warped.resize(nv);
    displacement.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      warped[v] = options.initial_warp(space.mesh.positions[v]);
      if (!warped[v].allFinite())
        return internal_error("build-map: the initial warp gave a non-finite point");
      // Exact for any warp: on E (and the floor's y) the fixed displacement is e - W(e), so
      // the map is e there whatever W does; a warp that is the identity on E only keeps that
      // displacement zero.
      displacement[v] = values[v] - warped[v];
    }
  }
  report_progress(options.progress, 0.3,
                  "harmonic solve, " + std::to_string(space.mesh.tets.size()) + " tets");
  const auto t_solve = Clock::now();
  const Eigen::SparseMatrix<double> k = stiffness_matrix(space.mesh);
  HOI_ASSIGN_OR_RETURN(std::vector<Vec3> target,
                       solve_harmonic(k, fixed, warped.empty() ? values : displacement));
  if (!warped.empty()) {
    for (std::size_t v = 0; v < nv; ++v) {
      for (std::size_t c = 0; c < 3; ++c) {
        // Fixed coordinates exactly as given (the sum may round them).
        target[v][static_cast<Eigen::Index>(c)] =
            fixed[c][v]
                ? values[v][static_cast<Eigen::Index>(c)]
                : target[v][static_cast<Eigen::Index>(c)] + warped[v][static_cast<Eigen::Index>(c)];
      }
    }
  }
  const double solve_s = std::chrono::duration<double>(Clock::now() - t_solve).count();

  UntangleSummary untangled;
  report_progress(options.progress, 0.4, "fold-free stage");
  if (options.untangle_enabled) {
    UntangleOptions untangle_options = options.untangle;
    untangle_options.progress = sub_progress(options.progress, 0.4, 1.0);
    // I's coordinates may give way where I2 admits no fold-free map (UntangleOptions::
    // slack_weight); a floor vertex of I keeps y = 0. E never moves.
    FixedMask slack;
    for (auto& m : slack) m.assign(nv, 0);
    for (std::size_t v = 0; v < ni; ++v) {
      if (options.on_contact && options.on_contact(space.mesh.positions[v])) {
        untangle_options.slack_weight_scale.resize(nv, 1.0);
        untangle_options.slack_weight_scale[v] = options.contact_slack_factor;
      }
      slack[0][v] = slack[2][v] = 1;
      slack[1][v] = (space.vertex_flags[v] & map::kVertexFloor) ? 0 : 1;
    }
    untangled = untangle(space.mesh, fixed, &target, untangle_options,
                         options.surface_slack ? &slack : nullptr);
    // f(I1) = I2 by definition: the stored I2 is where the fold-free map put I's vertices.
    for (std::size_t v = 0; v < ni; ++v) space.inner_target[v] = target[v];
  } else {
    const std::vector<double> dets = jacobian_determinants(space.mesh, target);
    untangled.min_det_before = untangled.min_det_after =
        *std::min_element(dets.begin(), dets.end());
    untangled.inverted_before = untangled.inverted_after = static_cast<int>(
        std::count_if(dets.begin(), dets.end(), [](double d) { return d <= 0.0; }));
  }

  untangled.steiner_splits = steiner_splits;
  if (untangle_summary != nullptr) *untangle_summary = untangled;
  map::MapData d;
  d.generator = "hoi-preprocess 0.1.0";
  d.source_name = options.source_name;
  d.target_name = options.target_name;
  d.source_mesh_sha256 = map::mesh_sha256(inner_source);
  d.target_mesh_sha256 = map::mesh_sha256(inner_target);
  d.build.floor_mode = options.space.floor_mode;
  d.build.center = space.center;
  d.build.outer_radius_m = space.outer_radius_m;
  d.build.max_tet_volume_m3 = options.space.max_tet_volume_m3;
  d.build.radius_edge_ratio = options.space.radius_edge_ratio;
  d.build.outer_edge_m = space.outer_edge_m;
  d.build.tetgen_switches = space.tetgen_switches;
  d.inner_source_positions.assign(space.mesh.positions.begin(),
                                  space.mesh.positions.begin() + static_cast<std::ptrdiff_t>(ni));
  d.inner_target_positions = space.inner_target;
  d.inner_triangles = space.inner_triangles;
  d.source_positions = std::move(space.mesh.positions);
  d.target_positions = std::move(target);
  d.tets = std::move(space.mesh.tets);
  d.tet_regions = std::move(space.tet_regions);
  d.vertex_flags = std::move(space.vertex_flags);

  if (options.distance_fields) {
    // Each field computes its distances over the machine's threads.
    Result<geo::DistanceGrid> fields[2] = {geo::DistanceGrid{}, geo::DistanceGrid{}};
    const geo::TriMesh* meshes[2] = {options.raw_source ? options.raw_source : &inner_source,
                                     options.raw_target ? options.raw_target : &inner_target};
    for (int m = 0; m < 2; ++m) fields[m] = make_distance_grid(*meshes[m], options.field);
    for (int m = 0; m < 2; ++m) {
      if (!fields[m].ok())
        return fields[m].status().with_context(m == 0 ? "source distance field"
                                                      : "target distance field");
    }
    d.source_field = std::move(fields[0]).value();
    d.target_field = std::move(fields[1]).value();
  }

  map::MapStats& s = d.stats;
  s.vertices = static_cast<std::uint32_t>(nv);
  s.tets = static_cast<std::uint32_t>(d.tets.size());
  s.inner_vertices = static_cast<std::uint32_t>(ni);
  s.inner_triangles = static_cast<std::uint32_t>(d.inner_triangles.size());
  s.interior_tets = static_cast<std::uint32_t>(
      std::count(d.tet_regions.begin(), d.tet_regions.end(), map::Region::kInterior));
  for (std::uint8_t f : d.vertex_flags) {
    s.floor_vertices += (f & map::kVertexFloor) ? 1 : 0;
    s.outer_vertices += (f & map::kVertexOuter) ? 1 : 0;
  }
  s.inverted_tets_before = static_cast<std::uint32_t>(untangled.inverted_before);
  s.inverted_tets_after = static_cast<std::uint32_t>(untangled.inverted_after);
  s.min_jacobian_det_before = untangled.min_det_before;
  s.min_jacobian_det = untangled.min_det_after;
  s.untangle_iterations = static_cast<std::uint32_t>(untangled.outer_iterations);
  s.untangle_free_vertices = static_cast<std::uint32_t>(untangled.free_vertices);
  s.timings.tetgen_s = space.tetgen_s;
  s.timings.solve_s = solve_s;
  s.timings.untangle_s = untangled.seconds;
  s.timings.total_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  report_progress(
      options.progress, 1.0,
      std::to_string(s.tets) + " tets, " + std::to_string(s.inverted_tets_after) + " inverted");
  return d;
}

}  // namespace hoi::pre
