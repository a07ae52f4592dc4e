#pragma once
/// \file
/// The offline spatial-map pipeline for two inner surfaces that share one connectivity:
/// interaction space (TetGen) → harmonic interior map → fold-free stage → MapData.

#include <string>

#include "core/map/map_data.h"
#include "preprocess/interaction_space.h"
#include "preprocess/untangle.h"

namespace hoi::pre {

struct BuildMapOptions {
  InteractionSpaceOptions space;
  bool untangle_enabled = true;
  UntangleOptions untangle;
  std::string source_name;  ///< recorded in the file, informational
  std::string target_name;
  /// Optional: TetGen 0–0.3, harmonic solve 0.3–0.4, fold-free stage 0.4–1 (its share of
  /// the untangle time budget).
  ProgressFn progress{};

  Status validate() const;
};

/// Builds the map f_M from I1 (`inner_source`) to I2 (`inner_target`); the stats and
/// timings are in the returned MapData's `stats`, the fold-free stage's own summary (with
/// the count of inverted tets no motion can fix) in `untangle_summary` if given.
Result<map::MapData> build_map(const geo::TriMesh& inner_source, const geo::TriMesh& inner_target,
                               const BuildMapOptions& options, UntangleSummary* untangle_summary = nullptr);

}  // namespace hoi::pre
