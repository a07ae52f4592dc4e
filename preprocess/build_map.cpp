#include "preprocess/build_map.h"

#include <algorithm>
#include <chrono>

#include "preprocess/harmonic_map.h"

namespace hoi::pre {

Status BuildMapOptions::validate() const {
  HOI_RETURN_IF_ERROR(space.validate());
  return untangle.validate();
}

Result<map::MapData> build_map(const geo::TriMesh& inner_source, const geo::TriMesh& inner_target,
                               const BuildMapOptions& options, UntangleSummary* untangle_summary) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  HOI_RETURN_IF_ERROR(options.validate());
  report_progress(options.progress, 0.0, "interaction space (TetGen)");
  HOI_ASSIGN_OR_RETURN(InteractionSpace space,
                       build_interaction_space(inner_source, inner_target, options.space));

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

  report_progress(options.progress, 0.3, "harmonic solve, " + std::to_string(space.mesh.tets.size()) + " tets");
  const auto t_solve = Clock::now();
  const Eigen::SparseMatrix<double> k = stiffness_matrix(space.mesh);
  HOI_ASSIGN_OR_RETURN(std::vector<Vec3> target, solve_harmonic(k, fixed, values));
  const double solve_s = std::chrono::duration<double>(Clock::now() - t_solve).count();

  UntangleSummary untangled;
  report_progress(options.progress, 0.4, "fold-free stage");
  if (options.untangle_enabled) {
    UntangleOptions untangle_options = options.untangle;
    untangle_options.progress = sub_progress(options.progress, 0.4, 1.0);
    untangled = untangle(space.mesh, fixed, &target, untangle_options);
  } else {
    const std::vector<double> dets = jacobian_determinants(space.mesh, target);
    untangled.min_det_before = untangled.min_det_after = *std::min_element(dets.begin(), dets.end());
    untangled.inverted_before = untangled.inverted_after =
        static_cast<int>(std::count_if(dets.begin(), dets.end(), [](double d) { return d <= 0.0; }));
  }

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
  d.inner_source_positions.assign(space.mesh.positions.begin(), space.mesh.positions.begin() + static_cast<std::ptrdiff_t>(ni));
  d.inner_target_positions = space.inner_target;
  d.inner_triangles = space.inner_triangles;
  d.source_positions = std::move(space.mesh.positions);
  d.target_positions = std::move(target);
  d.tets = std::move(space.mesh.tets);
  d.tet_regions = std::move(space.tet_regions);
  d.vertex_flags = std::move(space.vertex_flags);

  map::MapStats& s = d.stats;
  s.vertices = static_cast<std::uint32_t>(nv);
  s.tets = static_cast<std::uint32_t>(d.tets.size());
  s.inner_vertices = static_cast<std::uint32_t>(ni);
  s.inner_triangles = static_cast<std::uint32_t>(d.inner_triangles.size());
  s.interior_tets = static_cast<std::uint32_t>(std::count(d.tet_regions.begin(), d.tet_regions.end(), map::Region::kInterior));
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
  report_progress(options.progress, 1.0, std::to_string(s.tets) + " tets, " + std::to_string(s.inverted_tets_after) + " inverted");
  return d;
}

}  // namespace hoi::pre
