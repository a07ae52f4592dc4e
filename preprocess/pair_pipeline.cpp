#include "preprocess/pair_pipeline.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "core/geometry/self_intersection.h"
#include "preprocess/mesh_io.h"
#include "preprocess/progress.h"

namespace hoi::pre {
namespace {

using Clock = std::chrono::steady_clock;

// How far a given landmark named like a found point (seat_center, ...) may lie from it, metres.
constexpr double kLandmarkTolerance = 0.1;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Forwards a stage's progress, keeping its fractions non-decreasing (a stage that retries,
// such as the offset surface on a wider grid, must not make a bar run backwards).
class StageProgress {
 public:
  StageProgress(const PairProgressFn& sink, std::string_view stage) : sink_(sink), stage_(stage) {}
  void operator()(double fraction, std::string_view message) {
    if (!sink_) return;
    last_ = std::max(last_, std::clamp(fraction, 0.0, 1.0));
    sink_(stage_, last_, message);
  }
  ProgressFn fn() {
    if (!sink_) return {};
    return [this](double f, std::string_view m) { (*this)(f, m); };
  }

 private:
  const PairProgressFn& sink_;
  std::string stage_;
  double last_ = 0.0;
};

Status write_intermediate(const PairRunOptions& options, const std::string& file,
                          const geo::TriMesh& mesh, PairSummary* summary) {
  if (options.keep_intermediate_dir.empty()) return {};
  const std::string path = (std::filesystem::path(options.keep_intermediate_dir) / file).string();
  HOI_RETURN_IF_ERROR(write_tri_mesh(path, mesh).with_context("--keep-intermediate"));
  summary->intermediate_files.push_back(path);
  return {};
}

Result<geo::TriMesh> import_object(const PairObjectSpec& object, PairObjectSummary* out) {
  ImportSummary imported;
  HOI_ASSIGN_OR_RETURN(geo::TriMesh mesh, import_scene(object.mesh, object.import, &imported));
  apply_placement(object.placement, &mesh);
  out->mesh = object.mesh;
  out->raw_vertices = mesh.num_vertices();
  out->raw_triangles = mesh.num_triangles();
  out->metres_per_unit = imported.metres_per_unit;
  out->extent_m = geo::bounding_box(mesh).sizes();
  return mesh;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", std::isfinite(v) ? v : 0.0);
  return buf;
}
}  // namespace

Result<map::MapData> run_pair(const PairSpec& spec, const PairRunOptions& options,
                              PairSummary* summary) {
  const auto t_start = Clock::now();
  PairSummary local_summary;
  PairSummary& s = summary != nullptr ? *summary : local_summary;
  s = PairSummary{};
  auto failed = [&](std::string_view stage, const Status& status) {
    s.failed_stage = std::string(stage);
    s.timings.total_s = seconds_since(t_start);
    return status.with_context(stage);
  };
  if (!options.keep_intermediate_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.keep_intermediate_dir, ec);
    if (ec)
      return failed("import", invalid_argument("cannot create " + options.keep_intermediate_dir +
                                               ": " + ec.message()));
  }

  // import
  auto t0 = Clock::now();
  StageProgress import_progress(options.progress, "import");
  import_progress(0.0, "reading " + spec.source.mesh);
  Result<geo::TriMesh> raw_source = import_object(spec.source, &s.source);
  if (!raw_source.ok()) return failed("import", raw_source.status().with_context("source"));
  import_progress(0.5, "reading " + spec.target.mesh);
  Result<geo::TriMesh> raw_target = import_object(spec.target, &s.target);
  if (!raw_target.ok()) return failed("import", raw_target.status().with_context("target"));
  if (spec.floor) {
    // Floor mode cuts the objects at y = 0; one placed wholly below or above the floor would
    // lose everything or float, which is a spec mistake (placement, up axis) worth naming.
    for (int k = 0; k < 2; ++k) {
      const char* name = k == 0 ? "source" : "target";
      const Eigen::AlignedBox3d box = geo::bounding_box(k == 0 ? *raw_source : *raw_target);
      const double tol = 0.05 * box.sizes().maxCoeff();
      if (box.max().y() <= 0.0 || box.min().y() > tol) {
        return failed("import", invalid_argument(std::string(name) + " spans y = " +
                                                 num(box.min().y()) + ".." + num(box.max().y()) +
                                                 " m: in floor mode it must stand on y = 0 "
                                                 "(check placement and up)"));
      }
    }
  }
  if (Status w = write_intermediate(options, "source_imported.obj", *raw_source, &s); !w.ok())
    return failed("import", w);
  if (Status w = write_intermediate(options, "target_imported.obj", *raw_target, &s); !w.ok())
    return failed("import", w);
  s.timings.import_s = seconds_since(t0);
  import_progress(1.0, "imported " + std::to_string(s.source.raw_triangles) + " + " +
                           std::to_string(s.target.raw_triangles) + " triangles");

  // clean_source, clean_target
  geo::TriMesh cleaned[2];
  const char* stage_names[2] = {"clean_source", "clean_target"};
  const char* clean_files[2] = {"source_clean.obj", "target_clean.obj"};
  const PairObjectSpec* objects[2] = {&spec.source, &spec.target};
  PairObjectSummary* object_summaries[2] = {&s.source, &s.target};
  const geo::TriMesh* raws[2] = {&*raw_source, &*raw_target};
  // The raw surfaces the contact parts are found and measured on (refined_for_regions).
  const geo::TriMesh part_surfaces[2] = {refined_for_regions(*raw_source),
                                         refined_for_regions(*raw_target)};
  // The contact parts, from the raw geometry: a seat pair without a seat fails here, before
  // the work.
  for (int k = 0; k < 2; ++k) {
    auto regions = find_regions(part_surfaces[k], spec.kind);
    if (!regions.ok())
      return failed("import", regions.status().with_context(k == 0 ? "source" : "target"));
    object_summaries[k]->regions = std::move(regions).value();
    // --keep-intermediate: each part as a mesh of the raw faces it covers.
    for (const ObjectRegion& region : object_summaries[k]->regions) {
      geo::TriMesh part;
      std::unordered_map<std::int32_t, std::int32_t> index;
      for (std::int32_t t : region.triangles) {
        std::array<std::int32_t, 3> tri{};
        for (int c = 0; c < 3; ++c) {
          const std::int32_t v =
              part_surfaces[k].triangles[static_cast<std::size_t>(t)][static_cast<std::size_t>(c)];
          const auto [it, added] =
              index.emplace(v, static_cast<std::int32_t>(part.positions.size()));
          if (added)
            part.positions.push_back(part_surfaces[k].positions[static_cast<std::size_t>(v)]);
          tri[static_cast<std::size_t>(c)] = it->second;
        }
        part.triangles.push_back(tri);
      }
      const std::string file =
          std::string(k == 0 ? "source" : "target") + "_part_" + region.name + ".obj";
      if (Status w = write_intermediate(options, file, part, &s); !w.ok())
        return failed("import", w);
    }
  }
  // Given landmarks named like a found point (seat_center, ...) must agree with it: one that
  // lies far from it is a placement or a typing mistake, and would pull the seat off the seat.
  for (const Landmark& l : spec.landmarks) {
    for (int k = 0; k < 2; ++k) {
      for (const ObjectRegion& region : object_summaries[k]->regions) {
        for (const auto& [name, p] : region.points) {
          const Vec3& given = k == 0 ? l.source : l.target;
          if (name != l.name || (given - p).norm() <= kLandmarkTolerance) continue;
          std::ostringstream msg;
          msg << std::fixed << std::setprecision(3) << "landmark " << l.name << ": its "
              << (k == 0 ? "source" : "target") << " point [" << given.x() << ", " << given.y()
              << ", " << given.z() << "] is " << (given - p).norm() << " m from the " << name
              << " found on the raw " << (k == 0 ? "source" : "target") << " [" << p.x() << ", "
              << p.y() << ", " << p.z() << "] (more than " << kLandmarkTolerance
              << " m): it contradicts the part found there; correct it, or give it another name to "
                 "keep it";
          return failed("import", invalid_argument(msg.str()));
        }
      }
    }
  }
  // The two cleanups are independent: the target's runs on a second thread while the
  // source's reports progress here; the target's progress follows once the source is done, so
  // stages still arrive in order (its bar jumps). Measured on AWS ChairA -> ChairD: the
  // cleanups took 10.1 s in sequence.
  struct CleanRun {
    Result<geo::TriMesh> mesh = internal_error("not run");
    double seconds = 0.0;
  };
  CleanRun runs[2];
  auto clean_one = [&](int k, const ProgressFn& progress) {
    const auto t_begin = Clock::now();
    CleanOptions clean = objects[k]->clean;
    clean.progress = progress;
    runs[k].mesh = clean_mesh(*raws[k], clean, &object_summaries[k]->clean);
    runs[k].seconds = seconds_since(t_begin);
  };
  {
    StageProgress progress(options.progress, stage_names[0]);
    progress(0.0, "cleaning " + std::to_string(raws[0]->num_triangles()) + " triangles");
    std::thread target_thread(clean_one, 1, ProgressFn{});
    clean_one(0, progress.fn());
    target_thread.join();
  }
  for (int k = 0; k < 2; ++k) {
    StageProgress progress(options.progress, stage_names[k]);
    if (k == 1)
      progress(0.0,
               "cleaning " + std::to_string(raws[k]->num_triangles()) + " triangles (in parallel)");
    if (!runs[k].mesh.ok()) return failed(stage_names[k], runs[k].mesh.status());
    cleaned[k] = std::move(runs[k].mesh).value();
    object_summaries[k]->cleaned = true;
    object_summaries[k]->clean_vertices = cleaned[k].num_vertices();
    if (Status w = write_intermediate(options, clean_files[k], cleaned[k], &s); !w.ok())
      return failed(stage_names[k], w);
    (k == 0 ? s.timings.clean_source_s : s.timings.clean_target_s) = runs[k].seconds;
    char msg[128];
    std::snprintf(msg, sizeof msg, "%zu vertices, mean offset %.4f m", cleaned[k].num_vertices(),
                  object_summaries[k]->clean.shrink.mean_offset_m);
    progress(1.0, msg);
  }

  // The contact parts on the cleaned surfaces: a part both objects have is matched onto its
  // counterpart by the correspondence; a part only the source has follows its neighbours.
  std::vector<CorrespondPart> parts;
  {
    constexpr double kOnPart = 0.02;
    for (ObjectRegion& a : s.source.regions) {
      CorrespondPart part;
      part.name = a.name;
      part.source_triangles = region_on_surface(part_surfaces[0], a, cleaned[0], kOnPart);
      for (ObjectRegion& b : s.target.regions) {
        if (b.name != a.name) continue;
        part.target_triangles = region_on_surface(part_surfaces[1], b, cleaned[1], kOnPart);
        a.matched = b.matched = !part.source_triangles.empty() && !part.target_triangles.empty();
      }
      if (!part.source_triangles.empty()) parts.push_back(std::move(part));
    }
  }

  if (spec.floor && spec.floor_sink_m > 0.0) {
    for (geo::TriMesh& m : cleaned) {
      for (Vec3& p : m.positions) p.y() -= spec.floor_sink_m;
    }
  }

  // correspond
  t0 = Clock::now();
  StageProgress correspond_progress(options.progress, "correspond");
  CorrespondOptions nicp = spec.correspond;
  nicp.progress = correspond_progress.fn();
  if (spec.correspond.alignment == CorrespondOptions::Alignment::kBoundingBox)
    nicp.parts = std::move(parts);
  s.landmarks = spec.landmarks;
  if (s.landmarks.empty() && spec.auto_landmarks &&
      spec.correspond.alignment == CorrespondOptions::Alignment::kBoundingBox) {
    // Seat onto seat: the named points both objects' parts have, paired by name.
    // Only the gated parts' points (the seat's): a backrest's centre differs in height from
    // chair to chair as a matter of design, and would tilt the fit of the seat.
    for (const ObjectRegion& a : s.source.regions) {
      for (const ObjectRegion& b : s.target.regions) {
        if (a.name != b.name || !a.gated || !b.gated) continue;
        for (const auto& [name, p] : a.points) {
          for (const auto& [other, q] : b.points) {
            if (name == other) s.landmarks.push_back({name, p, q});
          }
        }
      }
    }
    s.auto_landmarks = aligns_by_landmarks(s.landmarks.size(), spec.floor);
    if (!s.auto_landmarks) s.landmarks.clear();
    // NICP pins the O1' vertex nearest a landmark's source point onto its target point, so
    // each pair is moved by that vertex's offset from the source point: a vertex is asked to
    // move exactly as the landmark does (the same object twice stays the identity).
    for (Landmark& l : s.landmarks) {
      const Vec3 from = l.source - (spec.floor ? Vec3(0, spec.floor_sink_m, 0) : Vec3::Zero());
      const Vec3 to = l.target - (spec.floor ? Vec3(0, spec.floor_sink_m, 0) : Vec3::Zero());
      std::size_t nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t v = 0; v < cleaned[0].positions.size(); ++v) {
        const double d = (cleaned[0].positions[v] - from).squaredNorm();
        if (d < best) {
          best = d;
          nearest = v;
        }
      }
      l.source = cleaned[0].positions[nearest];
      l.target = to + (l.source - from);
    }
  }
  Result<geo::TriMesh> deformed =
      correspond(cleaned[0], cleaned[1], s.landmarks, nicp, &s.correspond);
  if (!deformed.ok()) return failed("correspond", deformed.status());
  s.corresponded = true;
  if (Status w = write_intermediate(options, "source_deformed.obj", *deformed, &s); !w.ok())
    return failed("correspond", w);
  s.timings.correspond_s = seconds_since(t0);
  {
    char msg[128];
    std::snprintf(msg, sizeof msg, "residual mean %.4f m, back %.4f m",
                  s.correspond.mean_residual_m, s.correspond.mean_back_residual_m);
    correspond_progress(1.0, msg);
  }

  // build_map
  t0 = Clock::now();
  StageProgress map_progress(options.progress, "build_map");
  BuildMapOptions map_options = spec.map;
  map_options.source_name = std::filesystem::path(spec.source.mesh).filename().string();
  map_options.target_name = std::filesystem::path(spec.target.mesh).filename().string();
  map_options.progress = map_progress.fn();
  map_options.untangle.stop_if_unfixable = options.stop_if_unfixable;
  if (s.correspond.revolution) map_options.initial_warp = s.correspond.revolution->function();
  // The matched gated parts (the seat) give way far less than the rest
  // (BuildMapOptions::on_contact).
  std::shared_ptr<const geo::TriangleTree> exact_parts;
  {
    geo::TriMesh parts_mesh;
    parts_mesh.positions = cleaned[0].positions;
    for (const CorrespondPart& part : nicp.parts) {
      const bool gated =
          std::any_of(s.source.regions.begin(), s.source.regions.end(),
                      [&](const ObjectRegion& r) { return r.name == part.name && r.gated; });
      if (part.target_triangles.empty() || !gated) continue;
      for (std::int32_t f : part.source_triangles)
        parts_mesh.triangles.push_back(cleaned[0].triangles[static_cast<std::size_t>(f)]);
    }
    if (!parts_mesh.triangles.empty()) {
      exact_parts = std::make_shared<const geo::TriangleTree>(std::move(parts_mesh));
      map_options.on_contact = [exact_parts](const Vec3& p) {
        return exact_parts->closest(p).distance <= 1e-9;
      };
    }
  }
  // The map's distance fields describe the objects as imported: the real surfaces.
  map_options.raw_source = raws[0];
  map_options.raw_target = raws[1];
  UntangleSummary untangled;
  Result<map::MapData> built = build_map(cleaned[0], *deformed, map_options, &untangled);
  if (!built.ok()) return failed("build_map", built.status());
  s.map_built = true;
  s.map_stats = built->stats;
  s.unfixable_tets = untangled.unfixable;
  // Strictly turned: the floor cut may leave I1 a sliver of no area, which is not a flip.
  s.final_flipped_triangles =
      geo::count_flipped(built->inner_source_positions, built->inner_target_positions,
                         built->inner_triangles, /*count_degenerate=*/false);
  s.final_self_intersections = static_cast<int>(
      geo::find_self_intersections(built->inner_target(), {.max_reported = 1000}).size());
  s.fold_free_stage = untangled;
  // Fidelity against the raw objects: I1 to the raw source, I2 (as the fold-free stage left
  // it) to the raw target, on each contact part and on the whole.
  {
    const geo::TriMesh inner[2] = {built->inner_source(), built->inner_target()};
    // The image of each matched source part on I1 (and, sharing its triangles, on I2).
    std::vector<std::pair<std::string, std::vector<std::int32_t>>> images;
    for (const ObjectRegion& region : s.source.regions) {
      if (region.matched)
        images.emplace_back(region.name,
                            region_on_surface(part_surfaces[0], region, inner[0], 0.02));
    }
    for (int k = 0; k < 2; ++k) {
      PairObjectSummary& o = *object_summaries[k];
      o.fidelity.clear();
      ObjectRegion whole;
      whole.name = "all";
      o.fidelity.push_back(region_fidelity(part_surfaces[k], whole, inner[k]));
      for (const ObjectRegion& region : o.regions) {
        const std::vector<std::int32_t>* image = nullptr;
        for (const auto& [name, triangles] : images) {
          if (name == region.name && region.matched) image = &triangles;
        }
        o.fidelity.push_back(region_fidelity(part_surfaces[k], region, inner[k], image));
        const RegionFidelity& f = o.fidelity.back();
        if (region.gated && f.p95_m() > spec.max_contact_p95_m) {
          const std::string side = k == 0 ? "source" : "target", inner_name = k == 0 ? "I1" : "I2";
          auto cm = [](double m) {
            std::ostringstream text;
            text << std::fixed << std::setprecision(1) << 100 * m << " cm";
            return text.str();
          };
          std::ostringstream msg;
          msg << (s.unfaithful.empty() ? "" : "; ") << side << " " << region.name << ": "
              << inner_name << " is " << cm(f.p95_m()) << " (p95) from the raw " << side << "'s "
              << region.name << " (raw to " << inner_name << " " << cm(f.raw_to_inner.p95_m) << ", "
              << inner_name << " to raw " << cm(f.inner_to_raw.p95_m) << "; bound "
              << cm(spec.max_contact_p95_m) << ")";
          s.unfaithful += msg.str();
          s.faithful = false;
        }
      }
    }
  }
  if (!options.keep_intermediate_dir.empty()) {
    geo::TriMesh i1, i2;
    i1.positions = built->inner_source_positions;
    i2.positions = built->inner_target_positions;
    i1.triangles = i2.triangles = built->inner_triangles;
    if (Status w = write_intermediate(options, "I1.obj", i1, &s); !w.ok())
      return failed("build_map", w);
    if (Status w = write_intermediate(options, "I2.obj", i2, &s); !w.ok())
      return failed("build_map", w);
  }
  s.timings.build_map_s = seconds_since(t0);
  map_progress(1.0, std::to_string(s.map_stats.tets) + " tets, " +
                        std::to_string(s.map_stats.inverted_tets_after) +
                        " inverted after the fold-free stage");
  s.timings.total_s = seconds_since(t_start);
  return built;
}

}  // namespace hoi::pre
