#pragma once
/// \file
/// The fold-free stage: removes inverted tets from the harmonic map while keeping every fixed
/// coordinate, by the untangling method of Garanzha, Kaporin, Kudryavtseva, Protais, Ray and
/// Sokolov, "Foldover-free maps in 50 lines of code" (ACM TOG 2021).
///
/// For each tet, J = D2 · inverse(D1) maps the M1 tet (the reference) onto its image. The
/// energy of the map is Σ_t (1-θ) tr(JᵀJ) / χ(det J, ε)^(2/3) + θ (det² J + 1) / χ(det J, ε)
/// with the regularisation χ(D, ε) = (D + sqrt(ε² + D²)) / 2 > 0. For ε > 0 the energy is
/// finite for inverted tets too, and as ε → 0 its minimisers become fold-free: a shrinking ε
/// pulls every det J above zero. ε follows the paper's rule, ε = sqrt(1e-12 + 0.04 · min(0,
/// min det J)²), so it is large while tets are inverted and vanishes once none are.
///
/// Why this method: it needs no feasible start (the harmonic map is infeasible by definition),
/// keeps boundary conditions exactly (fixed coordinates are simply not variables), and it is
/// smooth, so quasi-Newton (L-BFGS) converges fast. Only vertices near inverted tets move:
/// the optimisation starts in a few rings around them and widens only if that is not enough.

#include <array>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/tet_mesh.h"
#include "preprocess/harmonic_map.h"
#include "preprocess/progress.h"

namespace hoi::pre {

struct UntangleOptions {
  double theta = 0.5;              ///< weight of the volume term (1-θ shape, θ volume)
  int max_outer_iterations = 400;  ///< over all attempts (each ε update is one)
  int max_lbfgs_iterations = 200;  ///< per outer iteration
  /// L-BFGS memory: pairs of vectors of the free coordinates, so 2 × 8 bytes per pair and free
  /// coordinate (64 pairs: about 180 MB on a 60K-vertex region). The fastest setting measured
  /// on real chair pairs (docs/notes/preprocess-measurements.md).
  int lbfgs_history = 64;
  /// An L-BFGS run stops when an iteration lowers the energy by less than this share of it.
  double lbfgs_relative_tolerance = 1e-12;
  int initial_rings = 1;  ///< vertex rings around inverted tets freed at first
  /// Continue after the last inversion is gone until the energy settles (relative change
  /// 1e-4 per outer iteration). Off: the stop at zero inversions already runs with a barrier
  /// (ε ≈ 1e-6 once min det J > 0 in the previous round, or a small ε), and polishing raises
  /// min det J only a little at several times the cost.
  bool polish = false;
  /// Wall-clock budget, seconds. Where no fold-free map exists (an inverted tet whose vertices
  /// are all fixed, without slack), the search otherwise widens to the whole mesh and runs for
  /// minutes.
  double time_limit_s = 40.0;
  /// Return at once when some inverted tet has every coordinate of its four vertices fixed
  /// (on I or E): no fold-free map exists then, and the search would only spend its budget.
  /// Ignored when a slack mask is given (slack can move those vertices).
  bool stop_if_unfixable = false;
  /// Surface slack (used when untangle() is given a slack mask): when the fixed coordinates
  /// admit no fold-free map in `slack_after_s`, the masked ones may move too, each held by a
  /// spring of weight slack_weight / l² (l: the vertex's mean edge length), i.e. moving a
  /// vertex by one edge length costs as much as slack_weight well-shaped tets. 0 disables.
  double slack_weight = 1.0;
  /// Optional, per vertex of the mesh: a factor on slack_weight (a contact part's vertices
  /// get a stiff spring: they give way by millimetres where elsewhere by centimetres).
  std::vector<double> slack_weight_scale{};
  double slack_after_s = 2.0;
  /// Outer iterations per attempt; then the region is made anew around the tets still
  /// inverted (max_outer_iterations caps the total).
  int attempt_outer_iterations = 5;
  /// Optional: called after every outer iteration; the fraction is the share of the time
  /// budget used (the work left is not known in advance), 1 when done.
  ProgressFn progress{};

  Status validate() const;
};

struct UntangleSummary {
  int inverted_before = 0;
  int inverted_after = 0;
  double min_det_before = 0.0;
  double min_det_after = 0.0;
  int outer_iterations = 0;
  int energy_evaluations = 0;
  int free_vertices = 0;  ///< vertices the last attempt could move
  /// Inverted tets (before) whose four vertices are all fully fixed: no motion can fix them.
  int unfixable = 0;
  /// Edges split by build-map before the solve so that no tet is wholly fixed (build_map.h).
  int steiner_splits = 0;
  /// The slack phase ran; how many slack vertices it moved, and how far (metres, mean over
  /// all slack candidates, max).
  bool slack_used = false;
  int slack_candidates = 0;
  int slack_vertices = 0;
  double slack_mean_m = 0.0;
  double slack_max_m = 0.0;
  double seconds = 0.0;
};

/// det J of every tet of `reference` mapped to `positions`.
std::vector<double> jacobian_determinants(const geo::TetMesh& reference,
                                          const std::vector<Vec3>& positions);

/// Untangles `positions` (the image of `reference`'s vertices) in place. Coordinates with
/// fixed[c][v] set never change, except those also set in `slack` (optional), which the
/// slack phase may move (UntangleOptions::slack_weight). Returns the summary;
/// inverted_after == 0 means fold-free.
UntangleSummary untangle(const geo::TetMesh& reference, const FixedMask& fixed,
                         std::vector<Vec3>* positions, const UntangleOptions& options = {},
                         const FixedMask* slack = nullptr);

/// The per-tet energy and its gradient with respect to J (exposed for the gradient test).
double untangle_tet_energy(const Eigen::Matrix3d& j, double eps, double theta,
                           Eigen::Matrix3d* d_energy_d_j);

}  // namespace hoi::pre
