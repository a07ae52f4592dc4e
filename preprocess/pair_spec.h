#pragma once
/// \file
/// The pair spec: one YAML file that says everything `hoi-preprocess pair` needs to turn two
/// raw object meshes into a spatial map — the meshes, how each becomes metres, +Y up and its
/// object frame, floor mode, landmarks, and the options of every stage. The README's
/// "Pair spec" section is the user's reference for every field and default; the example specs
/// are in config/pairs/.
///
/// Parsing is strict, since a spec usually comes from an operator or the daemon's admin RPC:
/// unknown keys, values of the wrong type or out of range, and mesh files that do not exist
/// are all reported, each with its key path and the line and column in the file
/// ("pair.yaml:7:10: source.units: ..."), before any work starts.

#include <filesystem>
#include <string>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"
#include "preprocess/build_map.h"
#include "preprocess/clean.h"
#include "preprocess/correspond.h"
#include "preprocess/object_regions.h"
#include "preprocess/scene_import.h"

namespace hoi::pre {

/// How an imported mesh (metres, +Y up) is placed in its object frame (DESIGN.md: origin on
/// the floor below the object's reference point, +Z its front).
struct Placement {
  enum class Mode : std::uint8_t {
    kAuto,      ///< centre the bounding box in x and z on the origin, its bottom on y = 0
    kFile,      ///< keep the file's coordinates
    kExplicit,  ///< p -> Ry(yaw) p + translation, after centring when `center` is set
  };
  Mode mode = Mode::kAuto;
  Vec3 translation_m = Vec3::Zero();
  double yaw_deg = 0.0;  ///< about +Y, counter-clockwise seen from above
  /// kExplicit: centre on the floor first, as kAuto does (for a model whose front is not +Z).
  bool center = false;
};

/// One object of the pair.
struct PairObjectSpec {
  /// The raw mesh file, any format `import` reads; relative paths in the file are resolved
  /// against the spec file's directory, so this is the resolved path.
  std::string mesh;
  ImportOptions import;  ///< units (0 = the file's own, else 1) and up axis
  Placement placement;
  CleanOptions clean;  ///< the spec's `clean` block with this object's own overrides
};

struct PairSpec {
  std::string spec_path;  ///< as given, for messages
  PairObjectSpec source;
  PairObjectSpec target;
  /// Floor mode (chairs, sofas, bikes: the interaction space is a half ball on y = 0);
  /// false for hand-held objects (a full ball).
  bool floor = true;
  /// What the objects are (`kind: seat | bike | handheld`; default seat with a floor, else
  /// handheld): it decides which contact parts are found and held to the fidelity bound.
  ObjectKind kind = ObjectKind::kSeat;
  /// The fidelity bound (`max_contact_p95_m`): a contact part (seat top, rim) of I1 or I2 whose
  /// 95th-percentile distance to the raw object is larger makes the map unfaithful.
  double max_contact_p95_m = 0.015;
  /// `auto_landmarks` (default true): with no `landmarks`, the named points of the gated
  /// contact parts found on both raw objects (seat_center, seat_front, ... —
  /// object_regions.h) are the landmarks, seat onto seat whatever the bounding boxes say: in
  /// floor mode they fix the per-axis alignment (initial_alignment) in place of the bounding
  /// boxes and rigid ICP. The parts themselves are matched by NICP either way
  /// (CorrespondPart).
  bool auto_landmarks = true;
  /// Named pairs of points, metres, in the two object frames (after placement). One named like a
  /// point of a found part (seat_center, seat_front, ..., back_center) must lie within 10 cm of
  /// it on both objects, else `pair` refuses the spec (exit 2): it contradicts the part.
  std::vector<Landmark> landmarks;
  CorrespondOptions correspond;  ///< `floor` already copied in
  BuildMapOptions map;           ///< `space.floor_mode` already copied in
  /// Floor mode: both cleaned surfaces are lowered by this much before the correspondence, so
  /// the floor cut crosses the legs' side walls instead of the cleaned surface's underside,
  /// which the shrink leaves within micrometres of y = 0 and slightly uneven (TetGen crashed
  /// on the slivers such a cut makes). Metres; 0 turns it off.
  double floor_sink_m = 0.001;
};

/// Reads and checks a spec file. Errors are invalid_argument (bad YAML, unknown keys, wrong
/// types or ranges) or not_found (the spec or a mesh file missing); the message lists every
/// problem found, one per line, each as "file:line:column: key.path: what is wrong".
Result<PairSpec> load_pair_spec(const std::string& path);

/// The same from YAML text: `name` is used in messages, relative mesh paths resolve against
/// `base_dir`.
Result<PairSpec> parse_pair_spec(const std::string& yaml_text, const std::string& name,
                                 const std::filesystem::path& base_dir);

/// A landmark file for `hoi-preprocess correspond`: the pair spec's `landmarks` list, either
/// alone or under a `landmarks:` key, read and checked as in a spec (messages name the file,
/// line and column).
Result<std::vector<Landmark>> parse_landmarks(const std::string& yaml_text,
                                              const std::string& name);

/// Applies `placement` to a mesh in metres, +Y up.
void apply_placement(const Placement& placement, geo::TriMesh* mesh);

}  // namespace hoi::pre
