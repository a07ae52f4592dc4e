#pragma once
/// \file
/// A space warp between two objects that are roughly solids of revolution about +Y (glasses,
/// mugs, bottles, vases, round stools): the initial alignment for correspondence where the
/// bounding-box alignment is far off — a mug onto a stemmed wine glass, where the mug's lower
/// wall has to become a 5 mm stem and non-rigid ICP finds no usable match for it (its closest
/// points are on the glass's foot and bowl, with normals 90 degrees off).
///
/// Each object gets an axis (a vertical line, from robust circle fits to horizontal sections)
/// and an outer radius profile R(t) over its normalised height t (the median over angular
/// sectors of the largest section radius, so a mug's handle does not count). The warp takes
/// a point at height y and distance r from the source's axis to
///     height  g(y): [y1min, y1max] linearly onto [y2min, y2max], blended to the identity over
///             a margin below and above (piecewise linear, increasing);
///     radius  f_y(r): [0, R1(t)] linearly onto [0, R2(t)] (optionally a band [R1 - b, R1]
///             under the surface shifted onto [R2 - b, R2] instead, b = wall_band * min(R1, R2),
///             so that a thin wall keeps its thickness), and [R1, Rf] onto [R2, Rf], the
///             identity beyond Rf (piecewise linear, increasing), faded to the identity
///             outside the height range together with g;
/// keeping the angle about the axis, and shifts it by the difference of the two axes. That is
/// region A, r < Rf. In region B, Rf <= r < 2 Rf, the radial map is the identity and the
/// height map and the shift fade out linearly in r; beyond, and beyond the margins, the warp is
/// the identity. In A, r -> f_y(r) increases for each y and y' = g(y) does not depend on r;
/// in B, r' = r and y' increases with y: either way the Jacobian is triangular in cylindrical
/// coordinates with a positive diagonal, so the warp is one-to-one and keeps orientation —
/// up to the axis shift, which fades over region B and perturbs det J by at most about
/// |shift| / Rf; Rf is kept at 3.5 |shift| or more so that this stays below 1/3, the least
/// slope of the height map (a mug's handle moves the axis a few millimetres).
///
/// Where a stemmed glass has a solid stem, the source's cavity is carried into a thin tube
/// inside it (one height map serves every radius); the map stays one-to-one. The warp is
/// one-to-one in space, but a coarse triangle's chord may still cross a sheet next to it
/// where two sheets nearly touch: correspond keeps such pairs (and counts them), and
/// build-map lets I2 give way where they are (a fold-free result is an embedded I2).
///
/// The same warp initialises the interior map (build_map.h: BuildMapOptions::initial_warp):
/// the harmonic solve then only extends the correspondence's residual displacement, not the
/// whole mug-to-glass deformation.

#include <functional>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

struct RevolutionProfile {
  double axis_x = 0.0, axis_z = 0.0;  ///< the vertical axis
  double y_min = 0.0, y_max = 0.0;
  std::vector<double> radius;  ///< outer radius at t = (i + 0.5) / n of the height, metres
  double max_radius = 0.0;     ///< largest distance of any vertex from the axis

  /// R(t), linear between samples, clamped at the ends.
  double at(double t) const;
};

struct RevolutionWarpOptions {
  int height_bins = 64;
  int sectors = 24;
  /// Passes of a [1 2 1] filter over each profile (a Gaussian of sigma sqrt(passes / 2) bins,
  /// the ends held by repetition): where a profile changes fast (a wine glass's bowl into its
  /// stem) the warp would shear a coarse mesh's thin walls. 500 passes at 64 bins (sigma about
  /// 16 bins, a quarter of the height) turn a wine glass into a smooth taper that a mug follows
  /// without folding (the measurements: docs/notes/preprocess-measurements.md).
  int smoothing_passes = 500;
  /// Width of the band under the outer surface that is shifted rather than scaled, as a
  /// fraction of the smaller of the two radii at that height (0: scale all the way out). A
  /// band keeps a thin wall's thickness; it pays only where the walls must keep it.
  double wall_band = 0.0;
  /// Rf = support_factor * the largest radius of either object (vertex distance from its axis).
  double support_factor = 1.5;

  Status validate() const;
};

/// Fits the axis and outer profile of one object (at least 1 mm tall, finite, with
/// sections on at least a quarter of its height bins; else an error naming why).
Result<RevolutionProfile> fit_revolution_profile(const geo::TriMesh& mesh,
                                                 const RevolutionWarpOptions& options = {});

class RevolutionWarp {
 public:
  static Result<RevolutionWarp> fit(const geo::TriMesh& source, const geo::TriMesh& target,
                                    const RevolutionWarpOptions& options = {});
  RevolutionWarp(RevolutionProfile source, RevolutionProfile target,
                 const RevolutionWarpOptions& options);

  Vec3 operator()(const Vec3& p) const;
  /// Outside this distance from the source's axis, or beyond [y_min - margin_below, y_max +
  /// margin_above] of the source, the warp is the identity.
  double support_radius() const { return rh_; }
  double margin_below() const { return margin_below_; }
  double margin_above() const { return margin_above_; }
  const RevolutionProfile& source() const { return source_; }
  const RevolutionProfile& target() const { return target_; }

  /// As a function object for the options that take one.
  std::function<Vec3(const Vec3&)> function() const;

 private:
  double height_map(double y, double* weight) const;

  RevolutionProfile source_, target_;
  RevolutionWarpOptions options_;
  double rf_ = 0.0;  ///< end of region A
  double rh_ = 0.0;  ///< end of region B
  double margin_below_ = 0.0, margin_above_ = 0.0;
};

}  // namespace hoi::pre
