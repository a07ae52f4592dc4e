#pragma once
/// \file
/// Surface correspondence f_I (Kim et al. 2016, Sec. 3.1.2): correspond() deforms O1' onto O2'
/// so that the deformed O1'' can stand in for O2' with O1's connectivity (I1 = O1', I2 =
/// O1''). In order:
///   1. the initial alignment: from landmarks (three or more), else the bounding boxes
///      (initial_alignment); or the space warp between two solids of revolution
///      (revolution_warp.h);
///   2. after the bounding-box alignment without landmarks, rigid ICP (rigid_icp.h);
///   3. unless CorrespondOptions::nonrigid is off, optimal-step non-rigid ICP (NICP) of
///      Amberg, Romdhani and Vetter (2007): one affine transform X_i per vertex; for a
///      decreasing stiffness α it repeatedly matches every deformed vertex to its closest point
///      on O2' (dropped when farther than a bound or when the normals disagree) and solves the
///      sparse least-squares problem
///          α² Σ_edges ||(X_i − X_j) G||² + Σ_i w_i ||X_i v_i − u_i||² + β² Σ_landmarks ||X_l v_l −
///          u_l||²
///      with G = diag(1, 1, 1, γ).
/// Landmarks (pairs of points such as "seat_center") steer it where the shapes differ a lot.
/// O1'' must be meshable by TetGen: a step that would flip a triangle or make the surface
/// intersect itself freezes the vertices involved and is solved again, else shortened; when
/// no valid step remains the iteration ends and the last valid deformation is returned
/// (CorrespondSummary::stopped_by_flip).

#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"
#include "preprocess/progress.h"
#include "preprocess/revolution_warp.h"
#include "preprocess/rigid_icp.h"

namespace hoi::pre {

/// A named pair of corresponding points, metres, in the two objects' frames.
struct Landmark {
  std::string name;
  Vec3 source = Vec3::Zero();
  Vec3 target = Vec3::Zero();
};

/// A part matched by function (the seat top onto the seat top), from both objects' contact
/// parts (object_regions.h): the triangles of O1' and of O2' that stand for it. NICP matches
/// the source part's vertices only onto the target part, and points spread over the target
/// part pull the closest point of the source part — both ways, so that the seat covers the
/// whole seat, not a corner of it — each with `weight` against the other matches' 1; no vertex
/// outside the source part matches onto the target part. With no target triangles the part
/// has no counterpart (a chair's back over a backless stool): its vertices get no match and
/// follow their neighbours, so nothing of it pulls another part.
struct CorrespondPart {
  std::string name{};
  std::vector<std::int32_t> source_triangles{};  ///< of O1'
  std::vector<std::int32_t> target_triangles{};  ///< of O2'
  double weight = 12.0;
};

struct CorrespondOptions {
  /// How O1' is first brought onto O2': kBoundingBox (landmarks when three or more, else the
  /// bounding boxes, then rigid ICP; see initial_alignment) or kRevolution, the space warp
  /// between two solids of revolution about +Y (revolution_warp.h; for glasses, mugs,
  /// bottles: a mug onto a stemmed glass needs it; best with `nonrigid` off). kRevolution
  /// needs floor mode off.
  enum class Alignment : std::uint8_t { kBoundingBox, kRevolution };
  Alignment alignment = Alignment::kBoundingBox;
  RevolutionWarpOptions revolution{};
  std::vector<double> stiffness = {50.0, 20.0, 10.0, 5.0, 2.0, 1.0};
  int iterations_per_stiffness = 3;
  double landmark_weight = 10.0;
  double gamma = 1.0;
  /// Matches farther than this fraction of O2's bounding-box diagonal are dropped.
  double max_match_distance = 0.1;
  /// Matches whose normals differ by more than this angle are dropped, degrees.
  double max_normal_angle_deg = 60.0;
  /// Match each vertex to the closest point of O2' among the triangles facing its way (within
  /// max_normal_angle_deg), instead of to the closest point, dropped when that one faces
  /// elsewhere.
  bool match_facing = false;
  /// Floor mode: O1'' keeps the floor — vertices of O1' on y = 0 stay on it and none of those
  /// above it goes below it (projected after each step), as build-map's floor cut requires;
  /// vertices below the floor in O1' (cut away by build-map) are left free.
  bool floor = false;
  /// Without landmarks (fewer than three), rigid ICP refines the bounding-box alignment
  /// before the non-rigid stage (rigid_icp.h; yaw and a shift along the floor in floor mode).
  bool rigid_icp = true;
  /// Run NICP after the alignment. Off returns the aligned O1' as O1'' — the setting for the
  /// revolution alignment, after which NICP gains little and slides thin walls against each
  /// other (docs/notes/preprocess-measurements.md).
  bool nonrigid = true;
  RigidIcpOptions rigid{};
  /// Parts matched by function (the pair pipeline fills them from the contact parts; the spec
  /// does not set them).
  std::vector<CorrespondPart> parts{};
  /// Optional: rigid ICP 0–0.1, then once per NICP solve.
  ProgressFn progress{};

  Status validate() const;
};

struct CorrespondSummary {
  double mean_residual_m = 0.0;  ///< O1'' vertices to O2'
  double max_residual_m = 0.0;
  double mean_back_residual_m = 0.0;  ///< O2' vertices to O1''
  double max_back_residual_m = 0.0;
  int flipped_triangles =
      0;  ///< of O1'' against the aligned O1' (rigid motions do not count); 0 by construction
  int solves = 0;
  bool stopped_by_flip = false;  ///< a flip or self-intersection ended the iteration
  int frozen_vertices = 0;       ///< vertices pinned where a step would flip or self-intersect
  int shortened_steps = 0;       ///< steps shortened to avoid a flip or self-intersection
  bool rigid_ran = false;        ///< rigid ICP refined the initial alignment
  RigidIcpSummary rigid;         ///< when rigid_ran
  /// Alignment::kRevolution: the warp that aligned O1' (build-map starts the interior from it).
  std::optional<RevolutionWarp> revolution;
  /// Pairs of O1' triangles the warp made cross (kept; see correspond.cpp). build-map
  /// must then let I2 give way (surface slack) to find a fold-free map.
  int revolution_crossing_pairs = 0;
  /// Per CorrespondPart, in order: its triangles and, after NICP, the mean distance from the
  /// target part's sample points to the source part's image (does the seat cover the seat?).
  struct Part {
    std::string name;
    int source_triangles = 0;
    int target_triangles = 0;
    double back_residual_m = 0.0;
  };
  std::vector<Part> parts;
  double seconds = 0.0;
};

/// True when initial_alignment uses the landmarks (and correspond skips rigid ICP).
bool aligns_by_landmarks(std::size_t landmarks, bool floor);

/// The initial alignment. In floor mode with two or more landmarks: the per-axis scaling and
/// translation that fits them best (least squares; the vertical scale about y = 0 and no
/// vertical shift, so the floor stays the floor — a similarity transform fitted to seat
/// landmarks would tilt, scale or sink the legs through it; an axis the landmarks do not span
/// takes the mean of the other scales), with the vertical scale applied only up to the
/// landmarks' mean height and a shift above it (the seat's height changes, not the space
/// above the seat). Else from three or more landmarks, a similarity
/// transform (Umeyama 1991). Else the per-axis scaling and translation that maps O1's bounding
/// box onto O2's (both objects in their object frames, so axes already agree); with `floor`
/// the vertical scale is about y = 0 (top onto top), so what stands on the floor stays there.
/// correspond follows the bounding-box alignment with rigid ICP unless
/// CorrespondOptions::rigid_icp is off.
geo::TriMesh initial_alignment(const geo::TriMesh& source, const geo::TriMesh& target,
                               const std::vector<Landmark>& landmarks, bool floor = false);

/// Aligns `source` (O1', closed, oriented, manifold) with `target` (O2'; metres, object
/// frames), then, unless options.nonrigid is off, deforms it onto `target` by NICP; returns
/// O1'' (source's connectivity). Fails on invalid options or input, or when the revolution
/// warp cannot be fitted.
Result<geo::TriMesh> correspond(const geo::TriMesh& source, const geo::TriMesh& target,
                                const std::vector<Landmark>& landmarks,
                                const CorrespondOptions& options = {},
                                CorrespondSummary* summary = nullptr);

}  // namespace hoi::pre
