#include "preprocess/scene_import.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "preprocess/mesh_io.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

std::string shared(const std::string& rel) {
  return std::string(HOI_SHARED_DATA_DIR) + "/objects/" + rel;
}

TEST(SceneImport, ObjRoundTripAndUpAxis) {
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "box_import.obj").string();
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
    EXPECT_NEAR(box.sizes().y(), c.height_m, 0.02 * c.height_m)
        << c.file << " extent " << box.sizes().transpose();
    EXPECT_NEAR(box.min().y(), 0.0, 0.02) << c.file;
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "no shared data";
}

// A COLLADA file's numbers in centimetres, Z up: `auto` takes <unit> and <up_axis>; explicit
// units and up describe the file's numbers and give the same mesh (Assimp applies <unit>
// itself, which once made `units: 0.01` shrink a DAE twice); contradicting them rescales.
TEST(SceneImport, ColladaUnitsAndUpAreTheFilesNumbers) {
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "box_cm_zup.dae").string();
  {
    std::ofstream f(path);
    f << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="0.01" name="centimeter"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="12">0 0 0 10 0 0 0 20 0 0 0 30</float_array>
      <technique_common><accessor source="#pa" count="4" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/>
      <p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
  }
  const ColladaAsset asset = read_collada_asset(path);
  EXPECT_DOUBLE_EQ(asset.metres_per_unit, 0.01);
  EXPECT_EQ(asset.up, 'Z');
  // In the file: x 10 cm, y 20 cm, z 30 cm with z up -> metres, Y up: 0.1, 0.3, 0.2 m.
  const Vec3 expected(0.1, 0.3, 0.2);
  ImportSummary summary;
  auto from_file = import_scene(path, {}, &summary);
  ASSERT_TRUE(from_file.ok()) << from_file.status().to_string();
  EXPECT_LT((geo::bounding_box(*from_file).sizes() - expected).norm(), 1e-6);
  EXPECT_DOUBLE_EQ(summary.metres_per_unit, 0.01);
  auto explicit_ = import_scene(path, {.metres_per_unit = 0.01, .up = UpAxis::kZ}, &summary);
  ASSERT_TRUE(explicit_.ok());
  for (std::size_t i = 0; i < explicit_->positions.size(); ++i) {
    EXPECT_LT((explicit_->positions[i] - from_file->positions[i]).norm(), 1e-9);
  }
  EXPECT_DOUBLE_EQ(summary.metres_per_unit, 0.01);
  // The user says millimetres and Y up: 10 mm, 20 mm up, 30 mm deep.
  auto other = import_scene(path, {.metres_per_unit = 0.001, .up = UpAxis::kY});
  ASSERT_TRUE(other.ok());
  EXPECT_LT((geo::bounding_box(*other).sizes() - Vec3(0.01, 0.02, 0.03)).norm(), 1e-8);
  EXPECT_GT(geo::signed_volume(*other) * geo::signed_volume(*from_file),
            0.0);  // turns keep orientation
  // An X_UP file with an explicit up axis is refused (its Assimp turn is not undone).
  {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    text.replace(text.find("Z_UP"), 4, "X_UP");
    std::ofstream(path) << text;
  }
  EXPECT_EQ(read_collada_asset(path).up, 'X');
  EXPECT_TRUE(import_scene(path).ok());
  EXPECT_EQ(import_scene(path, {.up = UpAxis::kZ}).status().code(), StatusCode::kInvalidArgument);
}

TEST(SceneImport, RealColladaExplicitUnitsMatchAuto) {
  const std::string path = shared("chairs/aws_ChairA_01/aws_ChairA_01_visual.dae");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data";
  auto a = import_scene(path);
  auto b = import_scene(path, {.metres_per_unit = 0.01, .up = UpAxis::kZ});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT((geo::bounding_box(*a).sizes() - geo::bounding_box(*b).sizes()).norm(), 1e-9);
  EXPECT_NEAR(geo::bounding_box(*b).sizes().y(), 0.913, 0.02);
}

TEST(SceneImport, RealStlPartsAndQuadObj) {
  const std::string stl = shared("bikes/pybullet_bicycle/files/frame_scaled_left.stl");
  const std::string obj = shared("glasses/rpt_wine_glass/wine_glass.obj");
  if (!std::filesystem::exists(stl) || !std::filesystem::exists(obj))
    GTEST_SKIP() << "no shared data";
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
