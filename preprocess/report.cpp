#include "preprocess/report.h"

#include <cmath>

#include "core/common/utf8.h"
#include "core/map/map_file.h"
#include "hoi/v1/map.pb.h"
#include "hoi/v1/preprocess.pb.h"
#include "proto/json_text.h"

namespace hoi::pre {
namespace {

double finite(double v) { return std::isfinite(v) ? v : 0.0; }

std::string to_json(const google::protobuf::Message& m) { return proto::report_json(m); }

void fill_timings(const CleanSummary& c, hoi::v1::CleanTimings* t) {
  t->set_grid_s(finite(c.surface.grid_s));
  t->set_grow_s(finite(c.surface.grow_s));
  t->set_extract_s(finite(c.surface.extract_s));
  t->set_decimate_s(finite(c.decimate.seconds));
  t->set_shrink_s(finite(c.shrink.seconds));
  t->set_total_s(finite(c.seconds));
}

void fill_distances(const DistanceStats& d, hoi::v1::DistanceReport* r) {
  r->set_samples(d.samples);
  r->set_mean(finite(d.mean_m));
  r->set_p95(finite(d.p95_m));
  r->set_max(finite(d.max_m));
}

template <class Report>
void fill_sites(const Genus0Summary& g, Report* r) {
  for (const TopologySite& site : g.sites) {
    auto* out = r->add_sites();
    out->set_kind(to_string(site.kind));
    for (int k = 0; k < 3; ++k) out->add_center_m(finite(site.center_m[k]));
    out->set_area_m2(finite(site.area_m2));
  }
}

void fill_correspond(const CorrespondSummary& c, hoi::v1::CorrespondReport* r) {
  auto* rigid = r->mutable_rigid_icp();
  rigid->set_ran(c.rigid_ran);
  rigid->set_rejected(c.rigid.rejected);
  rigid->set_iterations(c.rigid.iterations);
  rigid->set_angle_deg(finite(c.rigid.angle_deg));
  rigid->set_translation_m(finite(c.rigid.translation_m));
  rigid->set_initial_rms_m(finite(c.rigid.initial_rms_m));
  rigid->set_final_rms_m(finite(c.rigid.final_rms_m));
  r->set_alignment(c.revolution ? "revolution" : "bbox");
  if (c.revolution) r->set_revolution_crossing_pairs(c.revolution_crossing_pairs);
  r->set_mean_residual_m(finite(c.mean_residual_m));
  r->set_max_residual_m(finite(c.max_residual_m));
  r->set_mean_back_residual_m(finite(c.mean_back_residual_m));
  r->set_max_back_residual_m(finite(c.max_back_residual_m));
  r->set_flipped_triangles(c.flipped_triangles);
  r->set_solves(c.solves);
  r->set_stopped_by_flip(c.stopped_by_flip);
  r->set_frozen_vertices(c.frozen_vertices);
  r->set_shortened_steps(c.shortened_steps);
  r->set_seconds(finite(c.seconds));
  for (const CorrespondSummary::Part& part : c.parts) {
    auto* p = r->add_parts();
    p->set_name(utf8_sanitized(part.name));
    p->set_source_triangles(static_cast<std::uint32_t>(part.source_triangles));
    p->set_target_triangles(static_cast<std::uint32_t>(part.target_triangles));
    p->set_back_residual_m(finite(part.back_residual_m));
  }
}

void fill_region_part(const ObjectRegion& found, hoi::v1::RegionReport* region) {
  region->set_area_m2(finite(found.area_m2));
  region->set_gated(found.gated);
  region->set_matched(found.matched);
  for (const auto& [name, p] : found.points) {
    auto* point = region->add_points();
    point->set_name(name);
    for (int k = 0; k < 3; ++k) point->add_position_m(finite(p[k]));
  }
}

void fill_object(const PairObjectSummary& o, hoi::v1::PairObjectReport* r) {
  r->set_mesh(utf8_sanitized(o.mesh));
  r->set_raw_vertices(static_cast<std::uint32_t>(o.raw_vertices));
  r->set_raw_triangles(static_cast<std::uint32_t>(o.raw_triangles));
  r->set_metres_per_unit(finite(o.metres_per_unit));
  for (int k = 0; k < 3; ++k) r->add_extent_m(finite(o.extent_m[k]));
  for (const RegionFidelity& f : o.fidelity) {
    auto* region = r->add_regions();
    region->set_name(f.region);
    for (const ObjectRegion& found : o.regions) {
      if (found.name == f.region) fill_region_part(found, region);
    }
    fill_distances(f.raw_to_inner, region->mutable_raw_to_inner_m());
    fill_distances(f.inner_to_raw, region->mutable_inner_to_raw_m());
  }
  if (!o.cleaned) return;
  const CleanSummary& c = o.clean;
  auto* clean = r->mutable_clean();
  clean->set_vertices(static_cast<std::uint32_t>(o.clean_vertices));
  clean->set_voxel_m(finite(c.surface.voxel_m));
  clean->set_cut_area_m2(finite(c.surface.cut_area_m2));
  clean->set_filled_area_m2(finite(c.surface.filled_area_m2));
  clean->set_dropped_parts(c.surface.dropped_parts);
  clean->set_raw_to_clean_p95_m(finite(c.deviation.raw_to_surface.p95_m));
  clean->set_clean_to_raw_p95_m(finite(c.deviation.surface_to_raw.p95_m));
  for (int k = 0; k < 3; ++k) clean->add_extent_growth_m(finite(c.deviation.extent_growth_m[k]));
  fill_sites(c.surface, clean);
  clean->set_vertices_before_decimation(c.decimate.vertices_before);
  clean->set_decimate_rounds(c.decimate.rounds);
  clean->set_decimate_locked_vertices(c.decimate.locked_vertices);
  clean->set_shrink_steps(c.shrink.steps);
  clean->set_stopped_by_guard(c.shrink.stopped_by_guard);
  clean->set_initial_mean_offset_m(finite(c.shrink.initial_mean_offset_m));
  clean->set_mean_offset_m(finite(c.shrink.mean_offset_m));
  clean->set_max_offset_m(finite(c.shrink.max_offset_m));
  fill_timings(c, clean->mutable_timings());
}

}  // namespace

std::string clean_report_json(const geo::TriMesh& raw, const geo::TriMesh& cleaned,
                              const CleanSummary& c) {
  hoi::v1::CleanReport r;
  r.set_raw_vertices(static_cast<std::uint32_t>(raw.num_vertices()));
  r.set_raw_triangles(static_cast<std::uint32_t>(raw.num_triangles()));
  r.set_vertices(static_cast<std::uint32_t>(cleaned.num_vertices()));
  r.set_triangles(static_cast<std::uint32_t>(cleaned.num_triangles()));
  r.set_voxel_m(finite(c.surface.voxel_m));
  r.set_euler_characteristic(geo::euler_characteristic(cleaned));
  r.set_cut_area_m2(finite(c.surface.cut_area_m2));
  r.set_filled_area_m2(finite(c.surface.filled_area_m2));
  r.set_dropped_parts(c.surface.dropped_parts);
  fill_sites(c.surface, &r);
  fill_distances(c.deviation.raw_to_surface, r.mutable_raw_to_clean_m());
  fill_distances(c.deviation.surface_to_raw, r.mutable_clean_to_raw_m());
  for (int k = 0; k < 3; ++k) r.add_extent_growth_m(finite(c.deviation.extent_growth_m[k]));
  r.set_vertices_before_decimation(c.decimate.vertices_before);
  r.set_decimate_rounds(c.decimate.rounds);
  r.set_decimate_locked_vertices(c.decimate.locked_vertices);
  auto* shrink = r.mutable_shrink();
  shrink->set_steps(c.shrink.steps);
  shrink->set_stopped_by_guard(c.shrink.stopped_by_guard);
  shrink->set_initial_mean_offset_m(finite(c.shrink.initial_mean_offset_m));
  shrink->set_mean_offset_m(finite(c.shrink.mean_offset_m));
  shrink->set_max_offset_m(finite(c.shrink.max_offset_m));
  fill_timings(c, r.mutable_timings());
  return to_json(r);
}

std::string correspond_report_json(const CorrespondSummary& summary, std::size_t landmarks) {
  hoi::v1::CorrespondReport r;
  fill_correspond(summary, &r);
  r.set_landmarks(static_cast<std::uint32_t>(landmarks));
  return to_json(r);
}

std::string pair_report_json(const PairSpec& spec, const PairSummary& s, const Status& status) {
  hoi::v1::PairReport r;
  r.set_ok(status.ok());
  if (!status.ok()) {
    r.set_error(utf8_sanitized(status.message()));
    r.set_failed_stage(utf8_sanitized(s.failed_stage));
  }
  r.set_spec(utf8_sanitized(spec.spec_path));
  r.set_floor(spec.floor);
  r.set_landmarks(
      static_cast<std::uint32_t>(s.landmarks.empty() ? spec.landmarks.size() : s.landmarks.size()));
  r.set_auto_landmarks(s.auto_landmarks);
  r.set_fold_free(s.fold_free());
  r.set_kind(to_string(spec.kind));
  r.set_max_contact_p95_m(finite(spec.max_contact_p95_m));
  if (s.map_built) {
    r.set_faithful(s.faithful);
    if (!s.faithful) r.set_unfaithful(utf8_sanitized(s.unfaithful));
  }
  auto* t = r.mutable_timings();
  t->set_import_s(finite(s.timings.import_s));
  t->set_clean_source_s(finite(s.timings.clean_source_s));
  t->set_clean_target_s(finite(s.timings.clean_target_s));
  t->set_correspond_s(finite(s.timings.correspond_s));
  t->set_build_map_s(finite(s.timings.build_map_s));
  t->set_total_s(finite(s.timings.total_s));
  fill_object(s.source, r.mutable_source());
  fill_object(s.target, r.mutable_target());
  if (s.corresponded) fill_correspond(s.correspond, r.mutable_correspond());
  if (s.map_built) {
    r.set_unfixable_inverted_tets(s.unfixable_tets);
    r.set_final_flipped_triangles(s.final_flipped_triangles);
    r.set_final_self_intersections(s.final_self_intersections);
    const UntangleSummary& u = s.fold_free_stage;
    auto* f = r.mutable_fold_free_stage();
    f->set_steiner_splits(u.steiner_splits);
    f->set_slack_used(u.slack_used);
    f->set_slack_vertices_moved(u.slack_vertices);
    f->set_slack_candidates(u.slack_candidates);
    f->set_slack_mean_m(finite(u.slack_mean_m));
    f->set_slack_max_m(finite(u.slack_max_m));
    f->set_outer_iterations(u.outer_iterations);
    f->set_seconds(finite(u.seconds));
    map::map_stats_to_proto(s.map_stats, r.mutable_map());
  }
  for (const std::string& file : s.intermediate_files)
    r.add_intermediate_files(utf8_sanitized(file));
  return to_json(r);
}

std::string regions_report_json(const std::string& mesh, ObjectKind kind,
                                const std::vector<ObjectRegion>& regions) {
  hoi::v1::RegionsReport r;
  r.set_mesh(utf8_sanitized(mesh));
  r.set_kind(to_string(kind));
  for (const ObjectRegion& found : regions) {
    auto* region = r.add_regions();
    region->set_name(utf8_sanitized(found.name));
    fill_region_part(found, region);
  }
  return to_json(r);
}

}  // namespace hoi::pre
