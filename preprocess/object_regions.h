#pragma once
/// \file
/// The parts of an object where people touch it, found from its raw geometry by object kind,
/// and how faithfully a map's inner surface follows the raw object there.
///
/// - kSeat (chairs, stools, sofas): the seat top — the largest upward-facing area at sitting
///   height (area-weighted histogram of the heights of triangles within 30° of +Y, 2 cm bins,
///   between 0.2 and 1.0 m; the peak bin and its neighbours within 3 cm), with its centre and
///   the midpoints of its front (+Z), back, left (+X) and right edges (area-weighted 5th and
///   95th percentiles across it).
/// - kHandheld (glasses, mugs, bottles): the rim — the top 10% of the object's height.
/// - kBike: no part is detected yet; only the whole object is measured.
/// The whole raw surface is always a region ("all").
///
/// Fidelity per region: raw surface points of the region → the inner surface (does I cover
/// the part?) and inner-surface points whose closest raw point lies in the region, within
/// 10 cm of it → the raw mesh (does I float off it? — farther points are parts of I with no
/// counterpart here, such as a chair's back over a backless stool), mean and 95th
/// percentile, metres.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/fidelity.h"

namespace hoi::pre {

enum class ObjectKind : std::uint8_t { kSeat, kBike, kHandheld };

const char* to_string(ObjectKind kind);

/// A detected part: the raw triangles it covers and its named points (object frame, metres).
struct ObjectRegion {
  std::string name;               ///< "seat", "rim"
  std::vector<std::int32_t> triangles;
  double area_m2 = 0.0;
  std::vector<std::pair<std::string, Vec3>> points;  ///< e.g. seat_center, seat_front
};

/// The contact parts of `raw` (metres, +Y up, object frame) for `kind`. Errors name what is
/// missing (kSeat: nothing faces up at sitting height).
Result<std::vector<ObjectRegion>> find_regions(const geo::TriMesh& raw, ObjectKind kind);

struct RegionFidelity {
  std::string region;
  DistanceStats raw_to_inner;
  DistanceStats inner_to_raw;
  /// The worse of the two 95th percentiles, metres: the figure the gate compares.
  double p95_m() const { return std::max(raw_to_inner.p95_m, inner_to_raw.p95_m); }
};

/// Fidelity of `inner` against `raw` on `region` (its triangles; an empty list is the whole
/// surface). `samples` points each way.
RegionFidelity region_fidelity(const geo::TriMesh& raw, const ObjectRegion& region, const geo::TriMesh& inner,
                               int samples = 3000);

}  // namespace hoi::pre
