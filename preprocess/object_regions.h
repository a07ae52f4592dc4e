#pragma once
/// \file
/// The parts of an object where people touch it, found from its raw geometry by object kind,
/// and how faithfully a map's inner surface follows the raw object there.
///
/// - kSeat (chairs, stools, sofas): the seat top — the largest upward-facing area at sitting
///   height (area-weighted histogram of the heights of triangles within 30° of +Y, 2 cm bins,
///   between 0.2 and 1.0 m; the peak bin and its neighbours within 3 cm), with its centre and
///   the midpoints of its front (+Z), back, left (+X) and right edges (area-weighted 5th and
///   95th percentiles across it). Faces buried in the object or covered (the point 3 cm above
///   them inside the object: a back cushion resting on the seat base) are not the seat.
///   Then the backrest's front face when there is one: faces turned forward (within 50° of
///   +Z, tilted up at most 60°) from 8 to 80 cm above the seat top, behind the seat's centre
///   and within its width (5 cm either side), not buried; the band of ±12 cm (depth) around
///   their area-weighted median is the backrest ("back", with back_center), when it has
///   100 cm² or more. The back is measured and matched, not gated: people lean on it, they sit
///   on the seat. Then the armrest tops ("arms", with arm_left / arm_right), when there are
///   some: upward faces 10–40 cm above the seat top at or beyond its sides (3 cm in), over its
///   depth, the ±3 cm band around their median height; measured and matched, not gated.
/// - kHandheld (glasses, mugs, bottles): the rim — the top 10% of the object's height (gated) —
///   and the base, the bottom 10% (reported).
/// - kBike: no part is detected (saddle, grips and cranks are not found automatically); only
///   the whole object is measured.
/// The whole raw surface is always a region ("all").
///
/// Fidelity per region, mean and 95th percentile, metres: for a part both objects have, between
/// the raw part and the image of the source's part in I1 or I2 (the seat's image must land on
/// the target's seat and cover it: a part with no counterpart — a chair's arms over an
/// armless chair's seat edge — floats near the seat without counting against it); for the
/// others, raw points of the part → I and I points near the part → raw.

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
  std::string name;  ///< "seat", "rim"
  std::vector<std::int32_t> triangles;
  double area_m2 = 0.0;
  std::vector<std::pair<std::string, Vec3>> points;  ///< e.g. seat_center, seat_front
  /// The fidelity gate applies to this part (seat, rim); others (back) are reported only.
  bool gated = true;
  /// Set by the pair pipeline: the other object has this part too and the correspondence
  /// matched the two (correspond.h, CorrespondPart).
  bool matched = false;
};

/// The triangles of `surface` (a cleaned surface or a map's inner surface made from `raw`)
/// that stand for `region` of `raw`: their centroid's closest raw point lies on the region,
/// within `max_distance_m`, and they face the way that raw triangle does (within 60°).
std::vector<std::int32_t> region_on_surface(const geo::TriMesh& raw, const ObjectRegion& region,
                                            const geo::TriMesh& surface, double max_distance_m);

/// `raw` with every triangle longer than `max_edge_m` split uniformly into k² triangles (k the
/// smallest with edges under it; a soup: T-junctions are left, which closest points, samples and
/// winding numbers do not mind). Contact parts are found on this, so that a low-poly seat whose
/// two triangles run under the back cushion can be split where the cushion covers it (AWS
/// SofaB: 654 triangles). The pair pipeline keeps it as the object's raw surface for the parts.
geo::TriMesh refined_for_regions(const geo::TriMesh& raw, double max_edge_m = 0.03);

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
/// surface). With `inner_part` (triangles of `inner`: the image of the source's same part, a
/// map's I1 and I2 sharing their triangles), the two are compared with each other both ways —
/// does the source's seat land on this seat and cover it? — else raw points of the region →
/// `inner`, and `inner` points whose closest raw point lies in the region within 10 cm → raw.
/// `samples` points each way.
RegionFidelity region_fidelity(const geo::TriMesh& raw, const ObjectRegion& region,
                               const geo::TriMesh& inner,
                               const std::vector<std::int32_t>* inner_part = nullptr,
                               int samples = 3000);

}  // namespace hoi::pre
