#pragma once
/// \file
/// The whole offline stage for one object pair (DESIGN.md step 1): import both raw
/// meshes into their object frames, clean each (clean.h), deform O1' onto O2' (correspond.h),
/// and build the spatial map from I1 = O1' and I2 = O1'' (build_map.h). `hoi-preprocess pair`
/// runs it from a pair spec; the daemon runs that as a child process and follows its progress.
///
/// Stages, in order, with the names progress events carry (documented in the README):
///   import        both meshes read, converted to metres and +Y up, placed
///   clean_source  O1' from the source's raw mesh
///   clean_target  O2' from the target's raw mesh
///   correspond    O1'' (rigid ICP without landmarks, then NICP)
///   build_map     interaction space, harmonic map, fold-free stage
/// Within a stage the fraction never decreases.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/map/map_data.h"
#include "preprocess/object_regions.h"
#include "preprocess/pair_spec.h"
#include "preprocess/untangle.h"

namespace hoi::pre {

/// One progress event: the stage's name, its fraction done (0..1, non-decreasing within the
/// stage), and a message.
using PairProgressFn =
    std::function<void(std::string_view stage, double fraction, std::string_view message)>;

struct PairRunOptions {
  PairProgressFn progress;  ///< optional; called on the calling thread
  /// When set, every stage's mesh output is written there as OBJ: source_imported.obj and
  /// target_imported.obj (raw, in the object frames), source_clean.obj (O1'),
  /// target_clean.obj (O2'), source_deformed.obj (O1''), and I1.obj / I2.obj (the map's inner
  /// surfaces, cut at the floor in floor mode). The directory is created if needed.
  std::string keep_intermediate_dir;
  /// Skip the fold-free stage's search when some inverted tet has all its vertices fixed (no
  /// fold-free map exists; the search would spend its whole time budget). Off when the caller
  /// will keep a map with folds anyway and wants as few as possible.
  bool stop_if_unfixable = true;
};

struct PairObjectSummary {
  /// The contact parts found on the raw mesh (object_regions.h), and the fidelity of the
  /// map's inner surface (I1 for the source, I2 for the target) to the raw mesh on each of
  /// them and on the whole ("all"), once the map is built.
  std::vector<ObjectRegion> regions;
  std::vector<RegionFidelity> fidelity;
  std::string mesh;
  std::size_t raw_vertices = 0;
  std::size_t raw_triangles = 0;
  double metres_per_unit = 1.0;
  Vec3 extent_m = Vec3::Zero();  ///< bounding box of the placed raw mesh
  bool cleaned = false;
  std::size_t clean_vertices = 0;
  CleanSummary clean;
};

/// Wall-clock seconds per stage. The two cleanups run at the same time (each figure is its
/// own), so total_s is less than the sum.
struct PairTimings {
  double import_s = 0.0;
  double clean_source_s = 0.0;
  double clean_target_s = 0.0;
  double correspond_s = 0.0;
  double build_map_s = 0.0;
  double total_s = 0.0;
};

struct PairSummary {
  PairObjectSummary source;
  PairObjectSummary target;
  /// The landmarks the correspondence used: the spec's, or those found on the raw objects.
  std::vector<Landmark> landmarks;
  bool auto_landmarks = false;
  bool corresponded = false;
  CorrespondSummary correspond;
  bool map_built = false;
  map::MapStats map_stats;
  /// Inverted tets after the harmonic solve whose four vertices are all fixed (on I or E):
  /// no fold-free map exists for this I1/I2 when it is positive.
  int unfixable_tets = 0;
  /// Triangles of the map's final I2 (where the fold-free stage put I's vertices) turned by
  /// more than 90° against I1. Reported only: with every tet positive and I2 free of
  /// crossings, a turned triangle is a part the map rotates (a chair's leg foot carried up
  /// onto a cantilever's frame), not a fold.
  int final_flipped_triangles = 0;
  /// Pairs of triangles of the final I2 that cross each other (up to 1000 counted). Positive
  /// tets alone do not make the map one-to-one at the boundary: the exterior around a
  /// surface edge can wrap past itself; a crossing I2 is that, and is refused.
  int final_self_intersections = 0;
  /// The fold-free stage's own figures: Steiner splits, slack (how far I2 gave way), time.
  UntangleSummary fold_free_stage;
  PairTimings timings;
  std::string failed_stage;  ///< empty when every stage ran
  std::vector<std::string> intermediate_files;

  /// Every contact part of I1 and I2 is within the spec's max_contact_p95_m of the raw
  /// objects (true when the kind has no detected part); `unfaithful` names the ones that
  /// are not, with their figures.
  bool faithful = true;
  std::string unfaithful;

  /// The map was built, has no inverted tet, and its final I2 does not cross itself.
  bool fold_free() const {
    return map_built && map_stats.inverted_tets_after == 0 && final_self_intersections == 0;
  }
};

/// Runs every stage. On failure the Status names the stage ("clean_target: ...") and
/// `summary` holds what the stages before it measured. A built map is returned even when it
/// still has inverted tets (summary->fold_free() is false); the caller decides what to do.
Result<map::MapData> run_pair(const PairSpec& spec, const PairRunOptions& options = {},
                              PairSummary* summary = nullptr);

}  // namespace hoi::pre
