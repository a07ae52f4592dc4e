#pragma once
/// \file
/// The JSON reports `hoi-preprocess` writes with --report: one per subcommand that runs a
/// stage (clean, correspond, pair; build-map's is map::map_stats_json). Each is a message of
/// proto/hoi/v1/preprocess.proto printed by protobuf's JSON mapping (snake_case keys, every
/// field printed, two-space indentation), so scripts and the daemon parse them by field name.
/// Non-finite figures are written as 0 (a JSON number is always finite).

#include <cstddef>
#include <string>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/clean.h"
#include "preprocess/correspond.h"
#include "preprocess/pair_pipeline.h"
#include "preprocess/pair_spec.h"

namespace hoi::pre {

/// hoi.v1.CleanReport: the raw and cleaned meshes' sizes and the cleanup's figures.
std::string clean_report_json(const geo::TriMesh& raw, const geo::TriMesh& cleaned,
                              const CleanSummary& summary);

/// hoi.v1.CorrespondReport of `correspond`, with the number of landmarks it was given.
std::string correspond_report_json(const CorrespondSummary& summary, std::size_t landmarks);

/// hoi.v1.PairReport: per-stage timings, clean offsets per object, correspondence residuals
/// both ways, flipped triangles, rigid ICP figures, the fold-free stage and the map's stats,
/// plus "ok" and, on failure, "error" and "failed_stage". A stage's block is present once the
/// stage ran.
std::string pair_report_json(const PairSpec& spec, const PairSummary& summary,
                             const Status& status);

/// hoi.v1.RegionsReport: the contact parts of one mesh (`import --regions`).
std::string regions_report_json(const std::string& mesh, ObjectKind kind,
                                const std::vector<ObjectRegion>& regions);

}  // namespace hoi::pre
