#include "preprocess/scene_import.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "preprocess/mesh_io.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

std::string shared(const std::string& rel) { return std::string(HOI_SHARED_DATA_DIR) + "/objects/" + rel; }

TEST(SceneImport, ObjRoundTripAndUpAxis) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "box_import.obj").string();
  const geo::TriMesh box = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3));
  ASSERT_TRUE(write_tri_mesh(path, box).ok());
  ImportSummary summary;
  auto m = import_scene(path, {}, &summary);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->num_triangles(), 12u);
  EXPECT_EQ(summary.metres_per_unit, 1.0);
  EXPECT_LT((geo::bounding_box(*m).sizes() - Vec3(1, 2, 3)).norm(), 1e-6);
  // Z up -> Y up, in centimetres.
  auto z = import_scene(path, {.metres_per_unit = 0.01, .up = UpAxis::kZ});
  ASSERT_TRUE(z.ok());
  EXPECT_LT((geo::bounding_box(*z).sizes() - Vec3(0.01, 0.03, 0.02)).norm(), 1e-8);
  EXPECT_NEAR(geo::signed_volume(*z), 6e-6, 1e-9);  // a rotation keeps the orientation
}

TEST(SceneImport, BadFiles) {
  EXPECT_EQ(import_scene("/nonexistent/x.obj").status().code(), StatusCode::kNotFound);
  const std::string junk = (std::filesystem::path(::testing::TempDir()) / "junk.glb").string();
  std::ofstream(junk) << "not a glb file at all";
  EXPECT_FALSE(import_scene(junk).ok());
  EXPECT_FALSE(import_scene(junk, {.metres_per_unit = -1}).ok());
}

struct RealCase {
  const char* file;
  double height_m;  // SOURCES.md: extent along the up axis
};

TEST(SceneImport, RealObjectsArriveInMetresYUpOnTheFloor) {
  const RealCase cases[] = {
      {"chairs/aws_ChairA_01/aws_ChairA_01_visual.dae", 0.913},
      {"chairs/aws_ChairD_01/aws_ChairD_01_visual.dae", 0.775},
      {"chairs/aws_SofaB_01/aws_SofaB_01_visual.dae", 0.901},
      {"chairs/polyhaven_painted_wooden_stool/painted_wooden_stool_1k.gltf", 0.579},
      {"sofas/polyhaven_sofa_03/sofa_03_1k.gltf", 1.12},
  };
  int checked = 0;
  for (const RealCase& c : cases) {
    const std::string path = shared(c.file);
    if (!std::filesystem::exists(path)) continue;
    ImportSummary summary;
    auto m = import_scene(path, {}, &summary);
    ASSERT_TRUE(m.ok()) << c.file << ": " << m.status().to_string();
    const auto box = geo::bounding_box(*m);
    EXPECT_NEAR(box.sizes().y(), c.height_m, 0.02 * c.height_m) << c.file << " extent " << box.sizes().transpose();
    EXPECT_NEAR(box.min().y(), 0.0, 0.02) << c.file;
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "no shared data";
}

TEST(SceneImport, RealStlPartsAndQuadObj) {
  const std::string stl = shared("bikes/pybullet_bicycle/files/frame_scaled_left.stl");
  const std::string obj = shared("glasses/rpt_wine_glass/wine_glass.obj");
  if (!std::filesystem::exists(stl) || !std::filesystem::exists(obj)) GTEST_SKIP() << "no shared data";
  auto a = import_scene(stl);
  ASSERT_TRUE(a.ok()) << a.status().to_string();
  EXPECT_EQ(a->num_triangles(), 2756u);  // SOURCES.md
  auto g = import_scene(obj, {.metres_per_unit = 0.1});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->num_triangles(), 16128u);  // 8064 quads, triangulated
  EXPECT_NEAR(geo::bounding_box(*g).sizes().y(), 0.246, 0.003);
}

}  // namespace
}  // namespace hoi::pre
