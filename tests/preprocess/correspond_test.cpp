#include "preprocess/correspond.h"

#include <gtest/gtest.h>

#include "core/geometry/closest_point.h"
#include "preprocess/clean.h"
#include "preprocess/object_regions.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

// Two template chairs of different parameters and resolutions: the source has resolution 2,
// the target resolution 3 (another connectivity). The truth for source vertex i is vertex i
// of the target-parameter chair at resolution 2.
TEST(Correspond, TemplateChairsAgainstKnownTruth) {
  const assets::ChairParams p2{
      .seat_height_m = 0.40, .seat_width_m = 0.54, .seat_depth_m = 0.46, .back_angle_rad = 0.25};
  const geo::TriMesh source = assets::make_chair({}, {.armrests = false, .resolution = 2}).value();
  const geo::TriMesh target = assets::make_chair(p2, {.armrests = false, .resolution = 3}).value();
  const geo::TriMesh truth = assets::make_chair(p2, {.armrests = false, .resolution = 2}).value();
  CorrespondSummary s;
  auto out = correspond(source, target, {}, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  double err = 0;
  for (std::size_t i = 0; i < truth.positions.size(); ++i)
    err += (out->positions[i] - truth.positions[i]).norm();
  err /= static_cast<double>(truth.positions.size());
  const double size = geo::bounding_box(target).diagonal().norm();
  std::printf(
      "NICP: mean error to truth %.4f m (%.2f%% of size), residual %.4f / back %.4f m, %d solves, "
      "%.2f s%s\n",
      err, 100 * err / size, s.mean_residual_m, s.mean_back_residual_m, s.solves, s.seconds,
      s.stopped_by_flip ? ", stopped by a flip" : "");
  EXPECT_LT(err, 0.02 * size);
  EXPECT_EQ(s.flipped_triangles, 0);
  EXPECT_EQ(out->triangles, source.triangles);
}

// The target stands turned by 25° about +Y and moved: the bounding boxes no longer align the
// two, four landmarks do (a similarity transform), and NICP finishes the job.
TEST(Correspond, LandmarksAlignATurnedTarget) {
  const assets::ChairParams p2{.seat_height_m = 0.42, .back_angle_rad = 0.2};
  const geo::TriMesh source = assets::make_chair({}, {.armrests = false, .resolution = 2}).value();
  const Mat3 turn = Eigen::AngleAxisd(25.0 * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
  const Vec3 shift(0.3, 0.0, -0.2);
  const geo::TriMesh target = test::transformed(
      assets::make_chair(p2, {.armrests = false, .resolution = 3}).value(), turn, shift);
  const geo::TriMesh truth = test::transformed(
      assets::make_chair(p2, {.armrests = false, .resolution = 2}).value(), turn, shift);
  std::vector<Landmark> landmarks;
  for (std::size_t i : {std::size_t{0}, source.positions.size() / 3, source.positions.size() / 2,
                        source.positions.size() - 1}) {
    landmarks.push_back({"v" + std::to_string(i), source.positions[i], truth.positions[i]});
  }
  CorrespondSummary s;
  auto out = correspond(source, target, landmarks, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  double err = 0;
  for (std::size_t i = 0; i < truth.positions.size(); ++i)
    err += (out->positions[i] - truth.positions[i]).norm();
  err /= static_cast<double>(truth.positions.size());
  const double size = geo::bounding_box(target).diagonal().norm();
  std::printf("NICP with landmarks: mean error to truth %.4f m (%.2f%% of size)\n", err,
              100 * err / size);
  EXPECT_LT(err, 0.02 * size);
  EXPECT_EQ(s.flipped_triangles, 0);
}

// The test: two template chairs of different parameters through clean + correspond,
// as `pair` runs them. The cleaned surfaces have their own connectivity, so the truth for a
// cleaned source vertex is found through the template: its closest point on the source
// chair (a triangle and barycentric coordinates) taken to the same place on the target
// chair, which has the same triangulation.
TEST(Correspond, CleanedTemplateChairsCorrespondWithinTwoPercentOfTheTruth) {
  const assets::ChairParams p2{.seat_height_m = 0.42, .seat_width_m = 0.5, .back_angle_rad = 0.2};
  const geo::TriMesh raw1 = assets::make_chair({}, {.resolution = 1}).value();
  const geo::TriMesh raw2 = assets::make_chair(p2, {.resolution = 1}).value();
  ASSERT_EQ(raw1.triangles, raw2.triangles);
  CleanOptions clean;  // as config/pairs/template_chairs.yaml
  clean.surface.cells = 48;
  clean.target_vertices = 1500;
  auto c1 = clean_mesh(raw1, clean);
  auto c2 = clean_mesh(raw2, clean);
  ASSERT_TRUE(c1.ok() && c2.ok()) << c1.status().to_string() << c2.status().to_string();
  CorrespondOptions nicp;
  nicp.floor = true;
  CorrespondSummary s;
  auto out = correspond(*c1, *c2, {}, nicp, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  const geo::TriangleTree tree(raw1);
  double err = 0.0, offset = 0.0;
  for (std::size_t i = 0; i < c1->positions.size(); ++i) {
    const geo::ClosestPoint c = tree.closest(c1->positions[i]);
    const auto& t = raw1.triangles[static_cast<std::size_t>(c.triangle)];
    const Vec3 a = raw1.positions[static_cast<std::size_t>(t[0])],
               b = raw1.positions[static_cast<std::size_t>(t[1])],
               d = raw1.positions[static_cast<std::size_t>(t[2])];
    // Barycentric coordinates of the closest point in its triangle.
    const Vec3 n = (b - a).cross(d - a);
    const double area = n.squaredNorm();
    const double wb = (c.point - a).cross(d - a).dot(n) / area,
                 wd = (b - a).cross(c.point - a).dot(n) / area;
    const Vec3 truth = (1 - wb - wd) * raw2.positions[static_cast<std::size_t>(t[0])] +
                       wb * raw2.positions[static_cast<std::size_t>(t[1])] +
                       wd * raw2.positions[static_cast<std::size_t>(t[2])];
    err += (out->positions[i] - truth).norm();
    offset += c.distance;
  }
  err /= static_cast<double>(c1->positions.size());
  offset /= static_cast<double>(c1->positions.size());
  const double size = geo::bounding_box(raw2).diagonal().norm();
  std::printf(
      "clean + NICP: mean error to truth %.4f m (%.2f%% of size; the cleanup's own offset %.4f m), "
      "residual %.4f m, %d frozen\n",
      err, 100 * err / size, offset, s.mean_residual_m, s.frozen_vertices);
  EXPECT_LT(err, 0.02 * size);
  EXPECT_EQ(s.flipped_triangles, 0);
}

// Floor mode with landmarks: the per-axis fit about the floor is exact for landmarks made by
// such a map, keeps y = 0 on the floor, and an axis the landmarks do not span takes the mean
// of the other scales.
TEST(Correspond, FloorLandmarksFitPerAxisScalesExactly) {
  const geo::TriMesh box = test::subdivided_box(Vec3(-0.2, 0, -0.2), Vec3(0.2, 0.9, 0.2), 6);
  // Landmarks at one height h = 0.45: y scales by 0.9 below it and shifts by -0.045 above.
  auto map = [](const Vec3& p) {
    return Vec3(1.2 * p.x() + 0.03, p.y() <= 0.45 ? 0.9 * p.y() : p.y() - 0.045,
                1.1 * p.z() - 0.02);
  };
  std::vector<Landmark> marks;
  for (const Vec3& p :
       {Vec3(0, 0.45, 0), Vec3(0.2, 0.45, 0.05), Vec3(-0.2, 0.45, -0.1), Vec3(0, 0.45, 0.2)}) {
    marks.push_back({"m", p, map(p)});
  }
  const geo::TriMesh out = initial_alignment(box, box, marks, /*floor=*/true);
  for (std::size_t i = 0; i < box.positions.size(); ++i) {
    EXPECT_LT((out.positions[i] - map(box.positions[i])).norm(), 1e-12);
  }
  EXPECT_TRUE(aligns_by_landmarks(2, true));
  EXPECT_FALSE(aligns_by_landmarks(2, false));
  // Two landmarks along z only: x takes the mean of the y and z scales.
  std::vector<Landmark> two = {{"a", Vec3(0, 0.45, -0.1), map(Vec3(0, 0.45, -0.1))},
                               {"b", Vec3(0, 0.45, 0.1), map(Vec3(0, 0.45, 0.1))}};
  const geo::TriMesh z_only = initial_alignment(box, box, two, true);
  const Vec3 p = box.positions.front(), q = z_only.positions.front();
  EXPECT_NEAR(q.y(), p.y() <= 0.45 ? 0.9 * p.y() : p.y() - 0.045, 1e-12);
  EXPECT_NEAR(q.x(), p.x() + 0.03, 1e-12);  // scale 1.0 = (0.9 + 1.1) / 2
  EXPECT_NEAR(q.z(), 1.1 * p.z() - 0.02, 1e-12);
}

namespace {
struct SeatPair {
  geo::TriMesh raw1, raw2, clean1, clean2;
  std::vector<ObjectRegion> regions1, regions2;
};

SeatPair seat_pair(const assets::ChairParams& p1, const assets::ChairParams& p2,
                   bool stool_target = false) {
  SeatPair s;
  s.raw1 = assets::make_chair(p1, {.resolution = 2}).value();
  if (stool_target) {
    // A backless stool: a seat slab on four legs, a soup of boxes.
    const double h = p2.seat_height_m, w = 0.5 * p2.seat_width_m, d = 0.5 * p2.seat_depth_m;
    s.raw2 = test::subdivided_box(Vec3(-w, h - 0.05, -d), Vec3(w, h, d), 6);
    for (double x : {-w, w - 0.04}) {
      for (double z : {-d, d - 0.04})
        s.raw2 =
            test::merged(s.raw2, test::box_mesh(Vec3(x, 0, z), Vec3(x + 0.04, h - 0.05, z + 0.04)));
    }
  } else {
    s.raw2 = assets::make_chair(p2, {.resolution = 2}).value();
  }
  CleanOptions clean;
  clean.surface.cells = 64;
  clean.target_vertices = 2500;
  s.clean1 = clean_mesh(s.raw1, clean).value();
  s.clean2 = clean_mesh(s.raw2, clean).value();
  s.regions1 = find_regions(s.raw1, ObjectKind::kSeat).value();
  s.regions2 = find_regions(s.raw2, ObjectKind::kSeat).value();
  return s;
}

// The seat's image on O1'' against the raw target seat (p95 of both ways, metres).
double seat_image_p95(const SeatPair& s, const geo::TriMesh& deformed) {
  const std::vector<std::int32_t> image = region_on_surface(s.raw1, s.regions1[0], s.clean1, 0.02);
  return region_fidelity(s.raw2, s.regions2[0], deformed, &image).p95_m();
}

std::vector<CorrespondPart> parts_of(const SeatPair& s) {
  std::vector<CorrespondPart> parts;
  for (const ObjectRegion& a : s.regions1) {
    CorrespondPart part{.name = a.name,
                        .source_triangles = region_on_surface(s.raw1, a, s.clean1, 0.02)};
    for (const ObjectRegion& b : s.regions2) {
      if (b.name == a.name) part.target_triangles = region_on_surface(s.raw2, b, s.clean2, 0.02);
    }
    parts.push_back(std::move(part));
  }
  return parts;
}

std::vector<Landmark> seat_marks(const SeatPair& s) {
  std::vector<Landmark> marks;
  for (const auto& [name, p] : s.regions1[0].points) {
    for (const auto& [other, q] : s.regions2[0].points) {
      if (name == other) marks.push_back({name, p, q});
    }
  }
  return marks;
}
}  // namespace

// Seat onto seat: a chair with a high seat and a short back onto one with a low seat and a
// tall back, whose bounding boxes put the source seat 10 cm above the target's. Matched by
// parts (and aligned by the seat landmarks), the seat's image lands on the target seat.
TEST(Correspond, SeatPartLandsOnTheTargetSeatWhereBoundingBoxesMislead) {
  const SeatPair s =
      seat_pair({.seat_height_m = 0.47, .back_height_m = 0.35},
                {.seat_height_m = 0.38, .seat_width_m = 0.52, .back_height_m = 0.62});
  CorrespondOptions nicp;
  nicp.floor = true;
  auto plain = correspond(s.clean1, s.clean2, {}, nicp);
  ASSERT_TRUE(plain.ok()) << plain.status().to_string();
  nicp.parts = parts_of(s);
  ASSERT_EQ(nicp.parts.size(), 2u);  // seat and back, both matched
  CorrespondSummary summary;
  auto by_parts = correspond(s.clean1, s.clean2, seat_marks(s), nicp, &summary);
  ASSERT_TRUE(by_parts.ok()) << by_parts.status().to_string();
  const double before = seat_image_p95(s, *plain), after = seat_image_p95(s, *by_parts);
  std::printf(
      "seat image p95 to the raw target seat: bounding boxes + NICP %.4f m, seat parts %.4f m\n",
      before, after);
  EXPECT_GT(before, 0.02);
  EXPECT_LT(after, 0.01);
  ASSERT_EQ(summary.parts.size(), 2u);
  EXPECT_EQ(summary.parts[0].name, "seat");
  EXPECT_GT(summary.parts[0].target_triangles, 0);
  EXPECT_LT(summary.parts[0].back_residual_m, 0.005);
  EXPECT_FALSE(summary.rigid_ran);  // the landmarks aligned it
  EXPECT_EQ(summary.flipped_triangles, 0);
}

// A chair onto a backless stool: the back has no counterpart, gets no match and cannot pull
// the seat, which still lands on the stool's seat.
TEST(Correspond, PartWithoutCounterpartFollowsAndLeavesTheSeatAlone) {
  const SeatPair s = seat_pair({.seat_height_m = 0.45},
                               {.seat_height_m = 0.62, .seat_width_m = 0.36, .seat_depth_m = 0.36},
                               /*stool_target=*/true);
  ASSERT_EQ(s.regions2.size(), 1u);  // no back on the stool
  CorrespondOptions nicp;
  nicp.floor = true;
  nicp.parts = parts_of(s);
  ASSERT_EQ(nicp.parts.size(), 2u);
  EXPECT_TRUE(nicp.parts[1].target_triangles.empty());
  auto out = correspond(s.clean1, s.clean2, seat_marks(s), nicp);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  const double p95 = seat_image_p95(s, *out);
  std::printf("chair onto stool: seat image p95 %.4f m\n", p95);
  EXPECT_LT(p95, 0.01);
  // The back stays above the seat (it followed the seat up), not pulled down onto it.
  double back_min_y = 1e9;
  for (std::int32_t f : nicp.parts[1].source_triangles) {
    for (std::int32_t v : s.clean1.triangles[static_cast<std::size_t>(f)])
      back_min_y = std::min(back_min_y, out->positions[static_cast<std::size_t>(v)].y());
  }
  EXPECT_GT(back_min_y, 0.62 + 0.03);
}

TEST(Correspond, BadPartsAreRefused) {
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  CorrespondOptions nicp;
  nicp.parts = {{.name = "seat", .source_triangles = {99}, .target_triangles = {}}};
  auto r = correspond(box, box, {}, nicp);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("seat: source triangle out of range"), std::string::npos)
      << r.status().to_string();
  nicp.parts = {{.name = "seat", .source_triangles = {0}, .target_triangles = {0}, .weight = 0}};
  EXPECT_FALSE(correspond(box, box, {}, nicp).ok());
}

TEST(Correspond, BadInput) {
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  geo::TriMesh open = box;
  open.triangles.pop_back();
  EXPECT_FALSE(correspond(open, box, {}).ok());
  EXPECT_FALSE(correspond(box, geo::TriMesh{}, {}).ok());
  EXPECT_FALSE(correspond(box, box, {}, {.stiffness = {}}).ok());
}

}  // namespace
}  // namespace hoi::pre
