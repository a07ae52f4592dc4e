#include "preprocess/revolution_warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/assets/glass_template.h"
#include "core/geometry/self_intersection.h"
#include "preprocess/build_map.h"
#include "preprocess/correspond.h"

namespace hoi::pre {
namespace {

geo::TriMesh glass(const assets::GlassParams& p, const Vec3& shift = Vec3::Zero()) {
  geo::TriMesh m = assets::make_glass(p).value();
  for (Vec3& v : m.positions) v += shift;
  return m;
}

// A wide, straight cup and a tall glass that narrows to a thin foot: the bounding-box
// alignment maps the cup's wall onto a cylinder, far from the glass's lower half.
const assets::GlassParams kCup{.height_m = 0.10,
                               .bottom_radius_m = 0.045,
                               .top_radius_m = 0.045,
                               .wall_thickness_m = 0.005,
                               .base_thickness_m = 0.012};
const assets::GlassParams kTall{.height_m = 0.20,
                                .bottom_radius_m = 0.014,
                                .top_radius_m = 0.05,
                                .wall_thickness_m = 0.004,
                                .base_thickness_m = 0.03};

double outer_radius(const assets::GlassParams& p, double t) {
  return p.bottom_radius_m + t * (p.top_radius_m - p.bottom_radius_m);
}

TEST(RevolutionProfile, RecoversAxisHeightAndOuterRadius) {
  const Vec3 shift(0.013, 0.0, -0.021);
  RevolutionWarpOptions o;
  o.smoothing_passes = 0;
  auto p = fit_revolution_profile(glass(kTall, shift), o);
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_NEAR(p->axis_x, shift.x(), 1e-4);
  EXPECT_NEAR(p->axis_z, shift.z(), 1e-4);
  EXPECT_NEAR(p->y_min, 0.0, 1e-12);
  EXPECT_NEAR(p->y_max, kTall.height_m, 1e-12);
  // The template's 24-gon has its corners on the circle: the largest radius per sector lies
  // between cos(pi / 24) R and R.
  for (double t : {0.2, 0.5, 0.8}) {
    const double r = outer_radius(kTall, t);
    EXPECT_LT(p->at(t), r * 1.0001) << t;
    EXPECT_GT(p->at(t), r * std::cos(std::numbers::pi / 24) * 0.999) << t;
  }
}

TEST(RevolutionProfile, RefusesWhatItCannotFit) {
  EXPECT_FALSE(fit_revolution_profile(geo::TriMesh{}).ok());
  geo::TriMesh flat;
  flat.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)};
  flat.triangles = {{0, 1, 2}};
  const auto r = fit_revolution_profile(flat);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("1 mm"), std::string::npos) << r.status().message();
  RevolutionWarpOptions bad;
  bad.height_bins = 2;
  EXPECT_FALSE(fit_revolution_profile(glass(kCup), bad).ok());
}

TEST(RevolutionWarp, TakesTheCupsOuterWallOntoTheGlassesProfile) {
  RevolutionWarpOptions o;
  o.smoothing_passes = 0;
  const geo::TriMesh cup = glass(kCup), tall = glass(kTall, Vec3(0.004, 0.0, 0.002));
  auto w = RevolutionWarp::fit(cup, tall, o);
  ASSERT_TRUE(w.ok()) << w.status().to_string();
  // Points on the cup's outer wall at height fraction t land at the tall glass's height
  // fraction t, on its outer radius there (up to the 24-gon's sector sampling).
  for (double t : {0.25, 0.5, 0.75}) {
    for (double a : {0.1, 1.7, 4.0}) {
      const double r = outer_radius(kCup, t) * std::cos(std::numbers::pi / 48);
      const Vec3 q = (*w)(Vec3(r * std::cos(a), t * kCup.height_m, r * std::sin(a)));
      EXPECT_NEAR(q.y(), t * kTall.height_m, 1e-12);
      const double rq = std::hypot(q.x() - 0.004, q.z() - 0.002);
      EXPECT_NEAR(rq, outer_radius(kTall, t) * std::cos(std::numbers::pi / 48),
                  0.03 * outer_radius(kTall, t))
          << t << " " << a;
      // The angle about the axis is kept.
      EXPECT_NEAR(std::atan2(q.z() - 0.002, q.x() - 0.004), std::atan2(std::sin(a), std::cos(a)),
                  1e-9);
    }
  }
}

TEST(RevolutionWarp, IsTheIdentityOutsideItsSupportAndKeepsOrientationInside) {
  auto w = RevolutionWarp::fit(glass(kCup), glass(kTall, Vec3(0.004, 0.0, 0.002)));
  ASSERT_TRUE(w.ok());
  const double rs = w->support_radius();
  EXPECT_EQ((*w)(Vec3(rs * 1.01, 0.05, 0.0)), Vec3(rs * 1.01, 0.05, 0.0));
  EXPECT_EQ((*w)(Vec3(0.0, kCup.height_m + w->margin_above() + 1e-6, 0.0)),
            Vec3(0.0, kCup.height_m + w->margin_above() + 1e-6, 0.0));
  EXPECT_EQ((*w)(Vec3(0.01, -w->margin_below() - 1e-6, 0.0)),
            Vec3(0.01, -w->margin_below() - 1e-6, 0.0));
  // det of the Jacobian (central differences) is positive everywhere in the support; a
  // property test over random points, axis and region boundaries included by chance.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ur(-1.05 * rs, 1.05 * rs);
  std::uniform_real_distribution<double> uy(-w->margin_below() * 1.1,
                                            kCup.height_m + w->margin_above() * 1.1);
  const double h = 1e-6;
  double min_det = 1e300;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p(ur(rng), uy(rng), ur(rng));
    Mat3 j;
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e[c] = h;
      j.col(c) = ((*w)(p + e) - (*w)(p - e)) / (2 * h);
    }
    min_det = std::min(min_det, j.determinant());
  }
  EXPECT_GT(min_det, 0.0);
}

// The correspondence with truth: both glasses come from one template, so vertex i of the
// cup corresponds to vertex i of the tall glass.
double mean_error_to_truth(const geo::TriMesh& deformed, const geo::TriMesh& truth) {
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.positions.size(); ++i)
    sum += (deformed.positions[i] - truth.positions[i]).norm();
  return sum / static_cast<double>(truth.positions.size());
}

TEST(RevolutionWarp, AlignmentBeatsTheBoundingBoxOnACupToATaperedGlass) {
  const geo::TriMesh cup = glass(kCup), tall = glass(kTall);
  CorrespondOptions bbox;
  CorrespondOptions revolution;
  revolution.alignment = CorrespondOptions::Alignment::kRevolution;
  // Straight profiles need little smoothing (the default's 500 passes bend them at the ends,
  // held by repetition: 3.8 mm from the truth instead of 1.0; checked below too).
  revolution.revolution.smoothing_passes = 20;
  CorrespondSummary sb, sr;
  auto db = correspond(cup, tall, {}, bbox, &sb);
  auto dr = correspond(cup, tall, {}, revolution, &sr);
  ASSERT_TRUE(db.ok() && dr.ok()) << db.status().to_string() << dr.status().to_string();
  const double eb = mean_error_to_truth(*db, tall), er = mean_error_to_truth(*dr, tall);
  std::printf(
      "cup -> tapered glass, mean distance to the true correspondence: bbox %.4f m, revolution "
      "%.4f m; "
      "residual %.4f vs %.4f m\n",
      eb, er, sb.mean_residual_m, sr.mean_residual_m);
  ASSERT_TRUE(sr.revolution.has_value());
  EXPECT_EQ(sr.revolution_crossing_pairs, 0);
  EXPECT_EQ(sr.flipped_triangles, 0);
  EXPECT_LT(er, 0.02 * kTall.height_m);  // the bound: 2% of the object's size
  EXPECT_LT(er, 0.5 * eb);
  EXPECT_TRUE(geo::find_self_intersections(*dr, {.max_reported = 1}).empty());
  // The alignment alone (no non-rigid stage) is already close: the warp does the work.
  CorrespondOptions warp_only = revolution;
  warp_only.nonrigid = false;
  CorrespondSummary sw;
  auto dw = correspond(cup, tall, {}, warp_only, &sw);
  ASSERT_TRUE(dw.ok());
  EXPECT_EQ(sw.solves, 0);
  EXPECT_LT(mean_error_to_truth(*dw, tall), 0.03 * kTall.height_m);
  CorrespondOptions defaults;
  defaults.alignment = CorrespondOptions::Alignment::kRevolution;
  auto dd = correspond(cup, tall, {}, defaults);
  ASSERT_TRUE(dd.ok());
  EXPECT_LT(mean_error_to_truth(*dd, tall), 0.5 * eb);
  // Revolution with floor mode is refused.
  revolution.floor = true;
  EXPECT_FALSE(correspond(cup, tall, {}, revolution).ok());
}

TEST(RevolutionWarp, StartsTheInteriorMapAndKeepsTheBoundaryExact) {
  const geo::TriMesh cup = glass(kCup), tall = glass(kTall);
  // Light smoothing: these profiles are straight lines, which heavy smoothing bends at the
  // ends (held by repetition), and the point here is the interior from a close warp.
  RevolutionWarpOptions o;
  o.smoothing_passes = 20;
  auto w = RevolutionWarp::fit(cup, tall, o);
  ASSERT_TRUE(w.ok());
  BuildMapOptions plain;
  plain.untangle_enabled = false;
  BuildMapOptions warped = plain;
  warped.initial_warp = w->function();
  auto a = build_map(cup, tall, plain);
  auto b = build_map(cup, tall, warped);
  ASSERT_TRUE(a.ok() && b.ok()) << a.status().to_string() << b.status().to_string();
  std::printf(
      "cup -> tapered glass, harmonic map inverted tets: from the identity %u, from the warp %u\n",
      a->stats.inverted_tets_before, b->stats.inverted_tets_before);
  EXPECT_LT(10 * b->stats.inverted_tets_before, a->stats.inverted_tets_before);
  // f(I1) = I2 and f(E) = E exactly.
  for (std::size_t v = 0; v < b->vertex_flags.size(); ++v) {
    if (b->vertex_flags[v] & map::kVertexOuter) {
      EXPECT_EQ(b->target_positions[v], b->source_positions[v]);
    }
  }
  for (std::size_t v = 0; v < tall.positions.size(); ++v)
    EXPECT_EQ(b->target_positions[v], tall.positions[v]);
  // And the fold-free stage finishes the job.
  warped.untangle_enabled = true;
  auto c = build_map(cup, tall, warped);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->stats.inverted_tets_after, 0u);
  // A warp that moves E too still gives f(E) = E and f(I1) = I2 exactly: the solve adds the
  // displacement the warp leaves.
  BuildMapOptions moving = plain;
  moving.initial_warp = [](const Vec3& p) { return Vec3(p + Vec3(0.0, 0.01, 0.0)); };
  auto d = build_map(cup, tall, moving);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  for (std::size_t v = 0; v < d->vertex_flags.size(); ++v) {
    if (d->vertex_flags[v] & map::kVertexOuter) {
      EXPECT_EQ(d->target_positions[v], d->source_positions[v]);
    }
  }
  for (std::size_t v = 0; v < tall.positions.size(); ++v)
    EXPECT_EQ(d->target_positions[v], tall.positions[v]);
}

}  // namespace
}  // namespace hoi::pre
