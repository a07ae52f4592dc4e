#include "preprocess/nonrigid_icp.h"

#include <gtest/gtest.h>

#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

// Two template chairs of different parameters and resolutions: the source has resolution 2,
// the target resolution 3 (another connectivity). The truth for source vertex i is vertex i
// of the target-parameter chair at resolution 2.
TEST(NonrigidIcp, TemplateChairsAgainstKnownTruth) {
  const assets::ChairParams p2{.seat_height_m = 0.40, .seat_width_m = 0.54, .seat_depth_m = 0.46, .back_angle_rad = 0.25};
  const geo::TriMesh source = assets::make_chair({}, {.armrests = false, .resolution = 2}).value();
  const geo::TriMesh target = assets::make_chair(p2, {.armrests = false, .resolution = 3}).value();
  const geo::TriMesh truth = assets::make_chair(p2, {.armrests = false, .resolution = 2}).value();
  NicpSummary s;
  auto out = nonrigid_icp(source, target, {}, {}, &s);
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
TEST(NonrigidIcp, LandmarksAlignATurnedTarget) {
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
  NicpSummary s;
  auto out = nonrigid_icp(source, target, landmarks, {}, &s);
  ASSERT_TRUE(out.ok()) << out.status().to_string();
  double err = 0;
  for (std::size_t i = 0; i < truth.positions.size(); ++i) err += (out->positions[i] - truth.positions[i]).norm();
  err /= static_cast<double>(truth.positions.size());
  const double size = geo::bounding_box(target).diagonal().norm();
  std::printf("NICP with landmarks: mean error to truth %.4f m (%.2f%% of size)\n", err, 100 * err / size);
  EXPECT_LT(err, 0.02 * size);
  EXPECT_EQ(s.flipped_triangles, 0);
}

TEST(NonrigidIcp, BadInput) {
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  geo::TriMesh open = box;
  open.triangles.pop_back();
  EXPECT_FALSE(nonrigid_icp(open, box, {}).ok());
  EXPECT_FALSE(nonrigid_icp(box, geo::TriMesh{}, {}).ok());
  EXPECT_FALSE(nonrigid_icp(box, box, {}, {.stiffness = {}}).ok());
}

}  // namespace
}  // namespace hoi::pre
