#pragma once
/// \file
/// The first half of mesh cleanup (Kim et al. 2016, Sec. 3.1.2): a raw mesh — holes, many
/// parts, duplicate and flipped faces, open sheets — becomes one closed genus-0 surface that
/// hugs it, changing topology only where it must change.
///
/// 1. The solid S on a voxel grid: the grid points inside the raw mesh by the generalized
///    winding number, together with every point within a thin band of a triangle (so an open
///    sheet — a seat shell, a panel — has volume to keep). A signed value φ per point is the
///    distance to the band-offset surface (negative in S); enclosed cavities are filled.
/// 2. Topology-controlled growth (the region growing of Han, Xu & Prince 2002, "Topology
///    correction in brain cortex segmentation using a morphological approach"): a region
///    grows from the deepest point of S's largest part in order of φ (deepest first), taking
///    a point only when it is simple in the grid's Kuhn triangulation (kuhn_topology.h), so
///    the region stays a topological ball. A loop of S is closed last where it is thinnest —
///    there it is cut (its pass, in watershed terms). The growth may also take points
///    outside S up to `fill_max_voxels` from it: where that lets a loop close over a narrow
///    gap, the gap is filled instead of the loop being cut, and parts of the object within
///    twice that distance are bridged; a peel then removes every point outside S whose
///    removal keeps the topology (outermost first), so only the needed membranes and
///    bridges stay.
/// 3. The region's boundary by marching tetrahedra on the same triangulation — a closed
///    genus-0 manifold by construction — at the band offset, within about a voxel of the raw
///    surface everywhere but at the cuts and fills, which are reported with their area and
///    place.
///
/// Decimation and the shrink back onto the raw mesh follow in clean.h (clean_mesh).

#include <vector>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/progress.h"

namespace hoi::pre {

struct Genus0Options {
  /// Voxel edge, metres: the largest used. Smaller objects get finer voxels (see
  /// min_cells), larger ones coarser (max_cells).
  double voxel_m = 0.01;
  /// At least this many voxels along the longest side of the bounding box.
  int min_cells = 48;
  /// At most this many voxels along the longest side (bounds time and memory; 1 cm voxels
  /// up to a 3.2 m sofa).
  int max_cells = 320;
  /// When positive: exactly this many voxels along the longest side (voxel_m, min_cells and
  /// max_cells are then ignored).
  int cells = 0;
  /// Half-thickness given to every triangle, voxels: open sheets become solids this thick.
  double band_voxels = 1.0;
  /// How far outside the solid a fill or bridge may reach, voxels: gaps up to about twice
  /// this wide can be filled instead of a loop being cut.
  double fill_max_voxels = 2.0;
  /// Optional: called from the calling thread per slab of the distance grid and per stage.
  ProgressFn progress{};

  Status validate() const;
};

/// A place where the surface departs from the raw object to make it genus 0.
struct TopologySite {
  enum class Kind {
    kCut,      ///< part of the solid left out: a loop cut where it is thinnest
    kFill,     ///< space outside the solid taken in: a membrane over a gap, or a bridge
    kDropped,  ///< a part of the object the region never reached (farther than any bridge)
  };
  Kind kind = Kind::kCut;
  Vec3 center_m = Vec3::Zero();  ///< centroid of the site's voxels, in the mesh's frame
  double area_m2 = 0.0;          ///< voxels × voxel² (cuts and fills are a voxel thick)
  int voxels = 0;
};

const char* to_string(TopologySite::Kind kind);

struct Genus0Summary {
  double voxel_m = 0.0;
  Eigen::Vector3i cells = Eigen::Vector3i::Zero();
  int solid_voxels = 0;   ///< grid points in S (cavities filled)
  int region_voxels = 0;  ///< grid points inside the final surface
  int cut_voxels = 0;
  int filled_voxels = 0;
  int dropped_voxels = 0;
  double cut_area_m2 = 0.0;
  double filled_area_m2 = 0.0;
  int dropped_parts = 0;
  /// Every cut, fill and dropped part, largest first (at most 64).
  std::vector<TopologySite> sites;
  int euler_characteristic = 0;
  double grid_s = 0.0;     ///< distances and inside/outside on the grid
  double grow_s = 0.0;     ///< growth and peel
  double extract_s = 0.0;  ///< marching tetrahedra and checks
};

/// A closed genus-0 surface hugging `raw` (metres; any triangle soup with finite
/// coordinates), outward oriented, at about `band_voxels` outside the raw surface except at
/// the reported sites. Fails on an empty or degenerate mesh.
Result<geo::TriMesh> genus0_surface(const geo::TriMesh& raw, const Genus0Options& options = {},
                                    Genus0Summary* summary = nullptr);

/// Connected components of a triangle mesh (by shared vertices): a component index per
/// triangle, and the count.
int triangle_components(const geo::TriMesh& mesh, std::vector<int>* component_of_triangle);

}  // namespace hoi::pre
