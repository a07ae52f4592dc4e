#include "preprocess/correspond.h"

#include <gtest/gtest.h>

#include "core/geometry/closest_point.h"
#include "preprocess/clean.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

// Two template chairs of different parameters and resolutions: the source has resolution 2,
// the target resolution 3 (another connectivity). The truth for source vertex i is vertex i
// of the target-parameter chair at resolution 2.
TEST(Correspond, TemplateChairsAgainstKnownTruth) {
  const assets::ChairParams p2{.seat_height_m = 0.40, .seat_width_m = 0.54, .seat_depth_m = 0.46, .back_angle_rad = 0.25};
  const geo::TriMesh source = assets::make_chair({}, {.armrests = false, .resolution = 2}).value();
  const geo::TriMesh target = assets::make_chair(p2, {.armrests = false, .resolution = 3}).value();
  const geo::TriMesh truth = assets::make_chair(p2, {.armrests = false, .resolution = 2}).value();
  CorrespondSummary s;
  auto out = correspond(source, target, {}, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  double err = 0;
  for (std::size_t i = 0; i < truth.positions.size(); ++i) err += (out->positions[i] - truth.positions[i]).norm();
  err /= static_cast<double>(truth.positions.size());
  const double size = geo::bounding_box(target).diagonal().norm();
  std::printf("NICP: mean error to truth %.4f m (%.2f%% of size), residual %.4f / back %.4f m, %d solves, %.2f s%s\n",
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
  const geo::TriMesh target = test::transformed(assets::make_chair(p2, {.armrests = false, .resolution = 3}).value(), turn, shift);
  const geo::TriMesh truth = test::transformed(assets::make_chair(p2, {.armrests = false, .resolution = 2}).value(), turn, shift);
  std::vector<Landmark> landmarks;
  for (std::size_t i : {std::size_t{0}, source.positions.size() / 3, source.positions.size() / 2, source.positions.size() - 1}) {
    landmarks.push_back({"v" + std::to_string(i), source.positions[i], truth.positions[i]});
  }
  CorrespondSummary s;
  auto out = correspond(source, target, landmarks, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  double err = 0;
  for (std::size_t i = 0; i < truth.positions.size(); ++i) err += (out->positions[i] - truth.positions[i]).norm();
  err /= static_cast<double>(truth.positions.size());
  const double size = geo::bounding_box(target).diagonal().norm();
  std::printf("NICP with landmarks: mean error to truth %.4f m (%.2f%% of size)\n", err, 100 * err / size);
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
    const Vec3 a = raw1.positions[static_cast<std::size_t>(t[0])], b = raw1.positions[static_cast<std::size_t>(t[1])],
               d = raw1.positions[static_cast<std::size_t>(t[2])];
    // Barycentric coordinates of the closest point in its triangle.
    const Vec3 n = (b - a).cross(d - a);
    const double area = n.squaredNorm();
    const double wb = (c.point - a).cross(d - a).dot(n) / area, wd = (b - a).cross(c.point - a).dot(n) / area;
    const Vec3 truth = (1 - wb - wd) * raw2.positions[static_cast<std::size_t>(t[0])] +
                       wb * raw2.positions[static_cast<std::size_t>(t[1])] + wd * raw2.positions[static_cast<std::size_t>(t[2])];
    err += (out->positions[i] - truth).norm();
    offset += c.distance;
  }
  err /= static_cast<double>(c1->positions.size());
  offset /= static_cast<double>(c1->positions.size());
  const double size = geo::bounding_box(raw2).diagonal().norm();
  std::printf("clean + NICP: mean error to truth %.4f m (%.2f%% of size; the cleanup's own offset %.4f m), "
              "residual %.4f m, %d frozen\n", err, 100 * err / size, offset, s.mean_residual_m, s.frozen_vertices);
  EXPECT_LT(err, 0.02 * size);
  EXPECT_EQ(s.flipped_triangles, 0);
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
