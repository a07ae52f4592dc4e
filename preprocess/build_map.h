#pragma once
/// \file
/// The offline spatial-map pipeline for two inner surfaces that share one connectivity:
/// interaction space (TetGen) → harmonic interior map → fold-free stage → MapData.

#include <functional>
#include <string>

#include "core/map/map_data.h"
#include "preprocess/distance_field.h"
#include "preprocess/interaction_space.h"
#include "preprocess/untangle.h"

namespace hoi::pre {

struct BuildMapOptions {
  InteractionSpaceOptions space;
  bool untangle_enabled = true;
  /// Split an edge of every M1 tet whose four vertices are fixed (on I or E), so that no tet
  /// is wholly fixed (split_fixed_edges).
  bool split_fixed_edges = true;
  /// Let the fold-free stage move I2's vertices where I2 admits no fold-free map
  /// (UntangleOptions::slack_weight; the report gives how far). Off: I2 is kept exactly and
  /// such a map keeps its inverted tets.
  bool surface_slack = true;
  /// Optional: vertices of I (by their I1 position) on a contact part (the seat), where I2 is
  /// the surface the avatar touches: their slack springs are contact_slack_factor times
  /// stiffer, so the fold-free stage gives way there by millimetres, elsewhere by
  /// centimetres. Measured on AWS ChairA -> ChairD: with the same springs everywhere, slack
  /// took the seat's image from 0.6 to 1.2 cm (p95) off the raw seat, 100 times stiffer to
  /// 1.2 cm (the seat's triangles are large, so its springs weak), 1000 times to 0.8 cm; held
  /// exactly, 2 tets stayed inverted.
  std::function<bool(const Vec3&)> on_contact{};
  double contact_slack_factor = 1000.0;
  UntangleOptions untangle;
  /// Optional: a space warp that already takes I1 near I2, best the identity on E (the
  /// correspondence's revolution alignment, revolution_warp.h; any warp gives the same
  /// boundary values, since the solve adds what the warp leaves). The harmonic solve then
  /// extends only the remaining displacement I2 - warp(I1) into the volume and adds the warp,
  /// instead of extending the whole deformation: the interior starts one-to-one wherever the
  /// warp is (a mug's surroundings squeezed around a wine glass's stem fold otherwise).
  std::function<Vec3(const Vec3&)> initial_warp;
  /// Signed distance fields of the raw objects in the map (MapData::source_field,
  /// target_field): of `raw_source` / `raw_target` when given (the objects as imported, before
  /// cleanup), else of the inputs.
  bool distance_fields = true;
  const geo::TriMesh* raw_source = nullptr;
  const geo::TriMesh* raw_target = nullptr;
  DistanceFieldOptions field;
  std::string source_name;  ///< recorded in the file, informational
  std::string target_name;
  /// Optional: TetGen 0–0.3, harmonic solve 0.3–0.4, fold-free stage 0.4–1 (its share of
  /// the untangle time budget).
  ProgressFn progress{};

  Status validate() const;
};

/// Gives every tet of the interaction space's mesh whose four vertices are fixed (on I or E) a
/// free vertex: its longest edge that is neither an edge of I's triangles nor one between two
/// E vertices is split at its midpoint, and every tet around that edge becomes two; repeated
/// until no such tet is left (one whose six edges all lie on I would stay). Midpoints of
/// edges on the floor disk are floor vertices. New vertices and tets are appended (I's
/// vertices stay first); tets stay positively oriented. Returns the number of edges split.
int split_fixed_edges(InteractionSpace* space, bool floor_mode);

/// Builds the map f_M from I1 (`inner_source`) to I2 (`inner_target`); the stats and
/// timings are in the returned MapData's `stats`, the fold-free stage's own summary (with
/// the count of inverted tets no motion can fix) in `untangle_summary` if given.
Result<map::MapData> build_map(const geo::TriMesh& inner_source, const geo::TriMesh& inner_target,
                               const BuildMapOptions& options,
                               UntangleSummary* untangle_summary = nullptr);

}  // namespace hoi::pre
