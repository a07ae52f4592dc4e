#include "preprocess/pair_spec.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>

#include "core/yaml/yaml_reader.h"

namespace hoi::pre {
namespace {

// Collects every problem of a spec with its key path and position; the spec is refused if any.
using SpecReader = yaml::Reader;

void read_clean(SpecReader& r, const YAML::Node& node, const std::string& path,
                CleanOptions* clean) {
  if (!node) return;
  if (!r.expect_map(node, path,
                    {"resolution", "voxel_m", "band_voxels", "fill_max_voxels", "target_vertices",
                     "shrink_steps", "min_offset_voxels"})) {
    return;
  }
  r.integer(node["resolution"], path + ".resolution", 8, 512, &clean->surface.cells);
  r.number(node["voxel_m"], path + ".voxel_m", 1e-4, 1.0, &clean->surface.voxel_m);
  r.number(node["band_voxels"], path + ".band_voxels", 0.5, 4.0, &clean->surface.band_voxels);
  r.number(node["fill_max_voxels"], path + ".fill_max_voxels", 0.0, 16.0,
           &clean->surface.fill_max_voxels);
  r.integer(node["target_vertices"], path + ".target_vertices", 100, 200000,
            &clean->target_vertices);
  r.integer(node["shrink_steps"], path + ".shrink_steps", 1, 10000, &clean->shrink.max_steps);
  r.number(node["min_offset_voxels"], path + ".min_offset_voxels", 0.0, 10.0,
           &clean->min_offset_voxels);
}

void read_object(SpecReader& r, const YAML::Node& node, const std::string& path,
                 const std::filesystem::path& base_dir, const CleanOptions& clean,
                 PairObjectSpec* object) {
  object->clean = clean;
  if (!r.expect_map(node, path, {"mesh", "units", "up", "placement", "clean"})) return;
  std::string mesh;
  const YAML::Node mesh_node = node["mesh"];
  if (!mesh_node) {
    r.error(node.Mark(), path, "missing required key 'mesh' (the raw mesh file)");
  } else if (r.string(mesh_node, path + ".mesh", &mesh)) {
    std::filesystem::path p(mesh);
    if (p.is_relative()) p = base_dir / p;
    object->mesh = p.lexically_normal().string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) {
      r.missing_file(mesh_node.Mark(), path + ".mesh",
                     "mesh file " + object->mesh + " does not exist");
    }
  }
  r.number_or_auto(node["units"], path + ".units", 1e-6, 1e6, &object->import.metres_per_unit);
  if (const YAML::Node up = node["up"]) {
    const std::string s = up.IsScalar() ? up.Scalar() : std::string();
    if (s == "file") {
      object->import.up = UpAxis::kFromFile;
    } else if (s == "y") {
      object->import.up = UpAxis::kY;
    } else if (s == "z") {
      object->import.up = UpAxis::kZ;
    } else {
      r.error(up.Mark(), path + ".up", "expected file, y or z, got " + SpecReader::describe(up));
    }
  }
  if (const YAML::Node pl = node["placement"]) {
    const std::string pp = path + ".placement";
    if (pl.IsScalar() && pl.Scalar() == "auto") {
      object->placement.mode = Placement::Mode::kAuto;
    } else if (pl.IsScalar() && pl.Scalar() == "file") {
      object->placement.mode = Placement::Mode::kFile;
    } else if (pl.IsMap()) {
      object->placement.mode = Placement::Mode::kExplicit;
      if (r.expect_map(pl, pp, {"center", "yaw_deg", "translation"})) {
        r.boolean(pl["center"], pp + ".center", &object->placement.center);
        r.number(pl["yaw_deg"], pp + ".yaw_deg", -360.0, 360.0, &object->placement.yaw_deg);
        r.vec3(pl["translation"], pp + ".translation", &object->placement.translation_m);
      }
    } else {
      r.error(pl.Mark(), pp,
              "expected auto, file or a map {center: true|false, yaw_deg: d, translation: [x, y, "
              "z]}, got " +
                  SpecReader::describe(pl));
    }
  }
  read_clean(r, node["clean"], path + ".clean", &object->clean);
}

void read_landmarks(SpecReader& r, const YAML::Node& node, std::vector<Landmark>* out) {
  if (!node) return;
  if (!node.IsSequence()) {
    r.error(node.Mark(), "landmarks",
            "expected a list of {name, source, target}, got " + SpecReader::describe(node));
    return;
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node l = node[i];
    const std::string path = "landmarks[" + std::to_string(i) + "]";
    if (!r.expect_map(l, path, {"name", "source", "target"})) continue;
    Landmark mark;
    bool ok = true;
    for (const char* key : {"name", "source", "target"}) {
      if (!l[key]) {
        r.error(l.Mark(), path, std::string("missing required key '") + key + "'");
        ok = false;
      }
    }
    if (!ok) continue;
    ok = r.string(l["name"], path + ".name", &mark.name);
    ok = r.vec3(l["source"], path + ".source", &mark.source) && ok;
    ok = r.vec3(l["target"], path + ".target", &mark.target) && ok;
    if (ok && !names.insert(mark.name).second) {
      r.error(l["name"].Mark(), path + ".name", "landmark '" + mark.name + "' is named twice");
      ok = false;
    }
    if (ok) out->push_back(mark);
  }
}

void read_correspond(SpecReader& r, const YAML::Node& node, CorrespondOptions* nicp) {
  if (!node) return;
  if (!r.expect_map(node, "correspond",
                    {"rigid_icp", "rigid_iterations", "rigid_trim_fraction", "rigid_max_angle_deg",
                     "stiffness", "iterations_per_stiffness", "landmark_weight",
                     "max_match_distance", "max_normal_angle_deg", "match_facing", "alignment",
                     "revolution_smoothing", "revolution_wall_band", "nonrigid"})) {
    return;
  }
  r.boolean(node["nonrigid"], "correspond.nonrigid", &nicp->nonrigid);
  r.integer(node["revolution_smoothing"], "correspond.revolution_smoothing", 0, 10000,
            &nicp->revolution.smoothing_passes);
  r.number(node["revolution_wall_band"], "correspond.revolution_wall_band", 0.0, 0.95,
           &nicp->revolution.wall_band);
  if (std::string a; node["alignment"] && r.string(node["alignment"], "correspond.alignment", &a)) {
    if (a == "bbox") {
      nicp->alignment = CorrespondOptions::Alignment::kBoundingBox;
    } else if (a == "revolution") {
      nicp->alignment = CorrespondOptions::Alignment::kRevolution;
    } else {
      r.error(node["alignment"].Mark(), "correspond.alignment",
              "expected bbox or revolution, got '" + a + "'");
    }
  }
  r.boolean(node["rigid_icp"], "correspond.rigid_icp", &nicp->rigid_icp);
  r.integer(node["rigid_iterations"], "correspond.rigid_iterations", 1, 1000,
            &nicp->rigid.max_iterations);
  r.number(node["rigid_trim_fraction"], "correspond.rigid_trim_fraction", 0.05, 1.0,
           &nicp->rigid.trim_fraction);
  r.number(node["rigid_max_angle_deg"], "correspond.rigid_max_angle_deg", 0.1, 180.0,
           &nicp->rigid.max_angle_deg);
  if (const YAML::Node s = node["stiffness"]) {
    if (!s.IsSequence() || s.size() == 0) {
      r.error(s.Mark(), "correspond.stiffness",
              "expected a non-empty list of positive numbers, got " + SpecReader::describe(s));
    } else {
      std::vector<double> values;
      for (std::size_t i = 0; i < s.size(); ++i) {
        double v = 0;
        if (r.number(s[i], "correspond.stiffness[" + std::to_string(i) + "]", 1e-6, 1e6, &v))
          values.push_back(v);
      }
      if (values.size() == s.size()) nicp->stiffness = values;
    }
  }
  r.integer(node["iterations_per_stiffness"], "correspond.iterations_per_stiffness", 1, 100,
            &nicp->iterations_per_stiffness);
  r.number(node["landmark_weight"], "correspond.landmark_weight", 0.0, 1e6, &nicp->landmark_weight);
  r.number(node["max_match_distance"], "correspond.max_match_distance", 1e-4, 10.0,
           &nicp->max_match_distance);
  r.number(node["max_normal_angle_deg"], "correspond.max_normal_angle_deg", 1.0, 180.0,
           &nicp->max_normal_angle_deg);
  r.boolean(node["match_facing"], "correspond.match_facing", &nicp->match_facing);
}

void read_map(SpecReader& r, const YAML::Node& node, BuildMapOptions* map, double* floor_sink_m) {
  if (!node) return;
  if (!r.expect_map(node, "map",
                    {"radius_m", "quality", "max_tet_volume_m3", "outer_edge_m", "floor_sink_m",
                     "untangle", "untangle_time_limit_s", "surface_slack", "slack_weight",
                     "contact_slack_factor", "split_fixed_edges", "lbfgs_history"})) {
    return;
  }
  r.number_or_auto(node["radius_m"], "map.radius_m", 1e-3, 1e3, &map->space.outer_radius_m);
  r.number(node["quality"], "map.quality", 1.1, 10.0, &map->space.radius_edge_ratio);
  r.number(node["max_tet_volume_m3"], "map.max_tet_volume_m3", 0.0, 1e3,
           &map->space.max_tet_volume_m3);
  r.number_or_auto(node["outer_edge_m"], "map.outer_edge_m", 1e-3, 1e3, &map->space.outer_edge_m);
  r.number(node["floor_sink_m"], "map.floor_sink_m", 0.0, 0.05, floor_sink_m);
  r.boolean(node["untangle"], "map.untangle", &map->untangle_enabled);
  r.number(node["untangle_time_limit_s"], "map.untangle_time_limit_s", 0.1, 3600.0,
           &map->untangle.time_limit_s);
  r.boolean(node["surface_slack"], "map.surface_slack", &map->surface_slack);
  r.number(node["slack_weight"], "map.slack_weight", 1e-3, 1e6, &map->untangle.slack_weight);
  r.number(node["contact_slack_factor"], "map.contact_slack_factor", 1.0, 1e6,
           &map->contact_slack_factor);
  r.boolean(node["split_fixed_edges"], "map.split_fixed_edges", &map->split_fixed_edges);
  r.integer(node["lbfgs_history"], "map.lbfgs_history", 1, 1024, &map->untangle.lbfgs_history);
}

}  // namespace

Result<PairSpec> parse_pair_spec(const std::string& yaml_text, const std::string& name,
                                 const std::filesystem::path& base_dir) {
  SpecReader r(name);
  HOI_ASSIGN_OR_RETURN(const YAML::Node loaded, load_yaml(r, yaml_text));
  // Read through a const node: a non-const operator[] would insert the keys it looks up.
  const YAML::Node& root = loaded;
  PairSpec spec;
  spec.spec_path = name;
  // yaml-cpp reports conversion errors by exception; every read above checks types first, so
  // one here is a bug in this reader, reported as such rather than as the user's mistake.
  try {
    if (!r.expect_map(root, "",
                      {"version", "source", "target", "floor", "kind", "max_contact_p95_m",
                       "auto_landmarks", "landmarks", "clean", "correspond", "map"})) {
      return invalid_argument(r.errors().front());
    }
    int version = 1;
    if (r.integer(root["version"], "version", 0, 1000, &version) && version != 1) {
      r.error(root["version"].Mark(), "version",
              "unsupported spec version " + std::to_string(version) + " (this tool reads 1)");
    }
    CleanOptions clean;
    read_clean(r, root["clean"], "clean", &clean);
    for (const char* key : {"source", "target"}) {
      const YAML::Node object = root[key];
      if (!object) {
        r.error(root.Mark(), "", std::string("missing required key '") + key + "'");
        continue;
      }
      read_object(r, object, key, base_dir, clean,
                  std::string_view(key) == "source" ? &spec.source : &spec.target);
    }
    r.boolean(root["floor"], "floor", &spec.floor);
    spec.kind = spec.floor ? ObjectKind::kSeat : ObjectKind::kHandheld;
    std::string kind;
    if (r.string(root["kind"], "kind", &kind)) {
      if (kind == "seat") {
        spec.kind = ObjectKind::kSeat;
      } else if (kind == "bike") {
        spec.kind = ObjectKind::kBike;
      } else if (kind == "handheld") {
        spec.kind = ObjectKind::kHandheld;
      } else {
        r.error(root["kind"].Mark(), "kind", "expected seat, bike or handheld, got '" + kind + "'");
      }
    }
    r.number(root["max_contact_p95_m"], "max_contact_p95_m", 0.001, 1.0, &spec.max_contact_p95_m);
    r.boolean(root["auto_landmarks"], "auto_landmarks", &spec.auto_landmarks);
    read_landmarks(r, root["landmarks"], &spec.landmarks);
    read_correspond(r, root["correspond"], &spec.correspond);
    read_map(r, root["map"], &spec.map, &spec.floor_sink_m);
  } catch (const YAML::Exception& e) {
    return internal_error(name + ": the spec reader failed on valid YAML: " + e.what());
  }
  spec.correspond.floor = spec.floor;
  spec.map.space.floor_mode = spec.floor;
  HOI_RETURN_IF_ERROR(r.status());
  // Every range the options check themselves is also checked above with a key path; this is
  // the backstop for combinations.
  for (const PairObjectSpec* o : {&spec.source, &spec.target}) {
    HOI_RETURN_IF_ERROR(o->clean.validate().with_context(name));
    HOI_RETURN_IF_ERROR(o->import.validate().with_context(name));
  }
  HOI_RETURN_IF_ERROR(spec.correspond.validate().with_context(name));
  HOI_RETURN_IF_ERROR(spec.map.validate().with_context(name));
  return spec;
}

Result<std::vector<Landmark>> parse_landmarks(const std::string& yaml_text,
                                              const std::string& name) {
  SpecReader r(name);
  HOI_ASSIGN_OR_RETURN(const YAML::Node loaded, load_yaml(r, yaml_text));
  // Read through a const node: a non-const operator[] would insert the keys it looks up.
  const YAML::Node& root = loaded;
  std::vector<Landmark> out;
  try {
    // Either the list itself or a map with the pair spec's `landmarks` key.
    if (root.IsMap()) {
      if (!root["landmarks"]) {
        r.error(root.Mark(), "", "missing required key 'landmarks'");
      } else if (r.expect_map(root, "", {"landmarks"})) {
        read_landmarks(r, root["landmarks"], &out);
      }
    } else {
      read_landmarks(r, root, &out);
    }
  } catch (const YAML::Exception& e) {
    return internal_error(name + ": the landmark reader failed on valid YAML: " + e.what());
  }
  HOI_RETURN_IF_ERROR(r.status());
  return out;
}

Result<PairSpec> load_pair_spec(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return not_found("pair spec " + path + " does not exist");
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("pair spec " + path + " cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  const std::filesystem::path base =
      std::filesystem::absolute(std::filesystem::path(path)).parent_path();
  return parse_pair_spec(text.str(), path, base);
}

void apply_placement(const Placement& placement, geo::TriMesh* mesh) {
  switch (placement.mode) {
    case Placement::Mode::kFile:
      return;
    case Placement::Mode::kAuto: {
      const Eigen::AlignedBox3d box = geo::bounding_box(*mesh);
      if (box.isEmpty()) return;
      const Vec3 shift(-box.center().x(), -box.min().y(), -box.center().z());
      for (Vec3& p : mesh->positions) p += shift;
      return;
    }
    case Placement::Mode::kExplicit: {
      if (placement.center) apply_placement({}, mesh);
      const Mat3 r = Eigen::AngleAxisd(placement.yaw_deg * std::numbers::pi / 180.0, Vec3::UnitY())
                         .toRotationMatrix();
      for (Vec3& p : mesh->positions) p = r * p + placement.translation_m;
      return;
    }
  }
}

}  // namespace hoi::pre
